env:
  torque_rate_per_s: 20.0
physics:
  physics_dt_s: 0.001
ppo:
  num_envs: 32
  num_steps: 100
  num_minibatches: 16
