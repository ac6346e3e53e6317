# Pushing, the main job's defaults at 3M steps (the fixed 75/25 % split).
train:
  total_steps: 3000000
