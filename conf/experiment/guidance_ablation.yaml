# @package _global_
# GCPO vs CPPO vs PPO at one budget ("Results": guided policy updates cut the samples to a
# trot-like policy from ~1.6 B (CPPO) to 470 M (GCPO); PPO needed >= 2 B and reward tuning):
# the learning benchmark's settings (experiment=walk_omni: forward 0-0.8 m/s, sideways and turning
# commands, the actuator network, the paper's randomisation), 2 M environment steps in all for
# each, gcpo's teacher steps (the DART reference data) included: gcpo runs its Alg. 1 schedule,
# cppo and ppo an aCPPO phase of 10 x 96 k steps and the same hCPPO phase. Learning is read from
# the periodic deterministic evaluations (eval_* in metrics.csv); each policy is the run's best.pt
# (its best evaluation); the teacher is controller=trot_omni_quick, as in the learning benchmark
# (its --teacher default). constraint_following and robustness record the same reference data,
# so the three experiments share one gcpo run.
#   gcpo train experiment=guidance_ablation algo=gcpo      # one run
#   gcpo reproduce guidance_ablation                       # all of it, with figures and report
#   python benchmarks/slow/learning.py                     # the same runs + rsl_rl's PPO
defaults:
  - walk_omni
reproduce:
  about: >-
    GCPO vs CPPO vs PPO on forward velocity tracking, 2 M environment steps each in all (gcpo's
    teacher included); environment steps until a deterministic evaluation tracks every command
    within the threshold without a fall (paper: 470 M vs 1.6 B samples).
  minutes: 60                # an estimate, not timed end to end: fit 6, data 2.4, gcpo 17.6 min
                             # alone (learning benchmark, walk_omni); cppo and ppo were timed on
                             # walk_omni only with the cores shared (34-38 min), ~15 min alone each
  threshold: 0.15            # worst settled forward RMS [m/s] over 0.25/0.5/0.8 m/s, no fall
  steps:
    actuator: [fit-actuator, fit_actuator.name=auto]
    reference: [gen-reference, gen_reference.name=auto, controller=trot_omni_quick,
                "actuator.path={actuator:weights}"]
    gcpo: [train, experiment=guidance_ablation, algo=gcpo, "actuator.path={actuator:weights}",
           "train.reference={reference:dataset}"]
    cppo: [train, experiment=guidance_ablation, algo=cppo, "actuator.path={actuator:weights}",
           algo.schedule.c_max=96000]
    ppo: [train, experiment=guidance_ablation, algo=ppo, "actuator.path={actuator:weights}",
          algo.schedule.c_max=96000]
  plots:
    - [curves, gcpo, cppo, ppo, --y, eval_rms_forward_max]
    - [curves, gcpo, cppo, ppo, --y, eval_kappa_joint_acceleration_pct]
    - [curves, gcpo, cppo, ppo, --y, discounted_return]
