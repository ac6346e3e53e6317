ppo:
  num_envs: 32
  num_steps: 100
  num_minibatches: 16
  init_log_std: -0.5
