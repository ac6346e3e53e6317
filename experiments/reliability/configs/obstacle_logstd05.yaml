# Issue 35: a wider initial policy (log std -0.5, std 0.61 of full torque), the rest the defaults.
ppo:
  init_log_std: -0.5
