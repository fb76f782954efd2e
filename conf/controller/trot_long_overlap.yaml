# trot_adaptive_height with a longer double support, duty 0.535 instead of 0.52: the shipped
# policy's teacher (BENCHMARKS.md "Learning", fifth session of 2026-12-25). Under the DART
# recording's noise (sigma 0.05 rad, eta on) the hind feet of trot_adaptive_height landed from
# a 5-7 mm hover at 1 m/s and broke the eta joint-acceleration limit (3 terminations on issue
# 19's protocol); with the partner pair down for longer there are none on any command, and the
# noisy recording's kappa qdd is 1-1.5 points lower in every segment. The trade-off, issue 19's
# protocol without noise: kappa qdd on the network 5.2 / 6.6 % at 0.8 / 1 m/s (4.7 / 7.0 %), on
# the SEA 12.4 % at 1 m/s (8.6 %) with kappa qd 0.15 % and RMS 0.086 m/s; randomisation falls
# unchanged (1 / 3 at seeds 0 / 1). BENCHMARKS.md "Reference controller", fifth session.
defaults:
  - trot_adaptive_height
  - _self_

duty: 0.535
