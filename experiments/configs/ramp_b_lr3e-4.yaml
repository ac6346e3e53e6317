ppo:
  num_envs: 32
  num_steps: 100
  num_minibatches: 16
  learning_rate: 3.0e-4
