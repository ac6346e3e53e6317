# Collect rollout k+1 during update k (policy one update stale).
ppo:
  overlap: true
