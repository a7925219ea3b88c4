# Smoke test of the sweep machinery: 2 speeds x 3 arm modes on a coarse grid, one
# start each (about a minute on 2 cores). Not a reproduction: see sweep_paper.yaml.
# Every key not written here takes its default (configs/swing_0.8.yaml lists them).

name: sweep_smoke

grid:
  samples: 21                # coarse: a few seconds per solve

solver:
  starts: 1                  # the nominal start only (plus the continuation warm starts)
  feasibility_tol: 1.0e-2    # between 21 instants a binding constraint overshoots more
  screen_samples: 11         # instants of the coarse screening grid every start is solved on first; null = off
  refine: 2                  # best distinct screened optima re-solved on the full grid, >= 1
  build: sx                  # a check that everything runs: no C compile (minutes) for 6 cases

output:
  plots: true                # sweep figures into <out>/figures/

sweep:
  axes:
    mode: [swing, held, bound]
    speed: [0.6, 0.8]
  continuation: true
