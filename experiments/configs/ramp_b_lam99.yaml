ppo:
  num_envs: 32
  num_steps: 100
  num_minibatches: 16
  gae_lambda: 0.99
