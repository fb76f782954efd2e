# trot_short_overlap with a lower swing at walking speeds: the feet lifted 5 cm instead of 8 up to
# slow_speed (0.5 m/s forward, and every sideways and turning command, which run at the slow end
# of the forward schedule), blended back to 8 cm by fast_speed (0.6 m/s). Measured: the feet land
# about as fast (0.65 against 0.71 m/s down at 0.5 m/s), but the kappa joint-acceleration limit
# is broken less often at walking speeds (0.5 m/s 4.5 -> 3.1 %, 0.5 m/s sideways 6.6 -> 5.0 %);
# at speed 6 cm lost the second foot (1 m/s: kappa qdd 10 -> 23 %, more than half of the
# touchdowns bouncing), so the fast end keeps 8 cm.
# Measured (BENCHMARKS.md "Reference controller", third session of 2026-12-25, issue 19's
# protocol).
defaults:
  - trot_short_overlap
  - _self_

clearance: 0.05
fast:
  clearance: 0.08
