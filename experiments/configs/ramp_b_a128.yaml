ppo:
  num_envs: 32
  num_steps: 100
  num_minibatches: 16
  actor_hidden: [128, 128]
