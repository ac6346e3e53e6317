# Issue 13 pilot, pushing: judged at N=10 (the thesis's top N) by the yardstick.
train:
  eval_every_steps: 100000
  eval_episodes: 50
curriculum:
  stages: [2, 5, 10]
  stage_fractions: [2, 5, 3]     # fixed: 20 % at N=2, 50 % at N=5, 30 % at N=10
  min_stage_fraction: 0.05
  max_stage_fraction: 0.45
  gap_tolerance: 0.1
  gap_patience_evals: 3
  gap_plateau_min_gain: 100.0
