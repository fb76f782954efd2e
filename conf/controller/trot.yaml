# The model-based trot controller (gcpo_cli/control/trot.py), fields of TrotParams. This file
# is the one source of its values (TrotParams has no defaults); what each gain does and what
# was measured when it was chosen: BENCHMARKS.md "Reference controller".
name: trot                 # the option's name (evaluate tells agents apart by it)
period: 0.3                # s, one gait cycle
duty: 0.7                  # fraction of the period a foot is on the ground (> 0.5: overlap)
clearance: 0.05            # m, swing height above the ground (scheduled: fast may set it)
swing_profile: cosine      # the swing path's shape: cosine (a cosine lift and a cubic Hermite in
                           # x-y; both jump in acceleration at lift-off and touchdown, the
                           # cosine by 2 pi^2 clearance / T_swing^2), smooth_lift (the lift
                           # 64 clearance s^3 (1-s)^3: zero speed and acceleration at both ends),
                           # smooth_xy (a quintic Hermite in x-y, zero end accelerations),
                           # smooth (both) or cosine_xy (the ground's motion plus a half cosine
                           # in x-y); BENCHMARKS.md "a swing path with smooth ends"
height: 0.45               # m, desired base height
raibert_gain: 0.1          # s, touchdown shift per m/s of velocity error
stance_gain: 0.75          # extra stance-foot speed per m/s of velocity error
velocity_integral: 1.5     # 1/s, integral of the velocity error in the stance speed
integral_limit: 0.6        # m/s, bound on what the integral adds to the stance speed; on the
                           # drive models (k_p 48, lag) 0.3 left the trot 20-30 % slow
                           # (0.17 / 0.43 / 0.65 m/s at 0.25 / 0.5 / 0.8), 0.6 reaches
                           # 0.23 / 0.48 / 0.77 and changes nothing on the ideal PD
attitude_gain: 1.5         # feet rotated against the measured roll/pitch, per rad
swing_pitch_gain: 1.5      # the same for the pitch of swing feet; 1.0 places them for the body's
                           # actual pitch (level ground), more over-corrects: a nose-down body
                           # then drives the front swing foot into the ground early (measured at
                           # 0.8 m/s: 1.0 instead of 1.5 cut the eta joint-acceleration spikes
                           # at touchdown from 32 to 7 in 4 x 9 s)
attitude_damping: 0.01     # s, the same per rad/s of roll/pitch rate
gravity_compensation: 0.3  # share of the weight fed forward through J^T F / k_p
yaw_gain: 0.0              # extra stance turning per rad/s of yaw-rate error; off, because the
                           # yaw rate oscillates at the gait frequency and 1.0 was measured to
                           # turn the robot the wrong way
acceleration: 1.25         # m/s^2 (and rad/s^2): the controller ramps towards the command
stand_below: 0.05          # below this ramped command (every axis, m/s and rad/s) with a zero
                           # command, the clock stops at the next phase with all four feet down
                           # and the robot stands still; 0: always stepping. A trot that steps
                           # in place at a zero command teaches a clone that cannot tell standing
                           # still (where it ends up) from stepping (what the data shows):
                           # measured, such clones stood when a command came after a stop.
# Stance forces (trot_omni.yaml sets them; 0 here keeps the forward trot the first shipped policy was
# cloned from): the ground forces a lateral-velocity and a yaw-rate error call for, shared over
# the stance feet and fed forward as -J^T F / k_p like the weight. Through PD drives at k_p 48
# the stance legs are a lateral spring that, under the body's mass, resonates near 0.7 Hz: at a
# 2-3 Hz gait, foot targets moved sideways do not move the body (measured: the stance feet moved
# against their targets and a 0.5 rad/s yaw command turned it 0.0).
lateral_force_gain: 0.0    # N per m/s of lateral velocity error, pushed by the stance feet
yaw_force_gain: 0.0        # N m per rad/s of yaw-rate error, the same
force_integral: 0.0        # 1/s; the forces act on e + force_integral * int(e), so that a steady
                           # command is reached in full
force_integral_limit: 0.5  # m/s and rad/s, the bound on that integral
force_gain_speed: 0.0      # m/s: the force gains fade with the ramped forward command, reaching
force_gain_floor: 1.0      # ... this share of their value at that speed and beyond (0 speed: no
                           # fading); gains that hold a turn in place to 0.03 rad/s RMS
                           # (200 N m s/rad) threw a 0.8 m/s trot off its feet, whose own yaw
                           # sway is ~0.5 rad/s RMS
lateral_stance_feedback: 1.0  # share of the stance-speed feedback (stance_gain,
                           # velocity_integral) applied sideways; through the soft lateral spring
                           # the body's response to stance-foot motion at the gait frequency is
                           # inverted, so this feedback runs away (measured: 0.3 m/s lateral
                           # rolled the robot over at 2 m/s); the lateral force takes its place
# Swing feed-forward: the joint offset (I q_dd + k_d q_d) / k_p that lets the PD drives follow the
# swing path. Without it, at 0.8 m/s on actuator=sea the hip lagged its swing target by 0.3 rad
# (the thigh's 1.7 kg at ~0.2 m under ~100 rad/s^2, and the drive's damping, explain it): the
# front foot swung through late, landed at ~2 m/s, bounced, and fewer than two feet were down on
# 17 % of steps. A share of it, scheduled with speed (fast): the full offset threw a 0.8 m/s
# trot off its feet, 0.4 of it one walking sideways.
swing_feedforward: 0.0     # share of the offset fed to swing legs
swing_inertia: [0.05, 0.12, 0.02]  # kg m^2, I: a rough inertia of the leg about HAA, HFE, KFE
swing_feedforward_fade: 0.0  # share of the swing over which it fades in after lift-off and out
                           # before touchdown: unfaded, the targets jumped by up to ~0.9 rad in
                           # one step there, and a policy cloned from such data did not walk
landing_gain: 0.0          # s: late in the swing (from mid-swing, ramped in over a fifth of it)
                           # the swing foot's target is raised by this much per m/s that its hip
                           # falls (base heave and pitch rate; early touchdowns)
liftoff_damping_fade: 0.0  # force stance: share of the swing over which the drive's damping on the
                           # measured joint speeds, k_d qd / k_p, is still fed to a lifted leg,
                           # fading from 1 at lift-off (0: off)
# How the stance legs carry the body (gcpo_cli/control/balance.py): position (foot targets moved
# kinematically, the drives' springs carrying the weight, plus the fed-forward forces above) or
# force (the stance legs push the forces a body wrench calls for, through targets at the measured
# joints plus the spring's stretch for that torque; gravity_compensation and the lateral and yaw
# forces then do nothing, and the stance-foot speed only sets the swing's landing speed).
stance_mode: position
touchdown_depth: 0.0       # m: the swing path ends this far below the ground (smoothstep in over
                           # the swing), so that a foot lagging its path still lands on time
attitude_filter_s: 0.0     # s: roll and pitch from a complementary filter of this time constant
                           # (the base rates integrated, the observed attitude mixed in:
                           # gcpo_cli/control/attitude.py); 0: as observed
balance:                   # stance_mode force only: the body's PD laws, as accelerations
  height_gain: 250.0       # 1/s^2 per m
  height_damping: 25.0     # 1/s
  height_integral: 0.0     # 1/s^3 per m s of integrated height error (its share at most g)
  height_adaptation: 0.0   # m: the height target rises by this much as the integral's share
                           # reaches the weight (drives giving half their torque, held a while;
                           # needs height_integral > 0): straighter stance knees need less
                           # torque. Under the paper's torque scale U[0.5, 2] the trot's falls
                           # were all at s_t < 0.7, its stance knees asking ~21 N m of drives
                           # that gave 17.5-24.5 (trot_adaptive_height.yaml)
  attitude_gain: 250.0     # 1/s^2 per rad (roll, pitch)
  attitude_damping: 25.0   # 1/s
  velocity_gain: 2.0       # 1/s, planar
  velocity_integral: 0.0   # 1/s^2, on the integrated planar velocity error
  yaw_gain: 5.0            # 1/s
  yaw_integral: 0.0        # 1/s^2, on the integrated yaw-rate error (bounded by
                           # force_integral_limit / force_integral)
  friction: 0.6            # friction cone the tangential forces are clipped to
  lead: 0.005              # s, the measured joints led by the drive's delay
  damping_compensation: 1.0  # share of the drive's damping k_d qd fed forward in stance
  unload_lead: 0.0         # s: the load reaches zero this long before lift-off
  unloaded_damping: 0.0    # share of the drive's damping k_d qd fed forward on the unloaded share
                           # of a stance leg (damping_compensation pays it on the loaded share)
  regularisation: 0.01     # the cost of a foot's force, over its load share (balance.py)
  torque_weighting: null   # null: that cost on the force; lambda: on the joint torques it takes,
                           # plus lambda of the force (balance.distribute). 0.05: the stance
                           # knees at 15-20 N m instead of 25-31, walks at torque scale 0.75
                           # (0 falls, 25 without), but kappa qdd 6.8 / 13.1 % at 0.5 / 0.8 m/s
                           # against 4.0 / 9.8 (BENCHMARKS.md "Reference controller")
centring_gain: 0.5         # touchdown shifted sideways against the measured mean lateral offset
                           # of all four feet from nominal: without it the feet are left behind
                           # in lateral walking and leave the eta region (1.0: falls at 0.8 m/s)
# Gain scheduling on the ramped forward command |v_x|: the gains above hold up to slow_speed,
# the values in fast from fast_speed on, linearly blended between. One set did not serve both:
# gains that track 0.5 m/s to 0.1 m/s RMS bounce the robot off the ground (all feet in the air)
# at 0.8 m/s. fast may set any of TrotParams' SCHEDULED gains.
slow_speed: 0.5            # m/s
fast_speed: 0.6            # m/s
fast:
  stance_gain: 0.5
  raibert_gain: 0.05
  velocity_integral: 1.0
  integral_limit: 0.5
  attitude_damping: 0.0
  acceleration: 0.5
