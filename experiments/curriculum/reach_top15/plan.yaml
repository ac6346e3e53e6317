# A sweep plan (complexity-curriculum sweep plan). Entry i is run by
# `sweep run DIR --index i` (SLURM_ARRAY_TASK_ID under SLURM); its run
# folder is finished when it holds done.json.
version: 1
task: planar_reach
steps: 2500000
eval_episodes: 200
config:
  train:
    eval_every_steps: 100000
    eval_episodes: 50
  curriculum:
    stages:
    - 2
    - 5
    - 15
    stage_fractions:
    - 4
    - 4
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
    train.segments: 15
  run: constant-seed0
- index: 1
  arm: low
  seed: 0
  overrides:
    curriculum.enabled: false
    train.segments: 2
  run: low-seed0
- index: 2
  arm: fixed
  seed: 0
  overrides:
    curriculum.enabled: true
    curriculum.rule: fixed
  run: fixed-seed0
- index: 3
  arm: gap
  seed: 0
  overrides:
    curriculum.enabled: true
    curriculum.rule: gap
  run: gap-seed0
- index: 4
  arm: constant
  seed: 1
  overrides:
    curriculum.enabled: false
    train.segments: 15
  run: constant-seed1
- index: 5
  arm: low
  seed: 1
  overrides:
    curriculum.enabled: false
    train.segments: 2
  run: low-seed1
- index: 6
  arm: fixed
  seed: 1
  overrides:
    curriculum.enabled: true
    curriculum.rule: fixed
  run: fixed-seed1
- index: 7
  arm: gap
  seed: 1
  overrides:
    curriculum.enabled: true
    curriculum.rule: gap
  run: gap-seed1
- index: 8
  arm: constant
  seed: 2
  overrides:
    curriculum.enabled: false
    train.segments: 15
  run: constant-seed2
- index: 9
  arm: low
  seed: 2
  overrides:
    curriculum.enabled: false
    train.segments: 2
  run: low-seed2
- index: 10
  arm: fixed
  seed: 2
  overrides:
    curriculum.enabled: true
    curriculum.rule: fixed
  run: fixed-seed2
- index: 11
  arm: gap
  seed: 2
  overrides:
    curriculum.enabled: true
    curriculum.rule: gap
  run: gap-seed2
- index: 12
  arm: constant
  seed: 3
  overrides:
    curriculum.enabled: false
    train.segments: 15
  run: constant-seed3
- index: 13
  arm: low
  seed: 3
  overrides:
    curriculum.enabled: false
    train.segments: 2
  run: low-seed3
- index: 14
  arm: fixed
  seed: 3
  overrides:
    curriculum.enabled: true
    curriculum.rule: fixed
  run: fixed-seed3
- index: 15
  arm: gap
  seed: 3
  overrides:
    curriculum.enabled: true
    curriculum.rule: gap
  run: gap-seed3
- index: 16
  arm: constant
  seed: 4
  overrides:
    curriculum.enabled: false
    train.segments: 15
  run: constant-seed4
- index: 17
  arm: low
  seed: 4
  overrides:
    curriculum.enabled: false
    train.segments: 2
  run: low-seed4
- index: 18
  arm: fixed
  seed: 4
  overrides:
    curriculum.enabled: true
    curriculum.rule: fixed
  run: fixed-seed4
- index: 19
  arm: gap
  seed: 4
  overrides:
    curriculum.enabled: true
    curriculum.rule: gap
  run: gap-seed4
