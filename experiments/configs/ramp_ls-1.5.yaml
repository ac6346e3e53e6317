ppo:
  num_envs: 32
  num_steps: 32
  learning_rate: 1.0e-3
  init_log_std: -1.5
  num_minibatches: 8
  update_epochs: 5
