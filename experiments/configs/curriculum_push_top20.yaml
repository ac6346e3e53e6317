# Issue 13, pushing judged at N=20, where the physics dominates the step
# (N=20 trains at ~1.3k steps/s, N=5 at ~9.6k): the yardstick at N=20.
train:
  eval_every_steps: 100000
  eval_episodes: 50
curriculum:
  stages: [5, 10, 20]
  stage_fractions: [5, 3, 2]     # fixed: 50 % at N=5, 30 % at N=10, 20 % at N=20
  min_stage_fraction: 0.05
  max_stage_fraction: 0.45
  gap_tolerance: 0.1
  gap_patience_evals: 3
  gap_plateau_min_gain: 100.0
