# @package _global_
# Constraint following ("Results", Figs. constraint following and unconstrained limits): the final
# GCPO and PPO policies (best.pt) of guidance_ablation, 5 minutes each at 400 Hz (scenario constraints),
# joint velocity / acceleration violation rates of the hard limits (15 rad/s, 300 rad/s^2) and
# their KDEs and scatter plots against forward velocity. Paper, in RaiSim: 0.00119 % / 0.00178 %
# for GCPO, 1.1710 % / 1.2511 % unconstrained.
#   gcpo evaluate experiment=constraint_following checkpoint=<train run dir>
defaults:
  - override /scenario: constraints
reproduce:
  about: >-
    Hard-limit violation rates and joint velocity/acceleration KDEs of the final GCPO and PPO
    policies of guidance_ablation over 5 min each (paper: 0.00119/0.00178 % vs 1.1710/1.2511 %).
  minutes: 50                # from scratch, an estimate (guidance_ablation's fit, data, gcpo and ppo
                             # steps, then 2 x 2-4 min of evaluation)
  steps:
    actuator: [fit-actuator, fit_actuator.name=auto]
    reference: [gen-reference, gen_reference.name=auto, controller=trot_long_overlap,
                experiment=reference_robust, "actuator.path={actuator:weights}"]
    gcpo: [train, experiment=guidance_ablation, algo=gcpo, "actuator.path={actuator:weights}",
           "train.reference={reference:dataset}"]
    ppo: [train, experiment=guidance_ablation, algo=ppo, "actuator.path={actuator:weights}",
          algo.schedule.c_max=166400]
    eval_gcpo: [evaluate, experiment=constraint_following, "checkpoint={gcpo}/checkpoints/best.pt",
                "actuator.path={actuator:weights}"]
    eval_ppo: [evaluate, experiment=constraint_following, "checkpoint={ppo}/checkpoints/best.pt",
               "actuator.path={actuator:weights}"]
  plots:
    - [kde, eval_gcpo, eval_ppo]
    - [scatter, eval_gcpo, eval_ppo]
    - [torque, eval_gcpo, eval_ppo]
