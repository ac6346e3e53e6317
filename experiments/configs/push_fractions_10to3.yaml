# issue 36 tuning: 10/13 of the budget at N=5, 3/13 at N=10
curriculum:
  stage_fractions: [10, 3]
