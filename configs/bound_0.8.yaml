# Bound mode at 0.8 m/s: the arms are merged into the trunk (7-link model, n = 6);
# the arms section is unused but kept for completeness.
# Every key is written out with its default; see armswing/config.py for the schema.
# Write floats with a dot (1.0e-8, not 1e-8): YAML 1.1 reads 1e-8 as a string.

name: bound_0.8        # run name, a folder name (default: this file's stem)
mode: bound            # swing | held | bound
speed: 0.8             # m/s, average walking speed, in (0, 5]

model:                 # physical parameters, Table 1 (every number > 0)
  foot:
    mass: 0.678        # kg
    length: 0.207      # m, heel to toe (L_p)
    height: 0.06425    # m, ankle above the sole (h_p)
    com_x: 0.0135      # m, centre of mass ahead of the ankle (s_px)
    com_y: 0.0321      # m, centre of mass above the sole (s_py)
    inertia: 0.00175   # kg·m², about the centre of mass
    heel: 0.09         # m, sole length behind the ankle
    toe: 0.117         # m, sole length ahead of the ankle
  tibia:
    mass: 2.188        # kg
    length: 0.392      # m, joint to joint
    com: 0.1685        # m, centre of mass from the joint nearest the trunk
    inertia: 0.0276    # kg·m², about the centre of mass
  femur:
    mass: 5.025        # kg
    length: 0.392      # m
    com: 0.1685        # m
    inertia: 0.0664    # kg·m²
  trunk:
    mass: 24.97        # kg
    length: 0.5428     # m
    com: 0.2013        # m
    inertia: 0.6848    # kg·m²
  arm:
    mass: 2.15         # kg, one arm
    length: 0.586      # m
    com: 0.2418        # m, from the shoulder
    inertia: 0.0578    # kg·m²
  gravity: 9.81        # m/s²
  hip_half_width: 0.09       # m, each leg's plane from the mid-plane (A8: only the free moment sees it)
  shoulder_half_width: 0.2   # m, each arm's plane from the mid-plane (A8)

limits:
  friction: 0.7              # μ, Coulomb friction coefficient, > 0
  torque_max: 150.0          # N·m, |torque| bound at every joint, arms included
  velocity_max: 10.0         # rad/s, |relative rate| bound of joints 1-6
  ankle_range: [-0.7, 0.7]   # rad, ankle dorsiflexion (foot - tibia), [lower, upper]
  knee_range: [0.0, 2.2]     # rad, knee flexion (femur - tibia)
  hip_range: [-0.8, 1.6]     # rad, hip flexion (femur - trunk)
  knee_min_impact: 0.01      # rad, κ_min: knee flexion just before impact >= this, in [0, π)
  impulse_cop: true          # keep the impact impulse's centre of pressure inside the foot
  landing_descent: true      # A7: swing heel and toe come down onto the ground at T-
  landing_speed_min: 0.01    # m/s, ... at least this fast (0: a tangential landing is allowed)
  clearance_tol: 1.0e-5      # m, A7: swing sole may not go lower inside the step (null: feasibility_tol)
  step_length_min: 0.05      # m, >= 0
  step_length_max: 1.2       # m, > step_length_min
  free_moment_max: null      # N·m, |free moment about the vertical| bound (A8); null = none
  torsional_friction: null   # m, |free moment| <= this x R1y (A8); null = none

arms:
  theta_max: 1.0471975511965976   # rad (60°), swing mode: |q_arm - q_trunk| <= theta_max, in (0, π]
  held_epsilon: 0.04              # rad/s, held mode: |dq_arm+ - dq_trunk+| <= eps; null = no bound

grid:
  samples: 51                # time samples over the step, >= 5, odd for simpson
  quadrature: simpson        # simpson | trapezoid
  spacing: even              # even | graded (instants clustered toward both ends of the step)
  clearance_factor: null     # clearance sub-intervals per interval (null: 2 from 41 instants, else 160 over the step)

solver:
  starts: 8                  # multi-start initial guesses, >= 1
  seed: 0                    # random seed of the start perturbations, >= 0
  spread: 0.1                # scale of the random start perturbations, >= 0
  max_iter: 1000             # IPOPT max_iter per start
  tol: 1.0e-8                # IPOPT tol
  max_wall_time: 120.0       # s, IPOPT max_wall_time per start
  feasibility_tol: 1.0e-3    # largest violation (constraint's own unit) on the 10x denser grid
  screen_samples: 11         # instants of the coarse screening grid every start is solved on first; null = off
  refine: 2                  # best distinct screened optima re-solved on the full grid, >= 1
  search: quick              # quick | thorough (4x starts, >= 4 refinements, other modes' optima as starts)
  atlas: shipped            # shipped | none | an atlas file: the default search starts from its gaits (docs/atlas.md)
  build: compiled           # sx | map | compiled (C, compiled once, cached)
  linear_solver: arrowhead   # arrowhead (armswing's own KKT solver) | mumps
  ipopt: {}                  # raw IPOPT options passed through, e.g. {print_level: 0}

verify:                      # closed-loop simulation check of the optimized gait
  steps: 10                  # steps simulated, >= 1
  kp: null                   # 1/s², proportional gain, >= 0; null: scaled to the step, (N/T)²
  kd: null                   # 1/s, derivative gain, >= 0; null (with kp): scaled, 2 N/T
  time_constants: 10.0       # N, the error's time constants per step under the scaled gains, > 0
  dense_factor: 20           # simulation samples per optimization sample, >= 1
  tube: 0.05                 # allowed state error (rad, rad/s scaled), > 0
  rtol: 1.0e-9               # integrator relative tolerance
  atol: 1.0e-9               # integrator absolute tolerance
  early_contact_tol: 0.005   # fraction of T a simulated first heel/toe contact may come early

paths:                       # joint paths (docs/parametrization.md)
  family: null               # quartic | bspline; null: quartic when knots is 0 and degree 4, else bspline
  knots: 0                   # interior knots K of the B-spline corrections (K more numbers per joint)
  degree: 4                  # degree of the corrections, 4 … 7
  span_intervals: 8          # grid.samples raised to at least this many intervals per knot span
  ladder: false              # solve the quartic, then K = 1, 3, 7, … up to knots, each from the last (--ladder)

output:
  folder: results            # relative folder; the run goes to results/<name>
  plots: true                # write plots

# user constraints, lower <= expr <= upper (docs/usage.md, "User constraints"), e.g.
#   - {name: hip_high, kind: path, expr: "hip_y - 0.75", lower: 0.0, upper: null, unit: m}
constraints: []

objective:                   # what the gait minimizes (docs/costs.md); default: the paper's C
  - {term: torque_squared, weight: 1.0}
