# trot_force_torque with a shorter double support: duty 0.52 instead of 0.55, so that in the same
# 0.5 s period each diagonal pair carries the body alone for longer and swings for 0.24 s instead
# of 0.225 s, and the landing pair takes its load over 10 ms instead of 25 ms (the load share
# ramps over the overlap, gcpo_cli/control/trot.py). Measured on the network (BENCHMARKS.md
# "Reference controller", third session of 2026-12-24, issue 19's protocol): kappa qdd 9.2 ->
# 6.5 % at 0.5 m/s sideways and 21 -> 9.9 % at 1 m/s, where two feet are down on 99.9 % of
# steps instead of 90 %; 4.2 -> 4.5 % at 0.5 m/s. Under the DART recording's noise (sigma
# 0.05 rad) 1 eta termination in the 13 commands instead of 18. Without noise its sideways
# touchdowns bounce half as often (17.7 % against 34.5 %).
# Duty 0.5 (no overlap) was better still at 1 m/s (7.9 %), but under the noise it was left on
# fewer than one foot at times: 14 terminations, 11 of them the eta foot-contact term.
defaults:
  - trot_force_torque
  - _self_

duty: 0.52
