# Reaching with 64 envs per rollout (batch 6400) and 32 minibatches of 200.
ppo:
  num_envs: 64
  num_minibatches: 32
