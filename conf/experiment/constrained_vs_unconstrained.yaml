# @package _global_
# Constrained vs unconstrained learning ("Results", Fig. constrained vs unconstrained): a constant
# 0.7 m/s forward command, reward K(v_base - 0.7) scaled by a constant (reward=velocity_kernel),
# CPPO whose only constraint is the kappa foot eligible region (aCPPO penalty, then hCPPO) vs
# unconstrained PPO. No soft terms, recovery reward or no-go terminations for either
# (constraints=none keeps measuring every kappa cost). Budget, equal for both: H_a = 8 x
# c_max = 128 k, then H_h = 10 x 25.6 k: 1.28 M steps (the paper's figure: 10 M).
#   gcpo train experiment=constrained_vs_unconstrained algo=cppo
defaults:
  - override /task: forward
  - override /reward: velocity_kernel
  - override /constraints: none
train:
  num_envs: 64
  workers: 2
algo:
  schedule:
    outer_iterations: 8
    c_max: 128000
  constraints:
    zeta: {joint_speed: 0.0, joint_acceleration: 0.0, foot_region: 1.0, zmp: 0.0, foot_contacts: 0.0}
    hard: [foot_region]
reproduce:
  about: >-
    CPPO with only the foot eligible region constraint vs unconstrained PPO on 0.7 m/s forward
    walking with reward K(v - 0.7) (paper: PPO finds no good strategy after 10 M steps).
  minutes: 30                # from scratch (its steps as measured); 13.7 min with the network reused
  threshold: 0.15
  steps:
    actuator: [fit-actuator, fit_actuator.name=auto]
    cppo: [train, experiment=constrained_vs_unconstrained, algo=cppo,
           "actuator.path={actuator:weights}"]
    ppo: [train, experiment=constrained_vs_unconstrained, algo=ppo,
          "actuator.path={actuator:weights}"]
  plots:
    - [curves, cppo, ppo, --y, discounted_return]
    - [curves, cppo, ppo, --y, tracking_rms_forward]
    - [curves, cppo, ppo, --y, violation_rate_foot_region]
