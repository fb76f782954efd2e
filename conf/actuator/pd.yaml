# Ideal PD actuator: tau = kp (J_des' - J) - kd dJ, times the torque scale s_t, clipped.
# kp/kd are the ANYmal values of legged_gym; the paper's gain 48 belongs to the real drive.
type: pd
kp: 80.0                  # Nm/rad
kd: 2.0                   # Nm s/rad
torque_limit: 35.0        # Nm; the paper clips applied torques to [-35, 35]
