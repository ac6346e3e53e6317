# hand_200k with a slower learner: the step size a third (issue 34 tuning)
train:
  total_steps: 200000
  eval_every_steps: 25000
ppo:
  learning_rate: 1.0e-4
