# The drive model with four times the damping (kd 1 -> 4 Nm s/rad): the other axis along which
# the paper varies its RaiSim actuator models.
defaults:
  - sea
  - _self_
kd: 4.0
