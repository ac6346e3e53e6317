# Issue 35: GAE lambda 0.99 (advantage horizon ~50 steps instead of ~17): the ramp builds the final
# torque over the whole episode, so the last steps' reward is credited to commands far back.
ppo:
  gae_lambda: 0.99
