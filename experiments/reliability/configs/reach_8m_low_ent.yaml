# reach_8m_low with reach_ent's change:
# Reaching with an entropy bonus (its log-std falls from -1 to -2.3).
train:
  total_steps: 8000000
curriculum:
  stage_fractions: [8, 1, 1]
ppo:
  ent_coef: 0.005
