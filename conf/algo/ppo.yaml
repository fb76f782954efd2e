# Plain PPO in both phases: no guidance, no constraint in the update (costs still logged).
defaults:
  - gcpo
  - _self_
name: ppo
freeze_norm: false                  # no reference set: the running normaliser of the rollouts
