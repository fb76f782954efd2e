# The seven reward terms of the paper's reward table; r = sum_i coef_i * k_i * term_i, where
# k_i = curriculum_scale for terms marked curriculum (the penalties) and 1 otherwise.
# The paper gives no coefficient values; these are this project's.
curriculum_scale: 1.0     # k_c: the trainer raises it over training (Hwangbo et al. 2019)
terms:
  linear_velocity: {coef: 1.0, curriculum: false}     # K(v_base - V_lin)
  angular_velocity: {coef: 0.5, curriculum: false}    # K(w_base - V_ang)
  torque: {coef: -2.0e-5, curriculum: true}           # ||tau||^2
  foot_acceleration: {coef: -0.5, curriculum: true}   # sum_i ||v_foot,t - v_foot,t-1||^2
  foot_slip: {coef: -0.5, curriculum: true}           # sum over stance feet ||v_foot||^2
  smoothness: {coef: -5.0, curriculum: true}          # ||J_t - J_t-1||^2
  orientation: {coef: -1.0, curriculum: true}         # roll^2 + pitch^2
