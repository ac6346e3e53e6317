# Issue 34 tuning: rewards unscaled (norm_reward off), 200k steps, evaluated every 25k.
train:
  total_steps: 200000
  eval_every_steps: 25000
ppo:
  norm_reward: false
