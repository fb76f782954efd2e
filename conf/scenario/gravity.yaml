# @package scenarios.gravity
# Moon gravity with no retuning (paper: RMS 0.2214 m/s in RaiSim).
title: gravity 1.62 m/s^2
schedule:
  - {command: [0.5, 0.0, 0.0], duration_s: 10.0}
episodes: 4
grid: {gravity: [1.62]}
figures: forward           # rms_forward at 0.5 m/s and falls, at the headline point
paper:
  rms_forward: "0.2214 (RaiSim)"
