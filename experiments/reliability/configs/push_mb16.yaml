# Pushing, the main job's defaults with 16 minibatches per epoch (128 rows each) instead of 4:
# 160 Adam steps per rollout instead of 40 (CleanRL's MuJoCo default takes 320 on its 2048).
ppo:
  num_minibatches: 16
