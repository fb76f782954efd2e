# gcpo fit-actuator: collect drive data with the analytic drive model (or read a user's real log)
# and fit the actuator network of Hwangbo et al. (2019) to it.
defaults:
  - base
  - controller: trot          # the trot scenario of the collection
  - _self_
  - experiment: null
  - debug: null
  - override actuator: sea    # the drive that produces the data

stage: fit-actuator
constraints:
  eta: {enabled: false}       # collection: only real falls end a stretch of data
fit_actuator:
  name: anydrive              # data/actuator/<name>.parquet, .pt, .torchscript.pt, .json; auto: anydrive-<digest>
  logs: null                  # real drive logs instead of collecting: a path or [a.csv,b.parquet] (format in README)
  log_rate_hz: null           # every joint's sample rate, checked; null: each joint's own, read from time_s
  collect:                    # gcpo_cli/stages/drive_data.py, fields of CollectParams
    num_envs: 4
    hang_s: 15.0              # base held in the air, joints excited by random steps and chirps
    stand_s: 15.0             # on the ground, the same excitation scaled by stand_scale
    trot_s: 30.0              # the trot controller with random commands
    hang_height: 0.3          # m the base is lifted for hanging
    step_amplitude: 0.5       # rad, random step targets around the nominal pose
    chirp_amplitude: 0.3      # rad
    chirp_hz: [0.5, 10.0]     # frequencies a chirp sweeps between
    piece_s: [0.1, 0.8]       # s, durations of the steps and chirps
    stand_scale: 0.25         # excitation while standing, share of the hanging amplitude
    command_s: 2.0            # s, trot: a new random command this often
  network:
    hidden: [32, 32, 32]      # softsign MLP; three hidden layers as in Hwangbo et al.'s released code
    spacing: 3                # control steps between the history samples (t, t-3, t-6)
  train:                      # gcpo_cli/actuator/fit.py, fields of TrainParams
    epochs: 200
    batch_size: 2048
    min_batches: 32           # Adam steps an epoch at least: a short log's batches are smaller
    lr: 1.0e-3
    patience: 10              # epochs without a better validation RMSE before stopping
  split:
    block_s: 2.0              # time blocks of each segment, shared by its joints; whole blocks go to validation
    val_fraction: 0.2
    min_blocks: 5             # a short log: block_s halved until there are this many (a block >= 8 histories)
  baseline:                   # the ideal PD the network is compared with, on the same data
    kp: ${actuator.kp}
    kd: ${actuator.kd}
    torque_limit: ${actuator.torque_limit}
