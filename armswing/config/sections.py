"""The sections of a configuration: limits, arms, grid, solver, verify, output."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import ClassVar, Literal

from armswing.config.base import _Section
from armswing.config.checks import (
    Check,
    IpoptOptions,
    _atlas,
    _boolean,
    _choice,
    _folder,
    _integer,
    _ipopt,
    _non_negative,
    _number,
    _optional_integer,
    _pair,
    _positive,
)
from armswing.config.errors import _INIT, ConfigError
from armswing.family_registry import family_names
from armswing.presets import PRESETS

__all__ = ["Arms", "Grid", "Limits", "Output", "Solver", "Verify"]

Quadrature = Literal["simpson", "trapezoid"]
Spacing = Literal["even", "graded"]
Build = Literal["sx", "map", "jit", "compiled"]
Search = Literal["quick", "thorough"]
QUADRATURES: tuple[str, ...] = ("simpson", "trapezoid")
SPACINGS: tuple[str, ...] = ("even", "graded")
BUILDS: tuple[str, ...] = ("sx", "map", "jit", "compiled")
LinearSolver = Literal["arrowhead", "mumps"]
LINEAR_SOLVERS: tuple[str, ...] = ("arrowhead", "mumps")  # armswing.gait.kernels.arrowhead
SEARCHES: tuple[str, ...] = tuple(PRESETS)  # armswing.presets

#: largest grid (instants per step) and count (starts, refinements, simulated steps):
#: far beyond any use, small enough that nothing is built before the check
MAX_SAMPLES, MAX_COUNT = 2001, 10_000


@dataclass(frozen=True, kw_only=True)
class Limits(_Section):
    """Physical and kinematic limits imposed on the gait."""

    friction: float = 0.7
    """μ (dimensionless), Coulomb friction coefficient between stance foot and ground; > 0."""
    torque_max: float = 150.0
    """N·m, bound on |torque| at every actuated joint, arms included; > 0."""
    velocity_max: float = 10.0
    """rad/s, bound on |relative rate| of joints 1-6; > 0."""
    ankle_range: tuple[float, float] = (-0.7, 0.7)
    """rad, (lower, upper) ankle dorsiflexion, foot angle - tibia angle."""
    knee_range: tuple[float, float] = (0.0, 2.2)
    """rad, (lower, upper) knee flexion, femur angle - tibia angle."""
    hip_range: tuple[float, float] = (-0.8, 1.6)
    """rad, (lower, upper) hip flexion, femur angle - trunk angle."""
    knee_min_impact: float = 0.01
    """rad, κ_min: knee flexion just before impact (T-) must be >= this; in [0, π)."""
    impulse_cop: bool = True
    """Keep the centre of pressure of the impact impulse inside the foot."""
    landing_descent: bool = True
    """Physical validity (docs/model.md, A7): the swing heel and toe come *down*
    onto the ground at ``T-`` (vertical velocity <= 0). Without it the optimum's
    foot rises through the ground just before the planned impact."""
    landing_speed_min: float = 0.01
    """m/s, with ``landing_descent``: the swing heel and toe come down at least this
    fast at ``T-``; >= 0. At 0 the optimum lands one of them tangentially, and the
    touchdown time of a perturbed step then moves like the square root of the
    perturbation (the return map of such a gait is not differentiable)."""
    clearance_tol: float | None = 1.0e-5
    """m, physical validity (A7): a gait is a success only if its swing heel and toe
    stay above ``-clearance_tol`` everywhere strictly inside the step, judged on the
    dense grid; > 0, or None (YAML null) to judge clearance by
    ``solver.feasibility_tol`` like every other constraint."""
    step_length_min: float = 0.05
    """m, least step length; >= 0."""
    step_length_max: float = 1.2
    """m, greatest step length; > step_length_min."""
    free_moment_max: float | None = None
    """N·m, bound on |free moment| about the vertical at the stance foot at every
    instant (docs/model.md, A8); > 0, or None (YAML null, the default): no bound."""
    torsional_friction: float | None = None
    """m, torsional friction of the sole: |free moment| <= torsional_friction · R1y at
    every instant (a friction coefficient times the sole's effective radius,
    docs/model.md, A8); > 0, or None (YAML null, the default): no bound."""

    _KEY: ClassVar[str] = "limits"
    _CHECKS: ClassVar[dict[str, Check]] = {
        "friction": _positive,
        "torque_max": _positive,
        "velocity_max": _positive,
        "ankle_range": _pair,
        "knee_range": _pair,
        "hip_range": _pair,
        "knee_min_impact": _number("a number in [0, pi)", lambda x: 0 <= x < math.pi),
        "impulse_cop": _boolean,
        "landing_descent": _boolean,
        "landing_speed_min": _non_negative,
        "clearance_tol": _number("a number > 0, or null", lambda x: x > 0, allow_none=True),
        "step_length_min": _non_negative,
        "step_length_max": _positive,
        "free_moment_max": _number("a number > 0, or null", lambda x: x > 0, allow_none=True),
        "torsional_friction": _number("a number > 0, or null", lambda x: x > 0, allow_none=True),
    }

    def _check_together(self) -> None:
        if not self.step_length_max > self.step_length_min:
            raise ConfigError(
                _INIT,
                "limits.step_length_max",
                f"a number > limits.step_length_min ({self.step_length_min!r})",
                repr(self.step_length_max),
            )
        if self.knee_min_impact > self.knee_range[1]:
            raise ConfigError(
                _INIT,
                "limits.knee_min_impact",
                f"a number <= the upper knee_range bound ({self.knee_range[1]!r})",
                repr(self.knee_min_impact),
            )


@dataclass(frozen=True, kw_only=True)
class Arms(_Section):
    """Arm constraints of the swing and held modes (unused in bound mode)."""

    theta_max: float = math.pi / 3
    """rad, swing mode: |q_arm - q_trunk| <= theta_max; in (0, π]. Default 60°."""
    held_epsilon: float | None = 0.04
    """rad/s, held mode: |dq_arm+ - dq_trunk+| <= held_epsilon after impact; > 0, or
    None (YAML null) for no bound."""

    _KEY: ClassVar[str] = "arms"
    _CHECKS: ClassVar[dict[str, Check]] = {
        "theta_max": _number("a number in (0, pi]", lambda x: 0 < x <= math.pi),
        "held_epsilon": _number(
            "a number > 0, or null for no bound", lambda x: x > 0, allow_none=True
        ),
    }


@dataclass(frozen=True, kw_only=True)
class Grid(_Section):
    """Time discretization of the step."""

    samples: int = 51
    """Number of time samples over the step; >= 5, odd for Simpson quadrature."""
    quadrature: Quadrature = "simpson"
    """Integration rule of the cost: ``"simpson"`` or ``"trapezoid"``."""
    spacing: Spacing = "even"
    """Where the instants lie: ``"even"`` (evenly spaced, the paper's) or ``"graded"``
    (``t / T = (1 - cos πu) / 2`` for evenly spaced ``u``: clustered toward both ends
    of the step; the quadrature rule is applied in ``u``). See
    :mod:`armswing.gait.paths.instants`."""
    clearance_factor: int | None = None
    """The swing sole's clearance is also constrained at ``clearance_factor - 1``
    instants inside every interval (positions only, cheap); >= 1 (1: only at the
    constraint instants, as the paper). None (YAML null): 2 on grids of 41 instants
    or more, else enough for 160 clearance intervals over the step (8 at 21); on
    ``spacing: graded`` π/2 times that, rounded up."""

    _KEY: ClassVar[str] = "grid"
    _CHECKS: ClassVar[dict[str, Check]] = {
        "samples": _integer(5, MAX_SAMPLES),
        "quadrature": _choice(QUADRATURES),
        "spacing": _choice(SPACINGS),
        "clearance_factor": _optional_integer(1, 100),
    }

    def _check_together(self) -> None:
        if self.quadrature == "simpson" and self.samples % 2 == 0:
            raise ConfigError(
                _INIT,
                "grid.samples",
                "an odd integer >= 5 (simpson quadrature needs an even number of intervals)",
                str(self.samples),
            )


@dataclass(frozen=True, kw_only=True)
class Solver(_Section):
    """IPOPT and multi-start settings."""

    starts: int = 8
    """Number of multi-start initial guesses; >= 1."""
    seed: int = 0
    """Seed of the random start perturbations; >= 0."""
    spread: float = 0.1
    """Scale of the random start perturbations (rad, rad/s, m as applicable); >= 0."""
    max_iter: int = 1000
    """IPOPT max_iter per start; >= 1."""
    tol: float = 1.0e-8
    """IPOPT tol; > 0."""
    max_wall_time: float = 120.0
    """s, IPOPT max_wall_time per start; > 0."""
    feasibility_tol: float = 1.0e-3
    """Largest constraint violation, in each constraint's own unit (N, m, rad, …),
    on the grid ten times denser than the optimized one, of a result still called
    feasible; > 0. Between the optimized instants a binding constraint overshoots by
    ~1e-4 at 51 instants."""
    screen_samples: int | None = 11
    """Instants of the screening grid. Every generated start is first solved on
    this coarser grid (a few times cheaper per iteration), and only the ``refine``
    best distinct optima found there are solved again on the full grid, starting
    where they ended; warm starts go to the full grid directly. ``None`` (YAML
    null), or a value >= ``grid.samples``, solves every start on the full grid only.
    >= 5, odd for Simpson quadrature."""
    refine: int = 2
    """Number of the best distinct screened optima re-solved on the full grid; >= 1."""
    search: Search = "quick"
    """How hard to look for the best gait (docs/usage.md, "The search"): ``"quick"``
    (``starts`` starts, ``refine`` refinements) or ``"thorough"`` (4 x ``starts``,
    at least 4 refinements, and the other arm modes' optima as extra starts)."""
    atlas: str = "shipped"
    """Starts from an atlas of optima (``armswing-atlas``): at the requested speed,
    every branch of every mode is a start before the generated ones. ``"shipped"``
    (the atlas of the default configuration, package data), ``"none"``, or the
    path of an atlas file."""
    build: Build = "compiled"
    """NLP construction: ``"sx"`` (every instant inlined into one SX graph),
    ``"map"`` (one per-instant kernel mapped over the instants, MX graph), ``"jit"``
    (``map`` with the kernel and its derivatives compiled just in time, shared by the
    process's problems: for large grids and path families; ``map`` with a warning
    without a C compiler) or
    ``"compiled"`` (the mapped NLP compiled to C once and cached on disk; the
    fastest per solve; falls back to ``"sx"`` with a warning without a C compiler)."""
    linear_solver: LinearSolver = "arrowhead"
    """IPOPT's linear solver: ``"arrowhead"`` (armswing's own, for matrices whose
    few decision values couple with every row; :mod:`armswing.gait.kernels.arrowhead`;
    MUMPS with a warning without a C compiler) or ``"mumps"`` (IPOPT's default). A
    ``linear_solver`` among the raw ``ipopt`` options takes precedence."""
    ipopt: IpoptOptions = field(default_factory=IpoptOptions)
    """Raw IPOPT options (name -> str/int/float/bool), checked against IPOPT's own
    option table (name, type, range) and tried on a tiny problem when the
    configuration is read (:mod:`armswing.config.ipopt_options`); options that read or write
    files or load libraries are refused; tol, max_iter and max_wall_time belong to
    the fields above instead."""

    _KEY: ClassVar[str] = "solver"
    _CHECKS: ClassVar[dict[str, Check]] = {
        "starts": _integer(1, MAX_COUNT),
        "seed": _integer(0, 2**63 - 1),
        "spread": _non_negative,
        "max_iter": _integer(1, 2**31 - 1),
        "tol": _positive,
        "max_wall_time": _positive,
        "feasibility_tol": _positive,
        "screen_samples": _optional_integer(5, MAX_SAMPLES),
        "refine": _integer(1, MAX_COUNT),
        "search": _choice(SEARCHES),
        "atlas": _atlas,
        "build": _choice(BUILDS),
        "linear_solver": _choice(LINEAR_SOLVERS),
        "ipopt": _ipopt,
    }


@dataclass(frozen=True, kw_only=True)
class Paths(_Section):
    """The family of joint paths (docs/parametrization.md, :mod:`armswing.gait.paths.families`)."""

    family: str | None = None
    """``"quartic"`` (the paper's 4th-order polynomials), ``"bspline"`` (the
    quartic plus B-spline corrections that keep its five boundary values) or
    ``"graded"`` (the same on knots clustered toward both ends of the step). None
    (YAML null, the default): the quartic when ``knots`` is 0 and ``degree`` 4,
    else ``"bspline"``."""
    knots: int = 0
    """Interior knots ``K`` of the B-spline corrections (evenly spaced for
    ``bspline``, graded for ``graded``); 0 to 63."""
    degree: int = 4
    """Degree of the B-spline corrections; 4 to 7 (``K + degree - 4`` corrections
    per joint)."""
    span_intervals: int = 8
    """At least this many grid intervals per knot span: ``grid.samples`` is raised
    to ``span_intervals (K + 1) + 1`` (made odd) when it is smaller; 1 to 100."""
    ladder: bool = False
    """Solve up the ladder: the quartic first, then K = 1, 3, 7, … (each knot set
    holding the previous one) and finally ``knots``, each from the previous optimum."""

    _KEY: ClassVar[str] = "paths"
    _CHECKS: ClassVar[dict[str, Check]] = {
        "family": lambda v, k: None if v is None else _choice(family_names())(v, k),
        "knots": _integer(0, 63),
        "degree": _integer(4, 7),
        "span_intervals": _integer(1, 100),
        "ladder": _boolean,
    }

    def _check_together(self) -> None:
        plain = self.knots == 0 and self.degree == 4
        if self.family == "quartic" and not plain:
            raise ConfigError(
                _INIT,
                "paths.family",
                "'bspline', 'graded' or null (the quartic has no knots and degree 4)",
                f"'quartic' with knots {self.knots}, degree {self.degree}",
            )


@dataclass(frozen=True, kw_only=True)
class Verify(_Section):
    """Closed-loop simulation check of an optimized gait."""

    steps: int = 10
    """Number of steps simulated; >= 1."""
    kp: float | None = None
    """1/s², proportional gain of the computed-torque controller; >= 0, or None (YAML
    null, the default): scaled to the gait's step by ``time_constants``. Given
    together with ``kd``: a fixed pair, the same at every step duration."""
    kd: float | None = None
    """1/s, derivative gain; >= 0, or None (YAML null) with ``kp``."""
    time_constants: float = 10.0
    """The tracking error's time constants per step under the gains scaled to the
    step's duration ``T`` (docs/verification.md, "The gains"): critically damped,
    ``kp = (N/T)²``, ``kd = 2 N/T``; > 0."""
    dense_factor: int = 20
    """Simulation output samples per optimization sample; >= 1."""
    tube: float = 0.05
    """Allowed state error (rad, rad/s scaled) around the optimized trajectory; > 0."""
    rtol: float = 1.0e-9
    """Relative tolerance of the integrator; > 0."""
    atol: float = 1.0e-9
    """Absolute tolerance of the integrator; > 0."""
    early_contact_tol: float = 0.005
    """Fraction of the period by which a simulated step's first contact of the swing
    heel or toe may come before the planned impact and still pass; >= 0."""

    _KEY: ClassVar[str] = "verify"
    _CHECKS: ClassVar[dict[str, Check]] = {
        "steps": _integer(1, MAX_COUNT),
        "kp": _number("a number >= 0, or null", lambda x: x >= 0, allow_none=True),
        "kd": _number("a number >= 0, or null", lambda x: x >= 0, allow_none=True),
        "time_constants": _positive,
        "dense_factor": _integer(1, 1000),
        "tube": _positive,
        "rtol": _positive,
        "atol": _positive,
        "early_contact_tol": _non_negative,
    }

    def _check_together(self) -> None:
        if (self.kp is None) != (self.kd is None):
            given, missing = ("kp", "kd") if self.kd is None else ("kd", "kp")
            raise ConfigError(
                _INIT,
                f"verify.{missing}",
                f"a number >= 0 with verify.{given} ({getattr(self, given)!r}), or both "
                "null (scaled to the step by verify.time_constants)",
                "null",
            )


@dataclass(frozen=True, kw_only=True)
class Output(_Section):
    """Where and what to write."""

    folder: str = "results"
    """Relative folder of the results (a run goes to ``folder/name``); no ``..``."""
    plots: bool = True
    """Write plots next to the numerical results."""

    _KEY: ClassVar[str] = "output"
    _CHECKS: ClassVar[dict[str, Check]] = {"folder": _folder, "plots": _boolean}
