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
fit_actuator:
  collect:
    num_envs: 2
    hang_s: 2.0
    stand_s: 2.0
    trot_s: 2.0
  train:
    epochs: 15
    patience: 5
  split:
    block_s: 0.5
train:
  num_envs: 4
  workers: 1
  n_steps: 32
  checkpoint_every: 2
  # in this process: a background evaluation's child (its imports, its environment) costs more
  # than these tiny evaluations (tests/test_pipeline.py's smoke run keeps the default path)
  eval: {every: 2, seconds: 0.3, settle_s: 0.1, envs_per_command: 1, background: false}
algo:
  ppo: {epochs: 2, minibatches: 2}
  schedule:                # guided, guided, guided + 1 aCPPO, aCPPO x2, 1 hCPPO
    outer_iterations: 4
    c_max: 256
    s_max: 2000
    lambda_d: -1.0
    hard_iterations: 1
    c_max_hard: 128
evaluate:
  num_envs_max: 8
  workers: 1
  episodes: 1
  duration_scale: 0.03
  trace_episodes: 1
compare:
  actuators: [pd, sea]
  sims_table_actuator: pd
  num_envs: 2
  workers: 1
  n_steps: 64
  iterations: 1
  gait: {seconds: 0.25, num_envs: 1}
render:
  duration_scale: 0.1
  width: 160
  height: 120
  gif: {width: 160}
