# @package scenarios.weak_actuator
# One drive's position gain at 24 while the others stay at 48 (paper: RMS 0.1975 m/s).
title: weak actuator (kp 24)
schedule:
  - {command: [0.5, 0.0, 0.0], duration_s: 10.0}
episodes: 4
grid: {weak_joint: [LF_KFE, RH_HFE]}
headline: {weak_joint: LF_KFE}
figures: forward           # rms_forward at 0.5 m/s and falls, at the headline point
paper:
  rms_forward: "0.1975 (real robot)"
