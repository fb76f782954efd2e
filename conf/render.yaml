# gcpo render: videos of a policy (checkpoint=) and of the model-based controllers, side by side
# and headless: a row per simulator, a column per agent, each panel's camera following its robot.
# On the nominal robot with no noise and eta terminations off (only falls end an episode), as in
# gcpo evaluate. Needs the video extra: pip install 'gcpo[video]'.
defaults:
  - base
  - _self_
  - experiment: null
  - debug: null
  - override actuator: net          # the drives the policy was trained on
  - override constraints: paper

stage: render
checkpoint: null                    # a train run directory or .pt file: the agent `policy`
constraints:
  eta: {enabled: false}             # watched (the overlay names what broke), not enforced
render:
  agents: [policy]                  # columns: policy (checkpoint=) and/or conf/controller
                                    # options (trot, trot_omni)
  sims: null                        # rows: pybullet (software renderer) and/or mujoco (needs an
                                    # offscreen OpenGL: MUJOCO_GL=egl, the default here, or
                                    # osmesa); null: the sim= group alone
  commands:                         # [forward m/s, lateral m/s, yaw rad/s, seconds], in order
    - [0.0, 0.0, 0.0, 1.0]
    - [0.5, 0.0, 0.0, 4.0]
    - [0.8, 0.0, 0.0, 3.0]
    - [0.0, 0.0, 0.5, 3.0]
  duration_scale: 1.0               # every segment's seconds times this (debug=smoke shrinks)
  fps: 25                           # frames per simulated second, so the video plays in real
                                    # time; 1 / (fps * control_dt) must be an integer
  width: 480                        # px per panel (even)
  height: 360
  overlay: true                     # command, measured twist, broken kappa terms, falls
  camera:
    distance: 2.2                   # m from the base
    azimuth_deg: 120                # the direction it looks along (0: +x, the robot's start
                                    # heading; 90: +y): from ahead and to the robot's right
    elevation_deg: -20              # negative: looking down
    fov_deg: 45                     # vertical
    target_height: 0.35             # m: the point looked at, above the base's x-y
  gif:
    width: 320                      # px of the whole tiled picture; null: no GIF
    every: 2                        # keep every n-th frame (12.5 fps from 25)
