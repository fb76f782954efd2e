# The drive model with a feed-forward torque: the paper's RaiSim actuator variants differ in
# feed-forward torque and damping. Here the standing robot's gravity load, -J^T (m g / 4) per leg
# at the nominal pose, is added to every drive's torque command (a fixed torque per joint).
defaults:
  - sea
  - _self_
feedforward_gravity: 1.0
