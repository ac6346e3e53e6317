# issue 36 tuning: reaching in half the steps with each exploration draw held 10 env steps
train:
  total_steps: 4000000
ppo:
  noise_hold_steps: 10
