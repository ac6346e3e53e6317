ppo:
  num_envs: 16
  num_steps: 100
  num_minibatches: 8
