# Reaching's defaults at 5M steps (the fixed 40/40/20 % split).
train:
  total_steps: 5000000
