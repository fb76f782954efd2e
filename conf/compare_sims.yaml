# gcpo compare-sims: the paper's simulator and actuator-model comparison ("Simulation"). PPO with
# the same hyperparameters for every simulator x actuator model on the forward-sprint task
# (34-dim state, reward 0.3 v_x - 4e-5 |tau|^2, gamma 0.998, episodes of 6.4 k steps).
defaults:
  - base
  - algo: ppo
  - policy: mlp
  - _self_
  - experiment: null
  - debug: null
  - override task: sprint
  - override constraints: none      # only falls end an episode

stage: compare-sims
compare:
  sims: [pybullet, mujoco]          # options of conf/sim/
  actuators: [pd, sea, net, sea_feedforward, sea_damping]   # options of conf/actuator/
  sims_table_actuator: net          # the simulator table compares the sims with this actuator
  net_path: null                    # the network the 'net' runs use (null: conf/actuator/net.yaml's)
  num_envs: 12                      # the paper's 12 parallel environments
  workers: 2
  n_steps: 6400                     # per environment per iteration: 12 x 6400 = 76.8 k samples
  iterations: 3                     # per run; the paper's 10 M steps take 131 (time extrapolated)
  paper_steps: 10000000             # the step count the training time is quoted for
  torch_threads: 1
  gait:                             # the final policy, deterministic (gcpo_cli/compare/gait.py)
    seconds: 10.0
    num_envs: 4
    used_joint_speed: 0.5           # rad/s RMS: a leg whose joints move less is "not used"
algo:
  ppo:
    gamma: 0.998                    # the paper's discount for this task
