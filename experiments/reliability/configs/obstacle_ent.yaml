# Issue 35: the entropy bonus 0.005 alone (issue 28 lever), the rest the defaults.
ppo:
  ent_coef: 0.005
