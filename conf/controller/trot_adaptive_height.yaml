# trot_damped_liftoff that stands taller on weak drives: the height target rises by up to 3 cm as
# the height integral's share of the weight grows (balance.height_adaptation), which it does on
# drives that give less torque than asked (the paper's torque scale s_t, U[0.5, 2]). Every fall
# of trot_damped_liftoff under randomization=paper was at s_t < 0.66: its stance knees ask
# ~21 N m, such drives give 17.5-23 N m, and the body sank as it walked out. Straighter stance
# knees need less: at s_t 0.55 the trot fell at 0.45 m and walked at 0.48 m (knees 14 N m).
# A fixed 0.48 m broke the kappa joint-acceleration limit at walking speeds on nominal drives
# (0.5 m/s 2.1 -> 7.1 %, a third of the touchdowns bouncing); the adaptation leaves nominal
# drives at 0.45 m. Measured: BENCHMARKS.md "Reference controller", fourth session of 2026-12-25.
defaults:
  - trot_damped_liftoff
  - _self_

balance:
  height_adaptation: 0.03
