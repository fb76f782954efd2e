# The omnidirectional trot: trot.yaml's controller with a slower gait, stance forces for the
# lateral and yaw commands, a swing feed-forward and a landing term at speed
# (gcpo_cli/control/trot.py). Measured with
#   gcpo gen-reference experiment=reference_check actuator=sea controller=trot_omni
# (BENCHMARKS.md "Reference controller"): turns and walks sideways where trot.yaml barely moves,
# trots at 0.8 m/s on two feet (99.2 % of steps), with 2-6x fewer kappa joint-acceleration
# violations; but at forward speed its touchdowns pass the eta limit (5,000 rad/s^2), so with eta
# on it terminates where trot.yaml does not. The learning benchmark's default teacher (the
# shipped policy's is trot_force_torque); not yet gen-reference's default (issue "The reference controller").
defaults:
  - trot
  - _self_

name: trot                 # evaluate's agent: still the trot controller
period: 0.5                # s; 0.3 with duty 0.7 left a 0.09 s swing the drives (k_p 48, lag)
                           # could not follow: swing feet dragged, and the swing accelerations
                           # broke the kappa limit on 20-41 % of steps
duty: 0.55
clearance: 0.08            # m; 0.05 dragged the feet at 0.5 m/s lateral (falls)
lateral_force_gain: 150.0
yaw_force_gain: 200.0
force_integral: 2.0
force_gain_speed: 0.3
force_gain_floor: 0.15
lateral_stance_feedback: 0.0  # the kinematic lateral feedback ran away (rolled over at 2 m/s)
swing_feedforward: 0.1     # share of the swing feed-forward up to slow_speed (0.2 fell at 0.5 m/s
                           # sideways in 2 of 4 trials, 0.4 in most) ...
swing_feedforward_fade: 0.05  # unfaded, a policy cloned from its data did not walk
fast:
  swing_feedforward: 0.7   # ... and from fast_speed on (0.8 m/s: two feet down on 83 % -> 99 %;
                           # 1.0 fell)
  swing_pitch_gain: 1.0    # swing feet for the body's actual pitch (1.5 sent them into the ground)
  landing_gain: 0.01       # s; late swing raised as the hips fall: at 0.7-0.9 m/s eta strikes
                           # 21 -> 8, two feet 97.0 -> 98.8 %, forward RMS 0.109 -> 0.121 m/s
centring_gain: 0.0         # the lateral force holds the pattern under the body (0.5 with a
                           # lateral force of 300 tracked +-0.3 m/s to 0.05 m/s, 0 with 150 to 0.04)
