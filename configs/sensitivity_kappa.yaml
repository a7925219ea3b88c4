# Sensitivity to kappa_min, the least knee flexion just before impact (default
# 0.01 rad): the three modes x 2 values x 11 speeds (66 cases).
# Used by scripts/make_reproduction.py. Other keys take their defaults.

name: sensitivity_kappa

solver:
  starts: 4

sweep:
  axes:
    mode: [swing, held, bound]
    limits.knee_min_impact: [0.01, 0.06]   # rad
    speed: [0.2, 0.4, 0.6, 0.8, 1.0, 1.2]   # every other speed: 36 cases
  continuation: true
