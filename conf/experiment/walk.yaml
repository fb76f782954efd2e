# @package _global_
# The learning benchmark (benchmarks/slow/learning.py, `nox -s learning`): forward walking at
# 0-0.8 m/s (task=walk: a new command every 2.5 s of 10 s episodes) on the actuator network with
# the paper's randomisation, within 2 M environment steps in all, the teacher's included.
#   gcpo gen-reference controller=trot_omni          # DART data on the network (~200 k steps)
#   gcpo train experiment=walk algo=gcpo             # Alg. 1: guided updates, aCPPO, hCPPO
#   gcpo train experiment=walk algo=ppo algo.schedule.c_max=96000  # ppo/cppo: the same 2 M
#                                                    # budget without a teacher (benchmark sizes it)
defaults:
  - override /task: walk

train:
  num_envs: 64
  workers: 2
  n_steps: 100              # 6,400 samples per policy iteration; episodes span iterations
  # every 10 iterations, each command after 2 s of standing (as in scenario=tracking); the 4
  # best evaluated policies kept, for the benchmark to choose from
  eval: {every: 10, keep: 4, stand_s: 2.0}
algo:
  lr: 1.0e-4
  ppo: {lr_schedule: fixed, target_kl: 0.01}
  critic_warmup: 5          # gcpo: the critic learns the clone's returns before the actor moves
  imitation: {coef: 1.0, floor: 0.1}   # gcpo: the teacher's NLL in every RL update (rl/guided.py)
  schedule:
    outer_iterations: 10    # H_a
    c_max: 128000
    s_max: 7500000          # a guided update at alpha = 1: ~35 passes over 200 k pairs
    lambda_d: -0.3          # alpha: 1, 1, 0.74, 0.55, 0.41, ... 0.09
    hard_iterations: 16     # H_h: with the teacher's 203 k steps, 1.94 M in all
    c_max_hard: 64000
