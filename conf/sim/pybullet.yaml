# PyBullet in DIRECT mode: one physics client per environment instance.
backend: pybullet
control_dt: 0.0025        # s; the paper's 400 Hz control step
substeps: 1               # physics steps per control step (torque held over the control step)
gravity: 9.81             # m/s^2
foot_friction: 0.8        # lateral friction of the feet (PyBullet multiplies it with the ground's)
ground_friction: 1.0
contact_threshold: 1.0    # N; a foot is "in contact" (F_f > 0 in the paper) above this normal force
