# hand_200k with fewer passes per rollout: 4 epochs (issue 34 tuning)
train:
  total_steps: 200000
  eval_every_steps: 25000
ppo:
  update_epochs: 4
