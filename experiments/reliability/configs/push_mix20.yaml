# Pushing with the last stage's envs half at N=10, half at N=20 (the check's N).
curriculum:
  mix: [{5: 1.0}, {10: 0.5, 20: 0.5}]
