# The actuator network (Hwangbo et al. 2019) fitted by `gcpo fit-actuator`; the environment runs
# it for every joint once per control step. kp/kd are the gains of the drive it models: only
# model-based controllers (the trot's gravity compensation) use them.
type: net
path: data/actuator/anydrive.pt
kp: 48.0
kd: 1.0
torque_limit: 35.0        # Nm; the paper clips applied torques to [-35, 35]
