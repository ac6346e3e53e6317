env:
  torque_rate_per_s: 20.0
ppo:
  num_envs: 32
  num_steps: 16
  learning_rate: 1.0e-3
  init_log_std: -1.0
  num_minibatches: 4
