# Issue 35: the exploration draw held for 10 env steps (as pushing and the hand), the rest the defaults.
ppo:
  noise_hold_steps: 10
