ppo:
  num_envs: 32
  num_steps: 100
  num_minibatches: 16
  gamma: 0.995
