# A sweep plan (complexity-curriculum sweep plan). Entry i is run by
# `sweep run DIR --index i` (SLURM_ARRAY_TASK_ID under SLURM); its run
# folder is finished when it holds done.json.
version: 1
task: block_push
steps: 2000000
eval_episodes: 100
config:
  curriculum:
    stages:
    - 5
    - 10
    rule: fixed
    stage_fractions:
    - 3
    - 1
  train:
    env_threads: 1
    eval_every_steps: 200000
    eval_episodes: 50
entries:
- index: 0
  arm: constant
  seed: 100
  overrides:
    curriculum.enabled: false
    train.segments: 10
  run: constant-seed100
- index: 1
  arm: fixed
  seed: 100
  overrides:
    curriculum.enabled: true
    curriculum.rule: fixed
  run: fixed-seed100
- index: 2
  arm: constant
  seed: 101
  overrides:
    curriculum.enabled: false
    train.segments: 10
  run: constant-seed101
- index: 3
  arm: fixed
  seed: 101
  overrides:
    curriculum.enabled: true
    curriculum.rule: fixed
  run: fixed-seed101
- index: 4
  arm: constant
  seed: 102
  overrides:
    curriculum.enabled: false
    train.segments: 10
  run: constant-seed102
- index: 5
  arm: fixed
  seed: 102
  overrides:
    curriculum.enabled: true
    curriculum.rule: fixed
  run: fixed-seed102
- index: 6
  arm: constant
  seed: 103
  overrides:
    curriculum.enabled: false
    train.segments: 10
  run: constant-seed103
- index: 7
  arm: fixed
  seed: 103
  overrides:
    curriculum.enabled: true
    curriculum.rule: fixed
  run: fixed-seed103
- index: 8
  arm: constant
  seed: 104
  overrides:
    curriculum.enabled: false
    train.segments: 10
  run: constant-seed104
- index: 9
  arm: fixed
  seed: 104
  overrides:
    curriculum.enabled: true
    curriculum.rule: fixed
  run: fixed-seed104
