# Pushing with 128-128 tanh networks (actor and critic) instead of 64-64.
ppo:
  actor_hidden: [128, 128]
  critic_hidden: [128, 128]
