# Issue 34 tuning: the exploration draw held 10 env steps (ppo.noise_hold_steps), 200k steps,
# evaluated at N=10 every 25k steps (50 episodes).
train:
  total_steps: 200000
  eval_every_steps: 25000
ppo:
  noise_hold_steps: 10
