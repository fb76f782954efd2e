# trot_force with the stance forces shared by the joint torques they take, not by their size
# (balance.torque_weighting, gcpo_cli/control/balance.py distribute): on a diagonal pair the free
# squeeze along the diagonal is spent unloading the knees, which trot_force runs at 25-31 N m of
# the drives' 35 (15-20 here, 0.5 m/s on the network). Measured (BENCHMARKS.md "Reference
# controller", third session of 2026-12-18): the LF knee at half its gain walks at 0.5 m/s at
# full height (trot_force: 27 falls in scenario=weak_actuator), torque scale 0.75 walks
# (trot_force: 25 falls in 2 x 5 s), 7 falls under the paper's full randomisation (66); the
# price was kappa qdd at speed (6.8 / 13.1 % at 0.5 / 0.8 m/s against 4.0 / 9.8), which the
# height integral below took back (fifth session: 3.4-4.2 / 6.1-8.0 %).
# Its roll and pitch come through a complementary filter (attitude_filter_s, 2026-12-18, fifth
# session): under the full randomisation 3 falls instead of 7 at seed 0 (0.05, 0.1 and 0.2 s
# alike; 8 / 10 instead of 11 / 13 at seeds 1 / 2), on clean observations the same figures
# (issue 19's protocol on the network, every cell within 0.3 points of kappa qdd); on trot_force
# it did not help (83 falls against 66). With the height integral too: 2 / 4 / 7 falls.
defaults:
  - trot_force
  - _self_

attitude_filter_s: 0.1

balance:
  torque_weighting: 0.05
  height_integral: 400.0   # 1/s^3 (fifth session): 0 left the body 2 cm low on drives at 60 %
                           # of their gain, and 8 mm high at 0.8 m/s on the nominal ones; with
                           # it, issue 19's protocol at 0.8 m/s: two feet 100 % (94.8-98.6),
                           # kappa qdd 6-8 % (13); 1 m/s: RMS 0.056 (0.095), two feet 90 % (65)
