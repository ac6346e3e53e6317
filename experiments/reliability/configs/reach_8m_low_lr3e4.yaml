# reach_8m_low with reach_lr3e4's change:
# Reaching with the step size 3e-4 (its clip fraction sits at 0.3-0.35 with 1e-3).
train:
  total_steps: 8000000
curriculum:
  stage_fractions: [8, 1, 1]
ppo:
  learning_rate: 3.0e-4
