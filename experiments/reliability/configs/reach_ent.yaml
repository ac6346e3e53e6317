# Reaching with an entropy bonus (its log-std falls from -1 to -2.3).
ppo:
  ent_coef: 0.005
