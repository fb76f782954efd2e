# trot_omni with a quicker step at speed: from fast_speed (0.6 m/s) on, a 0.4 s gait period
# instead of 0.5 s, with less swing feed-forward (0.3 instead of 0.7: tuned for the longer swing,
# 0.7 threw the quicker swing feet about). The surge over each stance pair scales with the stance
# time squared (benchmarks/trot_surge.py), so the shorter stance cuts it; slow, sideways and
# turning commands keep trot_omni's 0.5 s period, which their swing needs (0.4 s everywhere fell
# sideways under the DART recording's noise). Measured on the network, eta off, 2 environments x
# 8 s per command, after 1 s (a scratch scan, BENCHMARKS.md "Reference controller", eighth
# session): 0.8 m/s forward RMS 0.124 -> 0.083 m/s (mean -0.046 -> -0.028, oscillation
# 0.115 -> 0.078), two feet 100 %, kappa qdd 17 -> 32 %; with sigma 0.05 rad of noise on the
# targets 0.124 -> 0.093, two feet 97.0 -> 98.4 %.
defaults:
  - trot_omni
  - _self_

fast:
  period: 0.4
  swing_feedforward: 0.3
