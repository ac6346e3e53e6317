ppo:
  num_envs: 16
  num_steps: 128
  learning_rate: 1.0e-3
  init_log_std: -1.0
  num_minibatches: 8
  update_epochs: 10
