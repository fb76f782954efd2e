# gcpo rollout: run a fixed controller in the environment and report what it measured.
defaults:
  - base
  - _self_
  - experiment: null
  - debug: null

stage: rollout
rollout:
  controller: stand        # stand: hold the nominal pose | replay: joint targets from a file
  duration_s: 5.0          # per episode, at the control rate
  num_envs: 4
  workers: 1               # processes; each steps num_envs / workers simulator instances
  integral_gain: 0.0       # stand: 1/s, integral action on the joint error (0 = pure PD hold)
  targets_file: null       # replay: parquet or CSV with one column per joint (LF_HAA, ...)
  save_trace: true         # write trace.parquet (per step, per environment)
