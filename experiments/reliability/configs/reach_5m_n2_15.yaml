# Issue 36: reaching in about half the default's wall. The free arm converges in N and N=2
# policies transfer to N=15 (src/transfer.rs), so 95 % of 5M steps at N=2 and a 5 % polish at
# N=15 (no N=5 stage), with the default's entropy bonus and 64 envs per rollout (issue 28's two
# levers, not tried together before).
train:
  total_steps: 5000000
curriculum:
  stages: [2, 15]
  stage_fractions: [19, 1]
ppo:
  num_envs: 64
  num_minibatches: 32
  ent_coef: 0.005
