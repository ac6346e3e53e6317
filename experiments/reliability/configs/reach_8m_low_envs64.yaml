# reach_8m_low with reach_envs64's change:
# Reaching with 64 envs per rollout (batch 6400) and 32 minibatches of 200.
train:
  total_steps: 8000000
curriculum:
  stage_fractions: [8, 1, 1]
ppo:
  num_envs: 64
  num_minibatches: 32
