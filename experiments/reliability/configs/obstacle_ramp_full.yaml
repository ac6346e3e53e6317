# Issue 35, item 1 (a diagnostic, not a training config): the obstacle task with a torque ramp
# of 1.0 of full torque per second instead of SoMoGym's 0.4, so an episode can reach full
# torque. `reachable --config` on it says how much of the ceiling the ramp costs.
env:
  torque_rate_per_s: 1.0
