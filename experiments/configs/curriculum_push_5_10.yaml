# Pushing's candidate curriculum, chosen on tuning seed 0 only (skin/n5_s0: a constant
# N=5 policy scored 92 % at N=10 against constant N=10's 83 %): 75 % of the budget at
# N=5, the last 25 % at N=10.
curriculum:
  stages: [5, 10]
  rule: fixed
  stage_fractions: [3, 1]
train:
  env_threads: 1
  eval_every_steps: 200000
  eval_episodes: 50
