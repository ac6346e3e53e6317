# Planar block pushing (SoMoGym's PlanarBlockPushEnv), the defaults embedded
# in the binary. A file given with --config needs only the fields it changes.
task: block_push

# The soft arm, SI units. Defaults behave like SoMoGym's arm.
arm:
  length_m: 0.1                  # total length, m (SoMoGym: 10 units)
  actuators: 4                   # actuators in series, one bending axis each
  radius_m: 0.005                # cross-section radius, m
  mass_kg: 0.01                  # total mass, kg
  bending_stiffness_n_m2: 5.0e-4 # EI of the continuous arm, N m^2
  damping_time_s: 0.04           # joint damping / joint stiffness, s (settles a step in ~0.3 s)
  max_bend_rad: 2.86             # bend of one free actuator at full torque, rad

physics:
  physics_dt_s: auto             # physics step, s (a divisor of env.action_time_s), or auto: the
                                 # largest faithful step measured per N (fidelity --sweep)
  integrator: auto               # euler | implicit | rk4, or auto (measured per N)
  solver_iterations: 100         # constraint solver iterations per step
  solver_tolerance: 1.0e-8       # constraint solver tolerance

env:
  action_time_s: 0.01            # each action is held this long, s
  episode_steps: 100             # action steps per episode
  torque_rate_per_s: 0.8         # torque ramp, fraction of max torque per s (SoMoGym: 0.8)
  settle_time_s: 0.5             # zero-action settling of the rest state, s (once per model)
  gravity_factor: 1.0            # fraction of 9.81 m/s^2 (holds the block on the floor)
  block_start_noise_m: 0.003     # uniform +-3 mm on each coordinate of the block's start, m
