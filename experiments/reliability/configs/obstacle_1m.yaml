# Issue 35, item 2: the budget lever alone. The default's top-N evaluations level off by
# 0.3-1.1M steps at the ceiling (EXPERIMENTS.md), so 1M steps (the default's shares,
# 40 / 40 / 20 % over N = 2 / 5 / 15) instead of 2.5M.
train:
  total_steps: 1000000
