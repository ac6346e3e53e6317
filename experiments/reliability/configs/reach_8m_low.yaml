# Reaching at 8M steps, most of them at N=2 (its policies hold at every N): 80 / 10 / 10 % at
# N = 2 / 5 / 15.
train:
  total_steps: 8000000
curriculum:
  stage_fractions: [8, 1, 1]
