# Issue 35, item 2: reaching's issue-28 levers on the obstacle task at the default's 2.5M
# steps: the entropy bonus 0.005, 64 envs per rollout (batch 6400, 32 minibatches of 200)
# and 80 % of the budget at N=2 (80 / 10 / 10 % over N = 2 / 5 / 15).
curriculum:
  stage_fractions: [8, 1, 1]
ppo:
  num_envs: 64
  num_minibatches: 32
  ent_coef: 0.005
