# Issue 34, first measurement: the hand's curriculum (N=5 then 10, 75 / 25 %) against constant
# N=10 at 200k steps, evaluated at N=10 every 25k steps (50 episodes) so the time to 90 % is
# resolved. Chosen from one pilot on tuning seed 1 (the defaults, 2M steps): 100 % at N=10 at the
# first evaluation (100k steps, 15 s), and at every later one.
train:
  total_steps: 200000
  eval_every_steps: 25000
