# Forward walking at 0-0.8 m/s, the speeds the trot controller teaches (its lateral and yaw
# tracking is weak: issue "The reference controller"), with the command changed every 2.5 s
# within 10 s episodes, so that training sees starts, stops and speed changes as evaluation's
# tracking scenario does. The learning benchmark's task (benchmarks/slow/learning.py).
defaults:
  - velocity
  - _self_
name: walk
max_episode_steps: 4000   # 10 s
resample_s: 2.5
command:
  forward: [0.0, 0.8]
  lateral: [0.0, 0.0]
  yaw_rate: [0.0, 0.0]
