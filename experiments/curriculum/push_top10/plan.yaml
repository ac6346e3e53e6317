# A sweep plan (complexity-curriculum sweep plan). Entry i is run by
# `sweep run DIR --index i` (SLURM_ARRAY_TASK_ID under SLURM); its run
# folder is finished when it holds done.json.
version: 1
task: block_push
steps: 2000000
eval_episodes: 100
config:
  train:
    eval_every_steps: 100000
    eval_episodes: 50
  curriculum:
    stages:
    - 2
    - 5
    - 10
    stage_fractions:
    - 2
    - 5
    - 3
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
    train.segments: 10
  run: constant-seed0
- index: 1
  arm: fixed
  seed: 0
  overrides:
    curriculum.enabled: true
    curriculum.rule: fixed
  run: fixed-seed0
- index: 2
  arm: low
  seed: 0
  overrides:
    curriculum.enabled: false
    train.segments: 5
  run: low-seed0
- index: 3
  arm: constant
  seed: 1
  overrides:
    curriculum.enabled: false
    train.segments: 10
  run: constant-seed1
- index: 4
  arm: low
  seed: 1
  overrides:
    curriculum.enabled: false
    train.segments: 5
  run: low-seed1
- index: 5
  arm: fixed
  seed: 1
  overrides:
    curriculum.enabled: true
    curriculum.rule: fixed
  run: fixed-seed1
- index: 6
  arm: constant
  seed: 2
  overrides:
    curriculum.enabled: false
    train.segments: 10
  run: constant-seed2
- index: 7
  arm: low
  seed: 2
  overrides:
    curriculum.enabled: false
    train.segments: 5
  run: low-seed2
- index: 8
  arm: fixed
  seed: 2
  overrides:
    curriculum.enabled: true
    curriculum.rule: fixed
  run: fixed-seed2
- index: 9
  arm: constant
  seed: 3
  overrides:
    curriculum.enabled: false
    train.segments: 10
  run: constant-seed3
- index: 10
  arm: low
  seed: 3
  overrides:
    curriculum.enabled: false
    train.segments: 5
  run: low-seed3
- index: 11
  arm: fixed
  seed: 3
  overrides:
    curriculum.enabled: true
    curriculum.rule: fixed
  run: fixed-seed3
- index: 12
  arm: constant
  seed: 4
  overrides:
    curriculum.enabled: false
    train.segments: 10
  run: constant-seed4
- index: 13
  arm: low
  seed: 4
  overrides:
    curriculum.enabled: false
    train.segments: 5
  run: low-seed4
- index: 14
  arm: fixed
  seed: 4
  overrides:
    curriculum.enabled: true
    curriculum.rule: fixed
  run: fixed-seed4
