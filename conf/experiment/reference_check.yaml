# @package _global_
# The reference controller's acceptance check (issue "The reference controller"): every command
# of the task from a fresh stance, 10 s each, 4 environments, randomisation and DART noise off;
# statistics settle after 1 s.
#   gcpo gen-reference experiment=reference_check actuator=sea controller=trot_omni
defaults:
  - override /randomization: none
gen_reference:
  name: reference_check
  num_envs: 4
  settle_s: 1.0
  action_noise: {std: 0.0}
  restart_each_segment: true
  schedule:
    - {command: [0.25, 0.0, 0.0], duration_s: 10.0}
    - {command: [0.5, 0.0, 0.0], duration_s: 10.0}
    - {command: [0.8, 0.0, 0.0], duration_s: 10.0}
    - {command: [1.0, 0.0, 0.0], duration_s: 10.0}
    - {command: [0.0, 0.3, 0.0], duration_s: 10.0}
    - {command: [0.0, -0.3, 0.0], duration_s: 10.0}
    - {command: [0.0, 0.5, 0.0], duration_s: 10.0}
    - {command: [0.0, -0.5, 0.0], duration_s: 10.0}
    - {command: [0.0, 0.0, 0.5], duration_s: 10.0}
    - {command: [0.0, 0.0, -0.5], duration_s: 10.0}
    - {command: [0.0, 0.0, 1.0], duration_s: 10.0}
    - {command: [0.0, 0.0, -1.0], duration_s: 10.0}
    - {command: [0.5, 0.0, 0.5], duration_s: 10.0}
