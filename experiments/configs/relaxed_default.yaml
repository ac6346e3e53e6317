env:
  torque_rate_per_s: 20.0
