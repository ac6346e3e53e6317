# Reaching with the step size 3e-4 (its clip fraction sits at 0.3-0.35 with 1e-3).
ppo:
  learning_rate: 3.0e-4
