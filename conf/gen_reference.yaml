# gcpo gen-reference: run the trot controller over a command schedule (the paper's in_user)
# and record the observation and the controller's action at every control step, on the drives
# the policy trains on (the actuator network: fit it first, gcpo fit-actuator), with DART's
# injected noise.
defaults:
  - base
  - controller: trot
  - _self_
  - experiment: null
  - debug: null
  - override actuator: net   # the drives train uses; actuator=pd / sea for the analytic ones

stage: gen-reference
constraints:
  eta: {enabled: false}      # only real falls end a reference episode (eta is a training device)
gen_reference:
  name: trot                 # data/reference/<name>.parquet (+ .json); auto: trot-<config digest>
  num_envs: 8
  workers: 1
  settle_s: 1.0              # excluded from the "settled" statistics at the start of a segment
  fall_cut_s: 0.25           # data this long before a fall is dropped with the fall
  action_noise:              # DART (Laskey et al. 2017): the trot acts through this noise, its
    std: 0.05                # clean action stays the label; rad, on every joint target (0: off)
    spread: constant         # constant: every env at std; linear: env i at std * i / (N - 1)
    hold_steps: 1            # control steps each draw is held
  delay_ms: 0.0              # control delays U[0, d] ms at every step (evaluate scenario=delay's),
                             # d from 0 in the first environment to this in the last; the label
                             # stays the action of the observed state (0: off)
  weak_drives:               # one drive at gain x its position gain in the first share of the
    share: 0.0               # environments (evaluate scenario=weak_actuator's; 0: off), the
    gain: 0.5                # drives from a seeded permutation of the 12 (the paper: 24 of 48);
                             # 12 weak environments weaken each drive once (reference_robust)
  schedule:                  # in every environment, one after another; restart: a fresh stance.
    # Starts and stops at every speed, not only steady gaits: a clone of data where every
    # command began from a fresh stance stood still when a command came while it stood, and one
    # start per speed was too few for 0.25 m/s (measured). After 0.8 m/s the run restarts:
    # perturbed, the trot comes out of it slow.
    - {command: [0.0, 0.0, 0.0], duration_s: 1.0}
    - {command: [0.25, 0.0, 0.0], duration_s: 3.0}
    - {command: [0.0, 0.0, 0.0], duration_s: 1.5}
    - {command: [0.15, 0.0, 0.0], duration_s: 3.0}
    - {command: [0.0, 0.0, 0.0], duration_s: 1.5}
    - {command: [0.5, 0.0, 0.0], duration_s: 4.0}
    - {command: [0.25, 0.0, 0.0], duration_s: 3.0}
    - {command: [0.0, 0.0, 0.0], duration_s: 1.5}
    - {command: [0.35, 0.0, 0.0], duration_s: 3.0}
    - {command: [0.0, 0.0, 0.0], duration_s: 1.5}
    - {command: [0.25, 0.0, 0.0], duration_s: 3.0}
    - {command: [0.5, 0.0, 0.0], duration_s: 4.0}
    - {command: [0.0, 0.0, 0.0], duration_s: 1.5}
    - {command: [0.65, 0.0, 0.0], duration_s: 4.0}
    - {command: [0.0, 0.0, 0.0], duration_s: 1.0, restart: true}
    - {command: [0.8, 0.0, 0.0], duration_s: 5.0}
    - {command: [0.8, 0.0, 0.0], duration_s: 4.0, restart: true}
    - {command: [0.0, 0.0, 0.0], duration_s: 1.0, restart: true}
    - {command: [0.0, 0.3, 0.0], duration_s: 4.0}
    - {command: [0.0, 0.0, 0.0], duration_s: 1.0, restart: true}
    - {command: [0.0, -0.3, 0.0], duration_s: 4.0}
    - {command: [0.0, 0.0, 0.0], duration_s: 1.0, restart: true}
    - {command: [0.0, 0.0, 0.5], duration_s: 3.0}
    - {command: [0.0, 0.0, 0.0], duration_s: 1.0, restart: true}
    - {command: [0.0, 0.0, -0.5], duration_s: 3.0}
  random_segments: 0         # extra segments with commands drawn from task.command ranges
  random_duration_s: 5.0
  restart_each_segment: false  # the default of a segment's restart (the first always restarts)
