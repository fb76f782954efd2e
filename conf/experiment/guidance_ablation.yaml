# @package _global_
# GCPO vs CPPO vs PPO at one budget ("Results": guided policy updates cut the samples to a
# trot-like policy from ~1.6 B (CPPO) to 470 M (GCPO); PPO needed >= 2 B and reward tuning):
# the learning benchmark's settings (experiment=walk_omni: forward 0-0.8 m/s, sideways and turning
# commands, the actuator network, the paper's randomisation), 2 M environment steps in all for
# each, gcpo's teacher steps (the DART reference data) included. The teacher and its data are the
# shipped policy's (controller=trot_long_overlap on experiment=reference_robust: 960 k pairs), so
# gcpo has 1.04 M steps left: its aCPPO phase and 5 hCPPO iterations, with the two options the
# shipped policy was trained with (README "A policy walks"); cppo and ppo run the same 5 hCPPO
# iterations after a longer aCPPO phase (10 x 166.4 k steps), as the learning benchmark sizes them.
# Learning is read from the periodic deterministic evaluations (eval_* in metrics.csv); each
# policy here is the run's best.pt (its best evaluation; the benchmark picks among the kept ones
# under another seed). constraint_following and robustness record the same reference data, so
# the three experiments share one gcpo run.
#   gcpo train experiment=guidance_ablation algo=gcpo train.reference=...   # one run
#   gcpo reproduce guidance_ablation                       # all of it, with figures and report
#   python benchmarks/slow/learning.py                     # the same runs + rsl_rl's PPO
defaults:
  - walk_omni
algo:
  schedule:
    hard_iterations: 5       # H_h: 2 M - 960 k teacher steps - the aCPPO phase, in 64 k iterations
    hard_alpha: 0.1          # gcpo: a guided update before each hCPPO iteration (algo/gcpo.yaml)
  guided:
    obs_noise: 0.3           # gcpo: the randomisation's observation noise x 0.3 on D's states
reproduce:
  about: >-
    GCPO vs CPPO vs PPO on forward velocity tracking, 2 M environment steps each in all (gcpo's
    teacher included); environment steps until a deterministic evaluation tracks every command
    within the threshold without a fall (paper: 470 M vs 1.6 B samples).
  minutes: 45                # an estimate, not timed end to end: fit 6, data 4.6, gcpo 10.1
                             # (2026-12-25), cppo 9.2, ppo 10.4 min alone (learning benchmark, 2026-12-24)
  threshold: 0.15            # worst settled forward RMS [m/s] over 0.25/0.5/0.8 m/s, no fall
  steps:
    actuator: [fit-actuator, fit_actuator.name=auto]
    reference: [gen-reference, gen_reference.name=auto, controller=trot_long_overlap,
                experiment=reference_robust, "actuator.path={actuator:weights}"]
    gcpo: [train, experiment=guidance_ablation, algo=gcpo, "actuator.path={actuator:weights}",
           "train.reference={reference:dataset}"]
    cppo: [train, experiment=guidance_ablation, algo=cppo, "actuator.path={actuator:weights}",
           algo.schedule.c_max=166400]
    ppo: [train, experiment=guidance_ablation, algo=ppo, "actuator.path={actuator:weights}",
          algo.schedule.c_max=166400]
  plots:
    - [curves, gcpo, cppo, ppo, --y, eval_rms_forward_max]
    - [curves, gcpo, cppo, ppo, --y, eval_kappa_joint_acceleration_pct]
    - [curves, gcpo, cppo, ppo, --y, discounted_return]
