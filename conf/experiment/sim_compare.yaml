# @package _global_
# The simulator and actuator-model comparison ("Simulation", Table of training times): compare-sims
# with its defaults (PyBullet and MuJoCo x pd, sea, net, sea_feedforward, sea_damping; PPO, 3
# iterations of 76.8 k samples each, the 10 M-step time extrapolated), on a network fitted first.
#   gcpo compare-sims experiment=sim_compare compare.net_path=<fitted .pt>
reproduce:
  about: >-
    PPO per simulator x actuator model on the forward-sprint task: training time (10 M steps,
    extrapolated) and gait (paper: RaiSim 1,032 s, PyBullet 2,044 s, MuJoCo 1,821 s).
  minutes: 35                # from scratch (its steps as measured); 16.3 min with the network reused
  steps:
    actuator: [fit-actuator, fit_actuator.name=auto]
    compare: [compare-sims, experiment=sim_compare, "compare.net_path={actuator:weights}"]
  plots:
    - [sims, compare]
