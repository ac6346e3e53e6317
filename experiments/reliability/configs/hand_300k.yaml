# Issue 34's report: the hand's defaults (held exploration noise, 300k steps, N = 5 then 10
# at 75 / 25 %), evaluated at N=10 every 25k steps (50 episodes) so the time to 90 % is
# resolved; the same file for both arms.
train:
  eval_every_steps: 25000
