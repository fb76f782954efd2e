# @package scenarios.tracking
# Velocity tracking over a sequence of commands (paper: "Results and Discussion", tracking
# figure), run back to back in every episode; RMS and mean error per command.
title: velocity tracking
schedule:
  - {command: [0.0, 0.0, 0.0], duration_s: 3.0}
  - {command: [0.25, 0.0, 0.0], duration_s: 5.0}
  - {command: [0.5, 0.0, 0.0], duration_s: 10.0}
  - {command: [0.8, 0.0, 0.0], duration_s: 5.0}
  - {command: [0.0, 0.3, 0.0], duration_s: 5.0}
  - {command: [0.0, 0.0, 0.5], duration_s: 5.0}
episodes: 8
grid: {}
figures: per_command       # each command's RMS on its axis, falls, contact and violation rates
paper: {}
