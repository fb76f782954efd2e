# No domain randomisation: the nominal robot, gravity and step time, no noise.
noise_scale: 0.0
observation_noise: {enabled: false}
action_noise: {enabled: false}
gravity: {enabled: false}
torque_scale: {enabled: false}
link_mass: {enabled: false}
link_size: {enabled: false}
actuator_damping: {enabled: false}
control_dt: {enabled: false}
