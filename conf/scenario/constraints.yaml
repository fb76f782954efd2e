# @package scenarios.constraints
# Constraint following over a long run (paper: 5 minutes at 400 Hz; hard limits violated on
# 0.00119 % (joint speed) and 0.00178 % (joint acceleration) of steps in RaiSim, 0.0196 % and
# 0.0490 % on the robot; unconstrained: 1.1710 % and 1.2511 %; at least 2 stance legs always),
# and the summed joint-torque magnitude binned by measured forward velocity (paper Fig. torque).
title: constraint following (5 min)
schedule:
  - {command: [0.0, 0.0, 0.0], duration_s: 10.0}
  - {command: [0.2, 0.0, 0.0], duration_s: 15.0}
  - {command: [0.4, 0.0, 0.0], duration_s: 15.0}
  - {command: [0.5, 0.0, 0.0], duration_s: 15.0}
  - {command: [0.6, 0.0, 0.0], duration_s: 10.0}
  - {command: [0.8, 0.0, 0.0], duration_s: 10.0}
episodes: 4                # 4 x 75 s = 5 minutes of data
grid: {}
trace_episodes: null       # every episode's trace is kept (the KDE plots need them)
extras: [torque_by_velocity]  # torque_by_velocity.csv (gcpo_cli/evaluate/extras.py)
figures: constraints       # violation and eta rates, fewest stance legs, summed torque, falls
paper:
  violation_pct_joint_speed: "0.00119 (RaiSim), 0.0196 (robot)"
  violation_pct_joint_acceleration: "0.00178 (RaiSim), 0.0490 (robot)"
  min_stance_legs: "2"
  summed_torque_mean_nm: "below the trot controller's"
