# @package _global_
# Shrink any stage so that it finishes in well under a minute on a 2-core machine.
rollout:
  duration_s: 0.5
  num_envs: 2
  workers: 1
task:
  max_episode_steps: 400
gen_reference:
  num_envs: 2
  schedule:
    - {command: [0.5, 0.0, 0.0], duration_s: 3.0}
  random_segments: 0
