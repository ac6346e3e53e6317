# Overlap with the decoupled PPO objective (clip against the policy before the update).
ppo:
  overlap: true
  overlap_decoupled: true
