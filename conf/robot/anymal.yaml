# ANYmal (B): the project's own parametric description, built from the published figures in
# ../shared/reference/anymal_b.md. Values are for the LF leg; gcpo_cli.robot mirrors y for the
# right legs and x for the hind legs. SI units. One source for every simulator backend.
name: anymal_b
base:
  mass: 17.0
  com: [0.0117, -0.0014, 0.0540]
  inertia: [0.2481, 0.6502, 0.6209, 0.0011, -0.0039, -0.0021]  # ixx iyy izz ixy ixz iyz
hip:
  mass: 1.442
  com: [0.0628, -0.0047, 0.0017]
  inertia: [0.001775, 0.001701, 0.001961, 0.000012, -0.000009, -0.000058]
thigh:
  mass: 1.699
  com: [-0.0002, 0.0548, -0.2095]
  inertia: [0.013144, 0.012758, 0.002091, 0.0, 0.000024, -0.001586]
shank:
  mass: 0.21
  com: [0.029, -0.004, -0.011]
  inertia: [0.003769, 0.004004, 0.000418, -0.000077, -0.000152, -0.000322]
kinematics:
  haa_origin: [0.277, 0.116, 0.0]      # base -> HAA (axis x)
  hfe_origin: [0.0635, 0.04095, 0.0]   # hip -> HFE (axis y)
  kfe_origin: [0.0, 0.109, -0.25]      # thigh -> KFE (axis y)
  foot_adapter: [0.1, -0.02, 0.0]      # shank -> foot adapter (fixed)
  foot_offset: [0.0, 0.0, -0.263]      # adapter -> foot centre (-0.28625 + 0.02325)
foot_radius: 0.031
collision:
  base_box: {size: [0.531, 0.27, 0.24], xyz: [0.0, 0.0, 0.08]}
  base_hip_cylinder: {radius: 0.05, length: 0.1, xyz: [0.227, 0.116, 0.0]}   # axis x, mirrored
  belly_box: {size: [0.531, 0.02, 0.07], xyz: [0.0, 0.0, -0.09]}
  hip_cylinder: {radius: 0.08, length: 0.1, xyz: [0.0635, -0.009, 0.0]}     # axis y
  thigh_box: {size: [0.08, 0.04, 0.25], xyz: [0.0, 0.035, -0.125]}
  shank_cylinder: {radius: 0.015, length: 0.286}                            # along the adapter
joint_limits:
  position: 6.28   # rad, symmetric
  velocity: 15.0   # rad/s (description metadata; the constraints carry the paper's limits)
  effort: 80.0     # Nm (description field); applied torques are clipped by the actuator
# Nominal standing pose for the front legs (HAA, HFE, KFE); hind legs use (HAA, -HFE, -KFE),
# which puts the knees in ANYmal's usual "X" stance.
nominal_front: [0.0, 0.4, -0.8]
# Per-link scale factors (base, then hip/thigh/shank of each leg). 1.0 = the published robot;
# the link randomisation replaces them per episode and the robot is rebuilt.
link_mass_scale: 1.0
link_size_scale: 1.0
