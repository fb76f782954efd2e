# Hwangbo et al. (2019): tanh MLPs 256-128 for the actor and the critic (gcpo_cli/rl/policy.py).
actor_hidden: [256, 128]
critic_hidden: [256, 128]
init_std: 0.1                     # rad; independent noise on 400 Hz joint targets excites hard
