# The model-based trot controller (gcpo_cli/control/trot.py), fields of TrotParams.
name: trot
period: 0.3                # s, one gait cycle
duty: 0.7                  # fraction of the period a foot is on the ground
clearance: 0.05            # m, swing height
height: 0.45               # m, desired base height
raibert_gain: 0.05         # s, touchdown shift per m/s of velocity error
stance_gain: 0.5           # stance speed per m/s of velocity error
velocity_integral: 1.0     # 1/s, integral feedback on the velocity error
integral_limit: 0.2        # m/s, bound on what the integral adds to the stance speed
attitude_gain: 1.5         # feet rotated against roll/pitch, per rad
attitude_damping: 0.0      # s
gravity_compensation: 0.3  # share of the weight fed forward through J^T F / k_p
yaw_gain: 0.0              # stance turning per rad/s of yaw-rate error; 1.0 turns it the wrong way
acceleration: 1.0          # m/s^2, ramp towards the commanded velocity
centring_gain: 0.5         # touchdown shifted sideways against the feet's mean lateral drift (1.0: falls at 0.8 m/s)
