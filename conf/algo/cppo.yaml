# aCPPO then hCPPO, without guided updates (alpha = 0).
defaults:
  - gcpo
  - _self_
name: cppo
