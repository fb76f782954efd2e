# The paper's randomisation schemes ("Constrained Policy Optimization" section).
# noise_scale is s_c in [0, 1]: the curriculum term that scales the noise and the damping range;
# the trainer raises it over training, this is its starting value.
noise_scale: 1.0
observation_noise:
  enabled: true
  std:                    # per block, in the observation's order (times s_c)
    base_height: 0.02
    orientation: 0.1
    linear_velocity: 0.05
    angular_velocity: 0.07
    joint_position: 0.02
    previous_actions: 0.0
    joint_velocity: 0.05
    command: 0.0
action_noise: {enabled: true, std: 0.04}       # rad, times s_c
gravity: {enabled: true, range: [0.95, 1.05]}  # times sim.gravity, per episode
torque_scale: {enabled: true, range: [0.5, 2.0]}   # s_t on the actuator output, per episode
link_mass: {enabled: true, range: [0.93, 1.07]}    # per link, per episode (robot rebuilt)
link_size: {enabled: true, range: [0.97, 1.05]}
actuator_damping: {enabled: true}              # K_damp ~ U[1 - s_c/4, 1], per episode
control_dt: {enabled: true, range: [0.00225, 0.00275]}  # s, per episode
