# A sweep plan (complexity-curriculum sweep plan). Entry i is run by
# `sweep run DIR --index i` (SLURM_ARRAY_TASK_ID under SLURM); its run
# folder is finished when it holds done.json.
version: 1
task: block_push
steps: 1000000
eval_episodes: 100
config:
  train:
    eval_every_steps: 100000
    eval_episodes: 50
  curriculum:
    stages:
    - 5
    - 10
    - 20
    stage_fractions:
    - 5
    - 3
    - 2
    min_stage_fraction: 0.05
    max_stage_fraction: 0.45
    gap_tolerance: 0.1
    gap_patience_evals: 3
    gap_plateau_min_gain: 100.0
entries:
- index: 0
  arm: constant
  seed: 0
  overrides:
    curriculum.enabled: false
    train.segments: 20
  run: constant-seed0
- index: 1
  arm: low
  seed: 0
  overrides:
    curriculum.enabled: false
    train.segments: 10
  run: low-seed0
- index: 2
  arm: fixed
  seed: 0
  overrides:
    curriculum.enabled: true
    curriculum.rule: fixed
  run: fixed-seed0
