# gcpo train: PPO, aCPPO/hCPPO (algo=cppo) or Guided Constrained Policy Optimization (algo=gcpo),
# Alg. 1 of the paper. Trains on the actuator network with the paper's randomisation.
defaults:
  - base
  - algo: gcpo
  - policy: mlp
  - _self_
  - experiment: null
  - debug: null
  - override actuator: net          # fit it first: gcpo fit-actuator
  - override randomization: paper

stage: train
resume: null                        # a train run directory: continue from its checkpoints/last.pt;
                                    # own: this job's run directory if it holds one (SLURM requeue)
train:
  num_envs: 64
  workers: 2                        # processes stepping the environments (use every core)
  n_steps: 200                      # l_episode: steps per environment per policy iteration
  torch_threads: 1                  # torch threads while the environments step (a second one
                                    # competes with the workers for their cores: 6x slower, measured)
  update_threads: ${train.workers}  # torch threads for the PPO and guided updates, which run
                                    # while the workers wait (BENCHMARKS.md "Training throughput")
  reference: data/reference/trot.parquet   # D for the guided updates (gcpo only): gcpo gen-reference
  init_from: null                   # a checkpoint (.pt) whose policy starts the run (fine-tuning)
  checkpoint_every: 10              # policy iterations between checkpoints/last.pt
  export: false                     # also write TorchScript + ONNX of the final policy
  logger: csv                       # csv: metrics.csv; tensorboard: also TensorBoard event
                                    # files in <run>/tensorboard (pip install 'gcpo[tensorboard]';
                                    # tensorboard --logdir outputs/train)
  eval:                             # deterministic evaluation into metrics.csv (rl/evaluation.py)
    every: 10                       # policy iterations; 0: off
    commands: [[0.25, 0.0, 0.0], [0.5, 0.0, 0.0], [0.8, 0.0, 0.0]]
    seconds: 5.0                    # per episode; the nominal robot, no noise, eta off
    settle_s: 2.0                   # the RMS counts from here, after the command
    stand_s: 0.0                    # zero command this long first (a start from standing): the
                                    # tracking scenario's commands follow 3 s of standing, and
                                    # getting going from a standstill is a behaviour of its own
                                    # (clones of data without such starts stood on, measured)
    envs_per_command: 2
    seed: 12345                     # the same start states at every evaluation of every run
    keep: 0                         # the best this many evaluated policies kept (eval_<steps>.pt,
                                    # rl/runner.py)
    background: true                # in a child process at idle priority, while training goes on
                                    # (its figures join their row when done); false: in this one
