# @package _global_
# Robustness ("Results"): every evaluate scenario (tracking, control delay, weak actuator,
# gravity, pushes, payload, 200 Hz control, constraint following) for the final GCPO policy of
# guidance_ablation and for the trot controller, at full size, on the actuator network.
#   gcpo evaluate experiment=robustness checkpoint=<train run dir>
defaults:
  - override /scenario: all
reproduce:
  about: >-
    evaluate scenario=all for the GCPO policy of guidance_ablation (best.pt) beside the trot
    controller (paper: 17.5 ms delay RMS 0.1736 m/s, weak actuator, 1 g, pushes, +10 % payload).
  minutes: 40                # from scratch, an estimate (fit, data and gcpo as guidance_ablation's,
                             # then 11 min of evaluation measured with the cores shared)
  steps:
    actuator: [fit-actuator, fit_actuator.name=auto]
    reference: [gen-reference, gen_reference.name=auto, controller=trot_long_overlap,
                experiment=reference_robust, "actuator.path={actuator:weights}"]
    gcpo: [train, experiment=guidance_ablation, algo=gcpo, "actuator.path={actuator:weights}",
           "train.reference={reference:dataset}"]
    evaluate: [evaluate, experiment=robustness, "checkpoint={gcpo}/checkpoints/best.pt",
               "actuator.path={actuator:weights}"]
  plots:
    - [tracking, evaluate]
    - [torque, evaluate]
