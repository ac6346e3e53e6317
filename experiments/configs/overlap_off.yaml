# Rollout workers, no overlap (the default).
ppo:
  overlap: false
