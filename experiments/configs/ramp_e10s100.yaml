ppo:
  num_envs: 10
  num_steps: 100
  num_minibatches: 8
