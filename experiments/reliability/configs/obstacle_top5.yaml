# Issue 35, the top N by measurement: `fidelity --across-n` puts the obstacle's cheapest
# faithful N at 2 and the cross-fidelity matrix scores every policy at N=5 within 0-4 points of
# N=15, so the last stage (and the constant arm, and the yardstick) is N=5 instead of 15;
# 2.5M steps, 40 % at N=2 and 60 % at N=5, the rest the defaults.
curriculum:
  stages: [2, 5]
  stage_fractions: [2, 3]
