ppo:
  num_envs: 64
  num_steps: 100
  num_minibatches: 16
