# Analytic series-elastic drive standing in for the real ANYdrive (gcpo_cli/actuator/analytic.py):
# PD at the real drive's gain, a delay, a torque-bandwidth lag, a speed-dependent torque limit and
# gear friction. Values are this project's, plausible for a 40 Nm, 12 rad/s drive.
type: sea
kp: 48.0                  # Nm/rad; the paper's drives (24 for its weak actuator)
kd: 1.0                   # Nm s/rad
delay_steps: 2            # control steps (5 ms at 400 Hz) before a target reaches the drive
bandwidth_hz: 40.0        # first-order torque-tracking bandwidth
peak_torque: 40.0         # Nm
full_torque_speed: 7.5    # rad/s; above it the motoring torque falls off linearly ...
max_speed: 12.0           # rad/s ... to zero here
coulomb_friction: 0.3     # Nm
viscous_friction: 0.1     # Nm s/rad
friction_smoothing: 0.05  # rad/s, tanh width standing in for sign(dq)
torque_limit: 35.0        # Nm; the paper clips applied torques to [-35, 35]
feedforward_gravity: 0.0  # share of the standing weight fed forward as joint torque (-J^T F / 4)
