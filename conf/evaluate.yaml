# gcpo evaluate: the paper's robustness experiments for a trained policy (checkpoint=<run dir
# or .pt>) or for the trot controller (controller=trot), on the nominal robot, no noise, eta
# terminations off (only falls end an episode).
defaults:
  - base
  - controller: policy        # the checkpoint's policy; controller=trot for the baseline
  - scenario: tracking        # one of conf/scenario/, or all
  - _self_
  - experiment: null
  - debug: null
  - override actuator: net    # the drives the policy was trained on
  - override constraints: paper

stage: evaluate
checkpoint: null              # a train run directory (its checkpoints/last.pt) or a .pt file
constraints:
  eta: {enabled: false}       # evaluation watches the constraints, it does not enforce them
perturb:                      # set from the command line; replaces the scenario's grid value
  delay_ms: null              # --delay-ms: control delay drawn from U[0, d] ms every step
  gravity: null               # --gravity: m/s^2
  push_n: null                # --push-n: N, horizontal, at push_at_s (scenario, else evaluate's)
  push_s: null                # --push-s: s
  push_deg: null              # direction, deg (0 forward, 90 left)
  weak_joint: null            # --weak-joint: e.g. LF_KFE, its gain set to weak_kp
  weak_kp: null               # Nm/rad (default 24, the paper's)
  payload: null               # --payload: fraction of base mass added (0.1 = +10 %)
  control_hz: null            # --control-hz: 400/k for an integer k
evaluate:
  num_envs_max: 64            # episodes run in parallel at most (more run in batches)
  workers: 2
  episodes: null              # episodes per variant, overriding every scenario's own
  duration_scale: 1.0         # every duration of every scenario times this (debug=smoke shrinks)
  trace_episodes: 2           # per variant, episodes whose per-step trace is written
  push_at_s: 2.0              # s, when a push starts in a scenario that sets no push_at_s of its own
  settle_s: 1.0               # excluded from the "settled" RMS at the start of a segment
  spawn_s: 0.1                # excluded from contact and violation counts after a (re)spawn
  torque_bin_mps: 0.1         # width of the measured forward-velocity bins for torque
  compare_trot: null          # also run the trot controller (null: only for scenario=all)
  torch_threads: 1

hydra:
  help:
    header: |
      gcpo evaluate: the paper's robustness experiments for checkpoint=<train run dir or .pt>
      or controller=trot; scenario=all runs every scenario for the policy and the trot.

      Options (each sets perturb.<key> in every scenario it runs):
        --delay-ms D     control delay drawn from U[0, D] ms at every step
        --gravity G      gravity, m/s^2
        --push-n F       horizontal push on the base, N (at the scenario's push_at_s)
        --push-s S       push duration, s
        --weak-joint J   joint whose drive gain drops to perturb.weak_kp (24), e.g. LF_KFE
        --payload P      base mass added, as a fraction (0.1 = +10 %)
        --control-hz R   controller rate, 400/k Hz (drives stay at 400 Hz)
