# The paper's figures 10 and 11: the three arm modes at 11 speeds, 0.2 to 1.2 m/s
# (33 cases), 51 instants, the thorough search (4 x 8 = 32 generated starts each)
# plus the continuation warm starts.
#   armswing-sweep configs/sweep_paper.yaml            -> results/sweep_paper/
# Every key of a single-gait configuration is written out with its default (the
# schema is armswing/config.py); mode and speed are sweep axes, see docs/sweep.md.
# Write floats with a dot (1.0e-8, not 1e-8).

name: sweep_paper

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

limits:
  friction: 0.7              # μ, Coulomb friction coefficient, > 0
  torque_max: 150.0          # N·m, |torque| bound at every joint, arms included
  velocity_max: 10.0         # rad/s, |relative rate| bound of joints 1-6
  ankle_range: [-0.7, 0.7]   # rad, ankle dorsiflexion (foot - tibia), [lower, upper]
  knee_range: [0.0, 2.2]     # rad, knee flexion (femur - tibia)
  hip_range: [-0.8, 1.6]     # rad, hip flexion (femur - trunk)
  knee_min_impact: 0.01      # rad, κ_min: knee flexion just before impact >= this, in [0, π)
  impulse_cop: true          # keep the impact impulse's centre of pressure inside the foot
  step_length_min: 0.05      # m, >= 0
  step_length_max: 1.2       # m, > step_length_min

arms:
  theta_max: 1.0471975511965976   # rad (60°), swing mode: |q_arm - q_trunk| <= theta_max, in (0, π]
  held_epsilon: 0.04              # rad/s, held mode: |dq_arm+ - dq_trunk+| <= eps; null = no bound

grid:
  samples: 51                # time samples over the step, >= 5, odd for simpson
  quadrature: simpson        # simpson | trapezoid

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
  search: thorough           # 4 x 8 starts, >= 4 refinements; the sweep seeds across modes itself
  build: compiled            # sx | map | compiled (the C libraries are cached)
  linear_solver: arrowhead   # arrowhead (armswing's own KKT solver) | mumps
  ipopt: {}                  # raw IPOPT options passed through, e.g. {print_level: 0}

verify:                      # closed-loop simulation check of the optimized gait
  steps: 10                  # steps simulated, >= 1
  kp: 400.0                  # 1/s², proportional gain, >= 0
  kd: 40.0                   # 1/s, derivative gain, >= 0
  dense_factor: 20           # simulation samples per optimization sample, >= 1
  tube: 0.05                 # allowed state error (rad, rad/s scaled), > 0
  rtol: 1.0e-9               # integrator relative tolerance
  atol: 1.0e-9               # integrator absolute tolerance

output:
  folder: results            # relative folder; the run goes to results/<name>
  plots: true                # sweep figures into results/sweep_paper/figures/

sweep:
  axes:
    mode: [swing, held, bound]
    speed: [0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2]   # m/s
  continuation: true         # warm starts from the neighbouring speeds, both ways
  cross_mode: true           # then every case starts from the other modes' optima at its speed
