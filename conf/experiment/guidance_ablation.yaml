# @package _global_
# GCPO vs CPPO vs PPO on velocity tracking with one budget ("Results": guided policy updates cut
# the samples to a trot-like policy from ~1.6 B (CPPO) to 470 M (GCPO); PPO needed >= 2 B and
# reward tuning). The task, reward, constraints and randomisation are train's defaults; this file
# fixes the budget, equal for the three: H_a = 8 outer iterations x c_max = 96 k steps, then
# H_h = 10 x 25.6 k (hCPPO) — about 1 M environment steps each (gcpo spends part on guidance).
#   gcpo train experiment=guidance_ablation algo=gcpo      # one run
#   gcpo reproduce guidance_ablation                       # all of it, with figures and report
train:
  num_envs: 64
  workers: 2
algo:
  schedule:
    outer_iterations: 8
    c_max: 96000
reproduce:
  about: >-
    GCPO vs CPPO vs PPO on velocity tracking, same schedule and seed; environment steps until
    an iteration tracks forward velocity within the threshold (paper: 470 M vs 1.6 B samples).
  minutes: 45                # measured from scratch: 44.9 min (2 cores, shared with tests)
  threshold: 0.15            # forward-tracking RMS [m/s] with no termination in the iteration
  steps:
    actuator: [fit-actuator, fit_actuator.name=auto]
    reference: [gen-reference, gen_reference.name=auto, "actuator.path={actuator:weights}"]
    gcpo: [train, experiment=guidance_ablation, algo=gcpo, "actuator.path={actuator:weights}",
           "train.reference={reference:dataset}"]
    cppo: [train, experiment=guidance_ablation, algo=cppo, "actuator.path={actuator:weights}"]
    ppo: [train, experiment=guidance_ablation, algo=ppo, "actuator.path={actuator:weights}"]
  plots:
    - [curves, gcpo, cppo, ppo, --y, tracking_rms_forward]
    - [curves, gcpo, cppo, ppo, --y, discounted_return]
    - [curves, gcpo, cppo, ppo, --y, violation_rate_joint_acceleration]
