# Pushing with 32 envs per rollout (batch 4096) and 8 minibatches of 512.
ppo:
  num_envs: 32
  num_minibatches: 8
