# Issue 35, item 1 (a diagnostic, not a training config): the obstacle task with a torque ramp
# of 1.0 of full torque per second instead of SoMoGym's 0.4, so an episode can reach full
# torque. `reachable --config` on it says how much of the ceiling the ramp costs.
env:
  torque_rate_per_s: 1.0
physics:
  physics_dt_s: 0.0025           # auto is measured for ramps up to 0.4/s only; 2.5 ms is finer
                                 # than the obstacle's 10/3 ms from N=4 (the quasi-static arm)
