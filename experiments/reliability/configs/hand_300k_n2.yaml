# Issue 34, the next lever after fresh seeds 3000-3007: the first stage at N=2 (about 2x
# cheaper than N=10 under a policy; its policies transfer at 100 %) instead of N=5, the rest as
# the defaults (held noise of 10 steps, 300k steps, 75 / 25 %), evaluated at N=10 every 25k
# steps; the constant arm ignores the stages.
train:
  eval_every_steps: 25000
curriculum:
  stages: [2, 10]
  stage_fractions: [3, 1]
