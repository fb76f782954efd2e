# Track a commanded base velocity (forward, lateral, yaw rate), drawn once per episode.
name: velocity
max_episode_steps: 2000   # 5 s at 400 Hz; time-limit truncation, not termination
resample_s: null          # null: one command per episode; else a new one every this many s
command:
  forward: [-1.0, 1.0]    # m/s
  lateral: [-0.5, 0.5]    # m/s
  yaw_rate: [-1.0, 1.0]   # rad/s
command_axes: all         # all: uniform in the box; one: one axis drawn, the others 0
initial_joint_noise: 0.05 # rad, uniform, around the nominal pose
fall:                     # always on (not a paper term): ends episodes that η does not catch
  min_base_height: 0.25   # m (it stands at 0.445): a robot down on its knees is fallen. At
                          # 0.15 the trot, collapsed at torque scale ~0.5, lay at 0.15-0.20 m
                          # uncounted on 14 % of a randomised recording's steps (measured)
  max_tilt: 1.2           # rad, roll or pitch
