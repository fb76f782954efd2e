# @package scenarios.push
# Horizontal forces on the base while walking at 0.5 m/s (paper, in Gazebo: 50-120 N for
# 1-5 s; recovers from 100 N for 1 s). Survival per force x duration cell, over the directions
# (0 deg pushes forward, 90 deg to the left).
title: base pushes
schedule:
  - {command: [0.5, 0.0, 0.0], duration_s: 9.0}
episodes: 1
push_at_s: 2.0
grid:
  push_n: [50.0, 75.0, 100.0, 120.0]
  push_s: [1.0, 2.0, 5.0]
  push_deg: [0.0, 90.0, 180.0, 270.0]
headline: {push_n: 100.0, push_s: 1.0}
extras: [push_survival]    # push_survival.csv, and the printed table (gcpo_cli/evaluate/extras.py)
figures: push              # survival at the headline push, force x duration cells survived
paper:
  survival_100n_1s: "recovers (Gazebo)"
