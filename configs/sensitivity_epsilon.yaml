# Sensitivity of the held mode to epsilon, the bound on |dq_arm+ - dq_trunk+| just
# after impact (the paper uses 0.04 rad/s; null = no bound): 3 values x 11 speeds.
# Used by scripts/make_reproduction.py. Other keys take their defaults.

name: sensitivity_epsilon
mode: held

solver:
  starts: 4                  # fewer than the paper sweep: the continuation helps

sweep:
  axes:
    arms.held_epsilon: [0.04, 0.4, null]   # rad/s
    speed: [0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2]
  continuation: true
