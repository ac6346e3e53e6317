ppo:
  gamma: 0.995
