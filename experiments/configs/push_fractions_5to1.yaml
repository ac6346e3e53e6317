# issue 36 tuning: 5/6 of the budget at N=5, 1/6 at N=10
curriculum:
  stage_fractions: [5, 1]
