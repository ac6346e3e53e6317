# hand_200k without the step-size anneal, 300k steps: the pilot (seed 1, 2M budget) learned by 100k
# steps while its step size was still ~95 % of 3e-4; at a 200k budget it had halved (issue 34 tuning)
train:
  total_steps: 300000
  eval_every_steps: 25000
ppo:
  anneal_lr: false
