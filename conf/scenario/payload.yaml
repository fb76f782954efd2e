# @package scenarios.payload
# +10 % base mass, never seen in training (not in the paper).
title: payload +10 % base mass
schedule:
  - {command: [0.5, 0.0, 0.0], duration_s: 10.0}
episodes: 4
grid: {payload: [0.1]}
figures: forward           # rms_forward at 0.5 m/s and falls, at the headline point
paper: {}
