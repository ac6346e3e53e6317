# Issue 13 pilot: a curriculum that spends most of the budget at low N,
# judged at N=15 by the yardstick (50 fixed episodes every 100k steps).
train:
  eval_every_steps: 100000
  eval_episodes: 50
curriculum:
  stages: [2, 5, 15]
  stage_fractions: [4, 4, 2]     # fixed: 40 % at N=2, 40 % at N=5, 20 % at N=15
  min_stage_fraction: 0.05       # gap/adaptive: at least 125k steps per stage
  max_stage_fraction: 0.45       # gap/adaptive: at most 1.125M steps per low stage
  gap_tolerance: 0.1
  gap_patience_evals: 3
  gap_plateau_min_gain: 100.0
