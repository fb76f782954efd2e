# task=walk with sideways and turning commands too: every 2.5 s a command along one axis
# (forward 0-0.8 m/s, lateral +-0.3 m/s or yaw rate +-0.5 rad/s, the others 0), the commands of
# the reference data and of evaluation's tracking scenario, whose lateral segment follows the
# 0.8 m/s one without a stop.
defaults:
  - walk
  - _self_
name: walk_omni
command:
  forward: [0.0, 0.8]
  lateral: [-0.3, 0.3]
  yaw_rate: [-0.5, 0.5]
command_axes: one
