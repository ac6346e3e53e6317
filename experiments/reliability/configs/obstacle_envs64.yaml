# Issue 35: 64 envs per rollout alone (batch 6400, 32 minibatches of 200; issue 28 lever), the rest the defaults.
ppo:
  num_envs: 64
  num_minibatches: 32
