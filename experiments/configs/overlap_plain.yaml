# Overlap, ratio against the acting policy only (the first version).
ppo:
  overlap: true
  overlap_decoupled: false
