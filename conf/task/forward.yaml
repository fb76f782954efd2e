# The paper's forward-velocity task: a constant 0.7 m/s forward command.
defaults:
  - velocity
  - _self_
name: forward
command:
  forward: [0.7, 0.7]
  lateral: [0.0, 0.0]
  yaw_rate: [0.0, 0.0]
