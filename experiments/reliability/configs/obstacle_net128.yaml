# Issue 35: wider networks (128-128 actor and critic) for a sharper target-to-command map, the rest the defaults.
ppo:
  actor_hidden: [128, 128]
  critic_hidden: [128, 128]
