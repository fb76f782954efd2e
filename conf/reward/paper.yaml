# The seven reward terms of the paper's reward table; r = sum_i coef_i * k_i * term_i, where
# k_i = curriculum_scale for terms marked curriculum (the penalties) and 1 otherwise.
# The paper gives no coefficients and does not say how its kernel's argument is scaled; these
# are this project's, chosen so that walking pays: measured per term for a standing robot and for
# the trot controller (README "Reward", `python benchmarks/reward_terms.py`), the trot earns
# more than standing at every forward command of the task. Unscaled, K(0.5) = 0.235 of the
# kernel's 0.25 went to a robot standing under a 0.5 m/s command.
curriculum_scale: 1.0     # k_c: the trainer raises it over training (Hwangbo et al. 2019)
terms:
  linear_velocity: {coef: 4.0, curriculum: false, kernel_scale: 5.0}   # K(c (v_base - V_lin))
  angular_velocity: {coef: 1.0, curriculum: false, kernel_scale: 1.0}  # K(c (w_base - V_ang)); a trot rocks at ~0.5 rad/s
  torque: {coef: -2.0e-5, curriculum: true}           # ||tau||^2
  foot_acceleration: {coef: -0.1, curriculum: true}   # sum_i ||v_foot,t - v_foot,t-1||^2
  foot_slip: {coef: -0.25, curriculum: true}          # sum over stance feet ||v_foot||^2
  smoothness: {coef: -5.0, curriculum: true}          # ||J_t - J_t-1||^2
  orientation: {coef: -1.0, curriculum: true}         # roll^2 + pitch^2
