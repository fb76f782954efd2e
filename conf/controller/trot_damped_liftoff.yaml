# trot_low_swing with the drive's damping paid for through the lift-off. In the force stance the
# measured joint speeds counted by load, none at lift-off, so the drive's damping braked an
# unloading leg: a hind knee, opening at ~1.5 rad/s as the body passes over its foot, met
# ~2.5 N m of damping and the freed shank reversed in one step (half of all lift-offs over the
# kappa joint-acceleration limit, every one a hind knee, at 0.5 m/s). Here k_d qd is fed forward
# on the unloaded share of a stance leg too (balance.unloaded_damping) and, on the measured speeds,
# into the first 15 % of the swing (liftoff_damping_fade). Measured (BENCHMARKS.md "Reference
# controller", third session of 2026-12-25; benchmarks/trot_touchdowns.py on the network, kappa
# qdd against trot_low_swing's): 0.5 m/s 3.1 -> 2.1 %, lift-off joint-steps 156 -> 14; 0.5 m/s
# sideways 5.1 -> 4.4 %; 1 m/s 10.4 -> 7.4 %, and none of its touchdowns bounce (31.7 %).
defaults:
  - trot_low_swing
  - _self_

liftoff_damping_fade: 0.15
balance:
  unloaded_damping: 1.0
