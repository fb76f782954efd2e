# gcpo gen-reference: run the trot controller over a command schedule (the paper's in_user)
# and record the observation and the controller's action at every control step.
defaults:
  - base
  - controller: trot
  - _self_
  - experiment: null
  - debug: null

stage: gen-reference
gen_reference:
  name: trot                 # data/reference/<name>.parquet (+ .json); auto: trot-<config digest>
  num_envs: 4
  workers: 1
  settle_s: 1.0              # excluded from the "settled" statistics at the start of a segment
  fall_cut_s: 0.25           # data this long before a fall is dropped with the fall
  schedule:                  # segments run one after another, in every environment
    - {command: [0.0, 0.0, 0.0], duration_s: 10.0}
    - {command: [0.25, 0.0, 0.0], duration_s: 10.0}
    - {command: [0.5, 0.0, 0.0], duration_s: 10.0}
    - {command: [0.8, 0.0, 0.0], duration_s: 10.0}
    - {command: [0.0, 0.3, 0.0], duration_s: 10.0}
    - {command: [0.0, -0.3, 0.0], duration_s: 10.0}
    - {command: [0.0, 0.0, 0.5], duration_s: 10.0}
    - {command: [0.0, 0.0, -0.5], duration_s: 10.0}
  random_segments: 0         # extra segments with commands drawn from task.command ranges
  random_duration_s: 5.0
  restart_each_segment: true # every segment starts from a fresh stance (its own episode)
