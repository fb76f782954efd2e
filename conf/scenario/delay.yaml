# @package scenarios.delay
# Control delays drawn uniformly from [0, d] ms at every control step (paper: stable up to
# 17.5 ms, unstable beyond 20 ms; RMS 0.1736 m/s at 0.5 m/s for 10 s with d = 17.5, real robot).
title: control delay U[0, d]
schedule:
  - {command: [0.5, 0.0, 0.0], duration_s: 10.0}
episodes: 4
grid: {delay_ms: [0.0, 5.0, 10.0, 15.0, 17.5, 20.0, 25.0, 30.0]}
headline: {delay_ms: 17.5}
figures: forward           # rms_forward at 0.5 m/s and falls, at the headline point
max_survived: [delay_ms]   # max_survived_delay_ms: the largest delay with no fall
paper:
  rms_forward: "0.1736 (real robot, d = 17.5 ms)"
  max_survived_delay_ms: "17.5 (unstable beyond 20)"
