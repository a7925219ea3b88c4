# Sensitivity of the swing/bound comparison to the least step length (default
# 0.05 m): swing and bound x 2 values x 11 speeds (44 cases).
# Used by scripts/make_reproduction.py. Other keys take their defaults.

name: sensitivity_step

solver:
  starts: 4

sweep:
  axes:
    mode: [swing, bound]
    limits.step_length_min: [0.05, 0.3]    # m
    speed: [0.2, 0.3, 0.4, 0.5, 0.6, 0.8, 1.0, 1.2]   # dense where the curves cross
  continuation: true
