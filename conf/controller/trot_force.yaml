# trot_omni's gait with force-controlled stance legs (conf/controller/trot.yaml stance_mode,
# gcpo_cli/control/balance.py): every stance leg pushes its share of a body wrench from PD laws
# on height, attitude, velocity and yaw rate, and unloads before lift-off.
defaults:
  - trot_omni
  - _self_

stance_mode: force
touchdown_depth: 0.02      # m: a foot lagging its path still lands on time (0: late feet, their
                           # legs pushed in the air, knee 1,000+ rad/s^2 at 0.5 m/s)
swing_feedforward_fade: 0.2
balance:
  velocity_integral: 8.0   # 3: 0.5 m/s sideways 0.07 m/s short
  yaw_gain: 30.0           # 5: 1 rad/s turns 0.13 rad/s short, RMS 0.2
  yaw_integral: 100.0
  regularisation: 0.05
  unload_lead: 0.0075      # s: the drive's delay and lag still push at a lift-off timed on the
                           # clock (0: kappa qdd 4.2 / 10.3 % at 0.5 / 0.8 m/s, 0.0075: 2.8 / 9.5 %)
fast:
  swing_feedforward: 0.3   # trot_omni's 0.7: knee bursts at lift-off, 0.8 m/s kappa qdd 18 %
