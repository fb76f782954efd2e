# Guided Constrained Policy Optimization (Alg. 1). cppo and ppo extend this file.
name: gcpo
lr: 3.0e-4                          # Adam, PPO updates (initial rate)
ppo:                                # gcpo_cli/rl/ppo.py, fields of PPOParams
  clip: 0.2                         # epsilon
  epochs: 5
  minibatches: 4
  value_coef: 0.5                   # c1
  entropy_coef: 0.0                 # c2
  max_grad_norm: 1.0
  target_kl: 0.02                   # epochs stop early once the approximate KL passes 1.5 x this
  gamma: 0.995                      # horizon 1/(1-gamma) = 200 steps = 0.5 s at 400 Hz: longer than
                                    # a 0.3 s gait cycle (0.99 gave 0.25 s, shorter than one)
  lam: 0.95
  lr_schedule: adaptive             # or fixed; adaptive: /1.5 above 2 x target_kl, x1.5 below half
schedule:                           # Alg. 1's inputs (gcpo_cli/rl/algorithm.py)
  outer_iterations: 40              # H_a
  c_max: 128000                     # environment steps per outer iteration, times (1 - alpha)
  s_max: 100000                     # it_max of a guided update at alpha = 1 (pairs x rounds)
  lambda_d: -0.15                   # alpha = exp(lambda_d t)
  hard_iterations: 10               # H_h
  c_max_hard: 25600                 # c^h_max
  hard_alpha: 0.0                   # gcpo, not in the paper: a guided update of hard_alpha s_max
                                    # before each hCPPO iteration (0: Alg. 1 as written)
guided:                             # gcpo_cli/rl/guided.py, fields of GuidedParams
  mode: fit                         # fit: to convergence in minibatches; literal: Alg. 1 as written
  n_batch: 10                       # literal: full-batch steps per update
  minibatch: 4096                   # fit: pairs per Adam step (it_max = alpha s_max pair visits)
  val_fraction: 0.05                # fit: episodes of D held out for guided_mse_val
  start_weight: 20.0                # fit: pairs just after a standing robot is told to move,
  start_window_s: 0.1               # drawn this many times as often (rl/guided.py); 1: uniform
  touchdown_weight: 1.0             # fit: pairs of the first touchdown_window_s after a foot
  touchdown_window_s: 0.03          # lands, drawn this many times as often (1: off)
  obs_noise: 0.0                    # the randomisation's observation-noise std times this, added
                                    # to D's states in every guided and imitation minibatch (the
                                    # labels stay clean; 0: off)
  lr: 1.0e-3
  entropy_decrease: 0.05            # subtracted from every log-std after each guided update
  min_log_std: -2.5
freeze_norm: true                   # gcpo: the observation normaliser stays D's (re-normalising on
                                    # rollouts would change the imitated policy under it); also
                                    # frozen whenever train.init_from gives the policy
imitation:                          # an imitation term in every RL update (rl/guided.py); not in
  coef: 0.0                         # the paper: coef max(alpha, floor) x the teacher's actions'
  minibatch: 1024                   # NLL under the policy (0: off, Alg. 1 as written)
  floor: 0.0                        # alpha's floor (0: no imitation in the hCPPO phase, alpha = 0)
  hard_coef: null                   # coef in the hCPPO phase (null: coef); the term is divided
                                    # by sigma^2: with exploration.hard_std, coef x
                                    # (hard_std / sigma)^2 pulls the mean as hard as before
critic_warmup: 0                    # first policy iterations that update only the critic
exploration:                        # gcpo_cli/rl/trainer.py, Exploration
  kind: white                       # white, or ar1: noise correlated over control steps
  correlation: 0.0                  # ar1's beta = exp(-dt / tau)
  hard_std: null                    # hCPPO: every log-std set to log(this) at the phase's start
                                    # (null: as aCPPO left it, 0.082 at min_log_std -2.5)
constraints:
  indicator: true                   # costs enter as violation indicators 1[C_i > 0] (README)
  zeta:                             # aCPPO penalty coefficients, per kappa term
    joint_speed: 1.0
    joint_acceleration: 1.0
    foot_region: 1.0
    zmp: 1.0
    foot_contacts: 1.0
  limits:                           # hCPPO: allowed mean cost per step d_i (a violation rate)
    joint_speed: 0.001
    joint_acceleration: 0.05
    foot_region: 0.01
    zmp: 0.05
    foot_contacts: 0.01
  hard: [joint_speed, joint_acceleration, foot_region, foot_contacts]   # ZMP left out, as the paper
  eta:
    terminal_reward: -1.0           # added to the last kept step before a no-go termination
    max_discard: 100                # at most this many violating steps dropped before it
  backtrack: {shrink: 0.5, steps: 10}
  recovery_zeta: 1.0                # hCPPO: weight of a hard constraint pi_k already breaks (CPO's
                                    # recovery); 0: the line search alone, which reverted every
                                    # update (measured: hcppo_step 0 throughout)
curriculum:                         # x <- x ** exponent per policy iteration
  noise: {start: 0.1, exponent: 0.995}     # s_c
  reward: {start: 0.3, exponent: 0.997}    # k_c (Hwangbo et al.)
