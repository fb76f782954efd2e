# aCPPO then hCPPO, without guided updates (alpha = 0).
defaults:
  - gcpo
  - _self_
name: cppo
freeze_norm: false                  # no reference set: the running normaliser of the rollouts
