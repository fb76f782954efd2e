# @package scenarios.control_rate
# The controller queried at 200 Hz instead of 400 Hz, its output held for two control steps;
# drives and simulation stay at 400 Hz (paper: "even worked" at 200 Hz).
title: control rate 200 Hz
schedule:
  - {command: [0.5, 0.0, 0.0], duration_s: 10.0}
episodes: 4
grid: {control_hz: [200.0]}
figures: forward           # rms_forward at 0.5 m/s and falls, at the headline point
paper:
  rms_forward: "works (no figure)"
