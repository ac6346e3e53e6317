# hand_200k with a larger step size, 1e-3 annealed (issue 34 tuning)
train:
  total_steps: 200000
  eval_every_steps: 25000
ppo:
  learning_rate: 1.0e-3
