env:
  torque_rate_per_s: 20.0
ppo:
  learning_rate: 1.0e-3
  init_log_std: -1.0
  num_minibatches: 8
physics:
  physics_dt_s: 0.001   # the relaxed ramp is not covered by the auto table; 1 ms as the runs recorded here
