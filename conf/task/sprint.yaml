# The simulator comparison's task: move forward as fast as feasible (gcpo_cli/compare/task.py has
# its state and reward). No command: the policy's state has none and the reward ignores it.
defaults:
  - velocity
  - _self_
name: sprint
max_episode_steps: 6400   # the paper's 6.4 k steps (16 s at 400 Hz)
command:
  forward: [0.0, 0.0]
  lateral: [0.0, 0.0]
  yaw_rate: [0.0, 0.0]
