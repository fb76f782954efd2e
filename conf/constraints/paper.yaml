# The paper's three degrees of constraints. Limits are the paper's where it states them
# (15 rad/s, 300 rad/s^2 for the hard constraints); the others are this project's choices.
# Foot eligible regions are boxes (half extents x, y, z in m) around the nominal foot positions
# in the base frame.
rho:                      # soft: added to the reward, coefficient x term
  enabled: true
  joint_speed: {limit: 12.0, coef: -0.01}
  joint_acceleration: {limit: 250.0, coef: -2.0e-8}   # a trot's touchdown spikes (2,000-4,000 rad/s^2)
                                  # cost -0.5/step at -1e-6, outweighing walking; the kappa limit
                                  # is the constrained update's job (hCPPO), not this term's
  foot_clearance: {desired_height: 0.08, coef: -2.0}
  foot_region: {half_extents: [0.12, 0.08, 0.12], coef: -1.0}
kappa:                    # hard: returned as the cost vector C_i every step
  joint_speed: {limit: 15.0}
  joint_acceleration: {limit: 300.0}
  foot_region: {half_extents: [0.18, 0.12, 0.18]}
  zmp: {support_margin: 0.05}      # m; a 2-foot support "polygon" is a segment, so it is dilated
  foot_contacts: {}
recovery:                 # reward added when a kappa cost returns to zero after a violation;
  enabled: true           # small: at 0.1 toggling a ZMP/contact violation paid as much as tracking
  joint_speed: 0.01
  joint_acceleration: 0.01
  foot_region: 0.01
  zmp: 0.01
  foot_contacts: 0.01
eta:                      # no-go: the episode terminates when any fires
  enabled: true
  grace_steps: 50         # not checked in the first 0.125 s, while the robot settles from its spawn state
  joint_speed: {limit: 25.0}
  joint_acceleration: {limit: 5000.0}
  foot_region: {half_extents: [0.28, 0.2, 0.28]}
  zmp: {max_distance: 0.6}         # u^eta, m from the centre of mass
  foot_contacts: {min_contacts: 1}
