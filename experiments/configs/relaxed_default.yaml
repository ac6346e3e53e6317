env:
  torque_rate_per_s: 20.0
physics:
  physics_dt_s: 0.001   # the relaxed ramp is not covered by the auto table
