# @package _global_
# experiment=walk with sideways and turning commands: task=walk_omni (every 2.5 s a command along
# one axis: forward 0-0.8 m/s, lateral +-0.3 m/s or yaw rate +-0.5 rad/s). With trot_omni's DART
# data (benchmarks/slow/learning.py --experiment walk_omni --teacher trot_omni) its hCPPO phase
# keeps the gait longer than experiment=walk's (seed 0 to the end of the budget, seed 1 to ~1 M
# RL steps; experiment=walk's loses it by ~0.9-1.1 M: BENCHMARKS.md "Learning"). The
# periodic evaluation adds a lateral and a turning command (their falls and kappa rates count;
# its RMS columns stay forward) and starts every command from 2 s of standing, as the tracking
# scenario does.
defaults:
  - walk
  - override /task: walk_omni

train:
  eval:
    commands: [[0.25, 0.0, 0.0], [0.5, 0.0, 0.0], [0.8, 0.0, 0.0], [0.0, 0.3, 0.0], [0.0, 0.0, 0.5]]
    stand_s: 2.0
