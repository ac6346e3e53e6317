# Pushing with a warm restart of the step size at the switch to N=10.
curriculum:
  restart_lr: true
