# Pushing with an entropy bonus (CleanRL's ent_coef; 0 by default for continuous control).
ppo:
  ent_coef: 0.005
