# Unconstrained: no soft terms in the reward, no recovery reward, no no-go terminations.
# The kappa costs are still measured (with the paper's limits) so runs stay comparable.
defaults:
  - paper
  - _self_
rho: {enabled: false}
recovery: {enabled: false}
eta: {enabled: false}
