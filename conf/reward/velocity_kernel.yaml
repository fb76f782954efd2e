# Only the linear-velocity term, K(v_base - V_lin) scaled by a constant: the reward of the paper's
# constrained-vs-unconstrained experiment ("the logistic kernel as K(v_base - 0.7) scaled by a
# constant"). The constant is this project's: 4, so that a step's reward lies in [0, 1].
defaults:
  - paper
  - _self_
terms:
  linear_velocity: {coef: 4.0, curriculum: false}
  angular_velocity: {coef: 0.0, curriculum: false}
  torque: {coef: 0.0, curriculum: false}
  foot_acceleration: {coef: 0.0, curriculum: false}
  foot_slip: {coef: 0.0, curriculum: false}
  smoothness: {coef: 0.0, curriculum: false}
  orientation: {coef: 0.0, curriculum: false}
