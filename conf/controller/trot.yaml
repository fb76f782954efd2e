# The model-based trot controller (gcpo_cli/control/trot.py), fields of TrotParams.
name: trot
period: 0.3                # s, one gait cycle
duty: 0.7                  # fraction of the period a foot is on the ground
clearance: 0.05            # m, swing height
height: 0.45               # m, desired base height
raibert_gain: 0.1          # s, touchdown shift per m/s of velocity error
stance_gain: 0.75          # stance speed per m/s of velocity error
velocity_integral: 1.5     # 1/s, integral feedback on the velocity error
integral_limit: 0.6        # m/s, bound on what the integral adds to the stance speed; on the
                           # drive models (k_p 48, lag) 0.3 left the trot 20-30 % slow
                           # (0.17 / 0.43 / 0.65 m/s at 0.25 / 0.5 / 0.8), 0.6 reaches
                           # 0.23 / 0.48 / 0.77 and changes nothing on the ideal PD
attitude_gain: 1.5         # feet rotated against roll/pitch, per rad
swing_pitch_gain: 1.5      # the same for the pitch of swing feet (1.0: placed for the actual pitch)
attitude_damping: 0.01     # s
gravity_compensation: 0.3  # share of the weight fed forward through J^T F / k_p
yaw_gain: 0.0              # stance turning per rad/s of yaw-rate error; 1.0 turns it the wrong way
acceleration: 1.25         # m/s^2, ramp towards the commanded velocity
stand_below: 0.05         # zero command, ramped command below this: stop stepping, all feet
                           # down (0: step in place; a clone could not tell the two apart)
# Stance forces (trot_omni.yaml sets them; 0 here keeps the forward trot the shipped policy was
# cloned from): ground forces for the lateral and yaw-rate errors, fed forward as -J^T F / k_p.
lateral_force_gain: 0.0    # N per m/s of lateral velocity error, pushed by the stance feet
yaw_force_gain: 0.0        # N m per rad/s of yaw-rate error, the same
force_integral: 0.0        # 1/s, integral action on both
force_integral_limit: 0.5  # m/s and rad/s, the most the integral adds to the errors
force_gain_speed: 0.0      # m/s: the force gains fade with the forward command, reaching ...
force_gain_floor: 1.0      # ... this share of their value at that speed (0 speed: no fading)
lateral_stance_feedback: 1.0  # share of the stance-speed feedback applied sideways
swing_feedforward: 0.0     # share of the swing path's (I q_dd + k_d q_d) / k_p fed to swing legs
swing_inertia: [0.05, 0.12, 0.02]  # kg m^2, the leg about HAA, HFE, KFE (thigh 1.7 kg at ~0.2 m)
swing_feedforward_fade: 0.0  # share of the swing over which it fades in and out (no target steps)
landing_gain: 0.0            # s; late-swing target raised per m/s that the hip falls (early touchdowns)
centring_gain: 0.5         # touchdown shifted sideways against the feet's mean lateral drift (1.0: falls at 0.8 m/s)
# Gain scheduling on the ramped forward command: the gains above up to slow_speed, these from
# fast_speed on, blended between (the gains above bounce the robot off the ground at 0.8 m/s).
slow_speed: 0.5            # m/s
fast_speed: 0.6            # m/s
fast:
  stance_gain: 0.5
  raibert_gain: 0.05
  velocity_integral: 1.0
  integral_limit: 0.5
  attitude_damping: 0.0
  acceleration: 0.5
