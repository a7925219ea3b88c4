"""Independent verification of an optimized gait (``armswing-verify``).

Everything here is recomputed from the result's decision vector and boundary
values with numeric model calls; nothing is read back from the NLP's own
constraint vector. Four parts:

1. **Dense re-check** (:func:`dense_check`): every path constraint on a grid
   ``verify.dense_factor`` times denser than the optimized one, the impact
   constraints, the mode rules, cyclicity (:func:`cyclicity_check`), the
   consistency of the stored record (:func:`record_check`) and the criterion by
   adaptive quadrature (:func:`criterion_check`).
2. **Hybrid simulation** (:class:`HybridSimulator`): forward dynamics from the
   optimized initial state under feed-forward plus computed-torque feedback, a
   touchdown event, the impact map and the relabelling, step after step.
3. **Feed-forward alone**: the same without feedback, until the state leaves the
   tube around the orbit (reported, never pass/fail).
4. **Linearized return map** (:func:`return_map`): the Jacobian of the step map
   at the fixed point by central differences, with and without feedback.

Distances to the orbit use the *scaled state norm* (:func:`state_distance`):
``max(‖q - q_ref‖∞, T ‖q̇ - q̇_ref‖∞)`` in rad, a rate error counting for the
angle it would make over one period ``T``.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np
from scipy.integrate import quad, solve_ivp

from armswing.config import Config, config_from_dict
from armswing.gait import polynomial
from armswing.gait.layout import DecisionLayout
from armswing.gait.result import GaitResult
from armswing.model.biped import Biped

INF = math.inf
#: tolerance on cyclicity and record consistency (rad, rad/s, m, s; relative for torques)
EXACT_TOL = 1e-6
#: largest relative difference between the stored and the recomputed criterion
CRITERION_RTOL = 0.01
#: touchdown is looked for after this fraction of the period at the earliest
TOUCHDOWN_AFTER = 0.5
#: a step without touchdown by this multiple of the period has failed
TOUCHDOWN_BEFORE = 1.5
#: central-difference steps of the closed-loop return map (rad, rad/s), in the order tried:
#: the loop contracts, so the map is linear far beyond 1e-4, while at 1e-6 the
#: integrator's noise (~1e-9 / h) is as large as the eigenvalues; 1e-3 confirms
FD_STEPS_FEEDBACK = (1e-4, 1e-3)
#: the same for feed-forward alone: the open loop grows ~1e4 per step, so the step
#: shrinks until the perturbed motion stays linear
FD_STEPS_OPEN = (1e-7, 1e-8, 1e-9)
#: two steps in a row whose spectral radii differ by at most this (relative) …
FD_AGREEMENT = 0.05
#: … plus this (absolute) end the search
FD_FLOOR = 0.01


class VerifyInputError(ValueError):
    """A result that cannot be verified (wrong shapes, inconsistent mode, bad config)."""


# ----------------------------------------------------------------- the reference


@dataclass(frozen=True)
class Reference:
    """The optimized step as polynomials, rebuilt from the result.

    Attributes
    ----------
    n : int
        Number of coordinates.
    d, V, T : float
        Step length (m), speed (m/s), period ``d / V`` (s).
    coeffs : (n, 5) array
        Path coefficients in ``s = t / T``.
    q_ini, dq_ini : (n,) arrays
        The stored start of the step (rad, rad/s).
    q_minus, dq_minus : (n,) arrays
        The state just before impact, from the decision vector (inverse geometry).
    q_mid : (n,) array
        Mid-step configuration (rad).
    geometry_error : str or None
        Why the inverse geometry failed (the stored ``q_minus`` is used then).
    """

    n: int
    d: float
    V: float
    T: float
    coeffs: np.ndarray
    q_ini: np.ndarray
    dq_ini: np.ndarray
    q_minus: np.ndarray
    dq_minus: np.ndarray
    q_mid: np.ndarray
    geometry_error: str | None = None

    def at(self, t: float | np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``q, q̇, q̈`` ``(len(t), n)`` at times ``t``, clamped to ``[0, T]``."""
        t = np.clip(np.atleast_1d(np.asarray(t, dtype=float)), 0.0, self.T)
        return polynomial.evaluate(self.coeffs, self.T, t)

    @property
    def x_star(self) -> np.ndarray:
        """The fixed point of the step map: ``(q_ini, q̇_ini)``."""
        return np.concatenate([self.q_ini, self.dq_ini])


def _vector(data: Any, size: int, name: str) -> np.ndarray:
    try:
        v = np.asarray(data, dtype=float).ravel()
    except (TypeError, ValueError):
        raise VerifyInputError(f"{name}: expected {size} numbers") from None
    if v.size != size or not np.all(np.isfinite(v)):
        raise VerifyInputError(f"{name}: expected {size} finite numbers, got {v.size}")
    return v


def result_config(result: GaitResult) -> Config:
    """The result's configuration, validated; :class:`VerifyInputError` if invalid."""
    from armswing.config import ConfigError

    try:
        config = config_from_dict(result.config, source="result.json config")
    except ConfigError as exc:
        raise VerifyInputError(str(exc)) from None
    if config.mode != result.mode or config.n != result.n:
        raise VerifyInputError(
            f"mode {result.mode!r} with n = {result.n} disagrees with the config "
            f"(mode {config.mode!r}, n = {config.n})"
        )
    return config


def reference_from_result(result: GaitResult, biped: Biped) -> Reference:
    """The step polynomials from the decision vector and the stored start.

    ``d``, ``q̇⁻``, ``q_mid`` and, by inverse geometry, ``q⁻`` come from
    ``result.params``; the start ``(q_ini, q̇_ini)`` is the stored one, so that the
    cyclicity check compares it with the impact map.

    Raises
    ------
    VerifyInputError
        When a vector has the wrong length or a non-finite entry, or the speed is not > 0.
    """
    n = biped.n
    layout = DecisionLayout(n)
    x = _vector(result.params, layout.size, "params")
    parts = layout.unpack(x)
    V = float(result.speed)
    if not (math.isfinite(V) and V > 0):
        raise VerifyInputError(f"speed: expected a number > 0, got {result.speed!r}")
    d = float(parts.d)
    if not d > 0:
        raise VerifyInputError(f"params: step length d must be > 0, got {d!r}")
    T = d / V
    q_ini = _vector(result.q_ini, n, "q_ini")
    dq_ini = _vector(result.dq_ini, n, "dq_ini")
    stored_q_minus = _vector(result.q_minus, n, "q_minus")
    error = None
    try:
        q_minus = biped.inverse_geometry(d, parts.hip, float(parts.trunk), parts.arms)
    except ValueError as exc:
        error, q_minus = str(exc), stored_q_minus
    dq_minus, q_mid = np.asarray(parts.dq_minus), np.asarray(parts.q_mid)
    coeffs = polynomial.coefficients(q_ini, dq_ini, q_mid, q_minus, dq_minus, T)
    return Reference(n, d, V, T, coeffs, q_ini, dq_ini, q_minus, dq_minus, q_mid, error)


# ----------------------------------------------------------------- margins


@dataclass
class Margin:
    """Worst margin of one constraint family (≥ 0: satisfied).

    Attributes
    ----------
    name : str
        Family name.
    margin : float
        Smallest signed distance to a bound over the family, in ``unit``.
    unit : str
        Unit of the margin.
    tol : float
        Largest violation (``-margin``) that still passes.
    time : float or None
        Where the worst margin is (s since the step start).
    component : str
        Which entry of the family (a joint, heel or toe …).
    """

    name: str
    margin: float
    unit: str
    tol: float
    time: float | None = None
    component: str = ""

    @property
    def violation(self) -> float:
        """``max(0, -margin)`` (infinite for NaN)."""
        return INF if math.isnan(self.margin) else max(0.0, -self.margin)

    @property
    def passed(self) -> bool:
        """Violation within the tolerance."""
        return self.violation <= self.tol

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready."""
        return {
            "name": self.name,
            "margin": self.margin,
            "violation": self.violation,
            "unit": self.unit,
            "tol": self.tol,
            "time": self.time,
            "component": self.component,
            "passed": self.passed,
        }


def worst_margin(
    name: str,
    values: np.ndarray,
    lower: float,
    upper: float,
    unit: str,
    tol: float,
    times: np.ndarray | None = None,
    labels: list[str] | None = None,
) -> Margin:
    """Worst margin of ``lower ≤ values ≤ upper``.

    Parameters
    ----------
    values : (N, k) or (N,) array
        One row per instant (or a single row for an impact quantity).
    times : (N,) array, optional
        Instants of the rows; ``None`` for an impact quantity.
    labels : list of str, optional
        Names of the ``k`` columns.
    """
    v = np.asarray(values, dtype=float)
    v = v.reshape(len(times), -1) if times is not None else v.reshape(1, -1)
    m = np.minimum(v - lower, upper - v)
    m = np.where(np.isnan(v), -INF, m)
    row, col = np.unravel_index(int(np.argmin(m)), m.shape)
    when = None if times is None else float(times[row])
    label = labels[col] if labels else (str(col + 1) if m.shape[1] > 1 else "")
    return Margin(name, float(m[row, col]), unit, tol, when, label)


# ----------------------------------------------------------------- dense re-check


@dataclass
class DenseSamples:
    """The model evaluated along the polynomials (numeric Biped calls)."""

    t: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray
    tau: np.ndarray
    R1: np.ndarray
    zmp: np.ndarray
    rates: np.ndarray
    anatomical: dict[str, np.ndarray]
    heel2_y: np.ndarray
    toe2_y: np.ndarray


def dense_samples(ref: Reference, biped: Biped, count: int) -> DenseSamples:
    """Evaluate torques, reactions, ZMP, rates, joint angles and the swing foot on
    ``count`` evenly spaced instants of ``[0, T]``."""
    t = np.linspace(0.0, ref.T, count)
    q, dq, ddq = ref.at(t)
    tau, R1, zmp, rates, heel, toe = [], [], [], [], [], []
    anat: dict[str, list[float]] = {k: [] for k in biped.anatomical_names}
    for qk, dqk, ddqk in zip(q, dq, ddq, strict=True):
        tau.append(biped.inverse_dynamics(qk, dqk, ddqk))
        R1.append(biped.ground_reaction(qk, dqk, ddqk))
        zmp.append(biped.zmp(qk, dqk, ddqk))
        rates.append(biped.relative_rates(dqk))
        pts = biped.positions(qk)
        heel.append(pts["heel2"][1])
        toe.append(pts["toe2"][1])
        for k, v in biped.anatomical_angles(qk).items():
            anat[k].append(v)
    return DenseSamples(
        t,
        q,
        dq,
        ddq,
        np.array(tau),
        np.array(R1),
        np.array(zmp),
        np.array(rates),
        {k: np.array(v) for k, v in anat.items()},
        np.array(heel),
        np.array(toe),
    )


def path_margins(s: DenseSamples, config: Config, biped: Biped) -> list[Margin]:
    """Worst margins of the path constraints along the samples."""
    lim, foot, tol = config.limits, biped.params.foot, config.solver.feasibility_tol
    mu, t, n = lim.friction, s.t, biped.n
    an = s.anatomical
    joints = [f"joint {j}" for j in range(1, n + 1)]
    inner = slice(1, -1)
    out = [
        worst_margin("no_takeoff", s.R1[:, 1], 0.0, INF, "N", tol, t),
        worst_margin("friction", mu * s.R1[:, 1] - np.abs(s.R1[:, 0]), 0.0, INF, "N", tol, t),
        worst_margin("zmp", s.zmp, -foot.heel, foot.toe, "m", tol, t),
        worst_margin(
            "clearance",
            np.column_stack([s.heel2_y, s.toe2_y])[inner],
            0.0,
            INF,
            "m",
            tol,
            t[inner],
            ["heel", "toe"],
        ),
        worst_margin("torque", s.tau, -lim.torque_max, lim.torque_max, "N·m", tol, t, joints),
        worst_margin(
            "joint_velocity",
            s.rates[:, :6],
            -lim.velocity_max,
            lim.velocity_max,
            "rad/s",
            tol,
            t,
            joints[:6],
        ),
    ]
    for fam, bounds in (
        ("ankle", lim.ankle_range),
        ("knee", lim.knee_range),
        ("hip", lim.hip_range),
    ):
        vals = np.column_stack([an[f"{fam}1"], an[f"{fam}2"]])
        out.append(worst_margin(f"{fam}_range", vals, *bounds, "rad", tol, t, ["stance", "swing"]))
    if config.mode == "swing":
        rel = s.q[:, 6:8] - s.q[:, [2]]
        th = config.arms.theta_max
        out.append(worst_margin("arm_swing", rel, -th, th, "rad", tol, t, ["arm 1", "arm 2"]))
    return out


@dataclass
class ImpactQuantities:
    """The impact of the reference (or a simulated) step."""

    dX_plus: np.ndarray
    impulse: np.ndarray
    takeoff: np.ndarray
    q_next: np.ndarray
    dq_next: np.ndarray


def impact_quantities(biped: Biped, q_minus: np.ndarray, dq_minus: np.ndarray) -> ImpactQuantities:
    """Impact map, take-off velocities and relabelled next start (numeric)."""
    dX_plus, impulse = biped.impact(q_minus, dq_minus)
    X, _ = biped.extended_state(q_minus, dq_minus)
    takeoff = biped.takeoff_velocities(X, dX_plus)
    q_next, dq_next = biped.relabel(q_minus, dX_plus)
    return ImpactQuantities(dX_plus, impulse, takeoff, q_next, dq_next)


def contact_impact_margins(
    imp: ImpactQuantities, config: Config, biped: Biped, when: float
) -> list[Margin]:
    """Impulse normal, friction, take-off and impulse centre of pressure."""
    lim, foot, tol = config.limits, biped.params.foot, config.solver.feasibility_tol
    Ix, Iy, Im = imp.impulse
    out = [
        Margin("impulse_normal", float(Iy), "N·s", tol, when),
        Margin("impulse_friction", float(lim.friction * Iy - abs(Ix)), "N·s", tol, when),
        worst_margin("takeoff_velocity", imp.takeoff, 0.0, INF, "m/s", tol, None, ["heel", "toe"]),
    ]
    out[-1].time = when
    if lim.impulse_cop:
        cop = (Im - foot.height * Ix) / Iy if Iy != 0 else math.nan
        out.append(worst_margin("impulse_cop", cop, -foot.heel, foot.toe, "m", tol))
        out[-1].time = when
    return out


def impact_margins(ref: Reference, config: Config, biped: Biped) -> list[Margin]:
    """Impact constraints of the reference, the knee flexion at ``T⁻``, the landing
    pose, the step length bounds and the held-mode rules."""
    lim, tol, T = config.limits, config.solver.feasibility_tol, ref.T
    imp = impact_quantities(biped, ref.q_minus, ref.dq_minus)
    out = contact_impact_margins(imp, config, biped, T)
    an = biped.anatomical_angles(ref.q_minus)
    knees = [an["knee1"], an["knee2"]]
    out.append(
        worst_margin(
            "knee_flexion_at_impact",
            knees,
            lim.knee_min_impact,
            INF,
            "rad",
            tol,
            None,
            ["stance", "swing"],
        )
    )
    ankle2 = biped.positions(ref.q_minus)["A2"]
    landing = [ankle2[0] - ref.d, ankle2[1] - biped.params.foot.height, ref.q_minus[5]]
    out.append(
        worst_margin("landing_pose", landing, 0.0, 0.0, "m, rad", tol, None, ["x", "y", "q6"])
    )
    out.append(
        Margin(
            "step_length",
            float(min(ref.d - lim.step_length_min, lim.step_length_max - ref.d)),
            "m",
            tol,
        )
    )
    if config.mode == "held":
        q, dq = ref.q_minus, ref.dq_minus
        pose = [q[6] - q[2], q[7] - q[2], dq[6] - dq[2], dq[7] - dq[2]]
        labels = ["q7-q3", "q8-q3", "dq7-dq3", "dq8-dq3"]
        out.append(
            worst_margin("held_pose_at_impact", pose, 0.0, 0.0, "rad, rad/s", tol, None, labels)
        )
        eps = config.arms.held_epsilon
        if eps is not None:
            dXp = imp.dX_plus
            rel = [dXp[7] - dXp[3], dXp[8] - dXp[3]]
            out.append(
                worst_margin(
                    "held_rate_after_impact", rel, -eps, eps, "rad/s", tol, None, ["arm 1", "arm 2"]
                )
            )
    for m in out:
        if m.time is None and m.name != "step_length":
            m.time = T
    return out


def dense_check(ref: Reference, config: Config, biped: Biped) -> tuple[list[Margin], int]:
    """Every constraint, path ones on ``(samples - 1) dense_factor + 1`` instants.

    Returns the margins and the number of instants.
    """
    count = (config.grid.samples - 1) * config.verify.dense_factor + 1
    samples = dense_samples(ref, biped, count)
    return path_margins(samples, config, biped) + impact_margins(ref, config, biped), count


# ----------------------------------------------------------------- cyclicity, record


@dataclass
class Agreement:
    """A comparison of two computations of the same quantity."""

    name: str
    error: float
    tol: float
    unit: str
    detail: str = ""

    @property
    def passed(self) -> bool:
        """Error within the tolerance (NaN fails)."""
        return bool(self.error <= self.tol)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready."""
        return {
            "name": self.name,
            "error": self.error,
            "tol": self.tol,
            "unit": self.unit,
            "detail": self.detail,
            "passed": self.passed,
        }


def cyclicity_check(ref: Reference, biped: Biped) -> list[Agreement]:
    """Impact map + relabelling of ``(q⁻, q̇⁻)`` against the polynomials' start."""
    imp = impact_quantities(biped, ref.q_minus, ref.dq_minus)
    q0, dq0, _ = ref.at(0.0)
    return [
        Agreement(
            "cyclicity q",
            float(np.max(np.abs(imp.q_next - q0[0]))),
            EXACT_TOL,
            "rad",
            "max |E(q⁻) - q(0)|",
        ),
        Agreement(
            "cyclicity dq",
            float(np.max(np.abs(imp.dq_next - dq0[0]))),
            EXACT_TOL,
            "rad/s",
            "max |E(Ẋ⁺) - q̇(0)|",
        ),
    ]


def record_check(ref: Reference, result: GaitResult, biped: Biped) -> list[Agreement]:
    """The stored boundary values and ``trajectory.csv`` against the recomputation."""
    n = ref.n
    out = []
    if ref.geometry_error is not None:
        out.append(Agreement("record q_minus", INF, EXACT_TOL, "rad", ref.geometry_error))
    else:
        err = np.max(np.abs(_vector(result.q_minus, n, "q_minus") - ref.q_minus))
        out.append(
            Agreement(
                "record q_minus", float(err), EXACT_TOL, "rad", "stored q⁻ vs inverse geometry"
            )
        )
    stored = [
        ("dq_minus", result.dq_minus, ref.dq_minus, "rad/s"),
        ("q_int", result.q_int, ref.q_mid, "rad"),
    ]
    for name, a, b, unit in stored:
        err = float(np.max(np.abs(_vector(a, n, name) - b)))
        out.append(Agreement(f"record {name}", err, EXACT_TOL, unit, "stored vs parameters"))
    scalars = [
        ("step_length", result.step_length, ref.d, "m"),
        ("period", result.period, ref.T, "s"),
    ]
    for name, a, b, unit in scalars:
        err = abs(float(a) - b) if a is not None else INF
        out.append(Agreement(f"record {name}", err, EXACT_TOL, unit, "stored vs d / V"))
    table, t = result.trajectory, result.trajectory_t
    if table.size:
        if table.shape[1] < 4 * n:
            out.append(
                Agreement(
                    "record trajectory.csv",
                    INF,
                    EXACT_TOL,
                    "",
                    f"expected at least {4 * n} columns after t",
                )
            )
            return out
        q, dq, ddq = ref.at(t)
        tau = np.array([biped.inverse_dynamics(*row) for row in zip(q, dq, ddq, strict=True)])
        mine = np.hstack([q, dq, ddq, tau])
        theirs = table[:, : 4 * n]
        err = float(np.max(np.abs(mine - theirs) / (1.0 + np.abs(mine))))
        out.append(
            Agreement(
                "record trajectory.csv",
                err,
                EXACT_TOL,
                "relative",
                f"{len(t)} rows of q, dq, ddq, tau",
            )
        )
    return out


# ----------------------------------------------------------------- criterion


@dataclass
class CriterionCheck:
    """The criterion by adaptive quadrature against the stored one."""

    value: float
    arms: float
    stored: float
    stored_arms: float
    quad_error: float
    evaluations: int

    @property
    def relative_difference(self) -> float:
        """``|stored - value| / |value|``."""
        return abs(self.stored - self.value) / abs(self.value) if self.value else INF

    @property
    def passed(self) -> bool:
        """Within :data:`CRITERION_RTOL`."""
        return bool(self.relative_difference <= CRITERION_RTOL)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready."""
        return {
            "quadrature": self.value,
            "quadrature_arms": self.arms,
            "stored": self.stored,
            "stored_arms": self.stored_arms,
            "quadrature_abs_error": self.quad_error,
            "evaluations": self.evaluations,
            "relative_difference": self.relative_difference,
            "tol": CRITERION_RTOL,
            "passed": self.passed,
        }


def criterion_check(ref: Reference, result: GaitResult, biped: Biped) -> CriterionCheck:
    """``(1/d) ∫₀ᵀ ΓᵀΓ dt`` by ``scipy.integrate.quad`` (limit 200), arms share too."""
    calls = [0]

    def torques(t: float) -> np.ndarray:
        calls[0] += 1
        q, dq, ddq = ref.at(t)
        return biped.inverse_dynamics(q[0], dq[0], ddq[0])

    opts = {"limit": 200, "epsabs": 0.0, "epsrel": 1e-10}
    total, err = quad(lambda t: float(np.sum(torques(t) ** 2)), 0.0, ref.T, **opts)
    arms = 0.0
    if ref.n == 8:
        arms, _ = quad(lambda t: float(np.sum(torques(t)[6:] ** 2)), 0.0, ref.T, **opts)
    stored_arms = result.criterion_arms if result.criterion_arms is not None else math.nan
    stored = result.criterion if result.criterion is not None else math.nan
    return CriterionCheck(
        total / ref.d, arms / ref.d, float(stored), float(stored_arms), err / ref.d, calls[0]
    )


# ----------------------------------------------------------------- simulation


def state_distance(x: np.ndarray, x_ref: np.ndarray, n: int, period: float) -> np.ndarray:
    """Scaled state norm ``max(‖q - q_ref‖∞, T ‖q̇ - q̇_ref‖∞)`` (rad), row by row."""
    e = np.atleast_2d(np.asarray(x) - np.asarray(x_ref))
    return np.maximum(np.max(np.abs(e[:, :n]), axis=1), period * np.max(np.abs(e[:, n:]), axis=1))


@dataclass
class StepOutcome:
    """One simulated step.

    Attributes
    ----------
    touchdown : float or None
        Time of touchdown since the step start (s); None when it never came.
    start_error : float
        Scaled distance of the starting state from ``(q_ini, q̇_ini)`` (rad).
    tube_error, tube_time : float
        Largest scaled distance from the reference along the step, and where.
    x_start, x_minus, x_next : arrays
        State at the start, just before impact, after impact and relabelling.
    contact : list of Margin
        Contact conditions along the simulated motion and at its impact.
    """

    index: int
    touchdown: float | None
    start_error: float
    tube_error: float
    tube_time: float
    x_start: np.ndarray
    x_minus: np.ndarray | None
    x_next: np.ndarray | None
    contact: list[Margin] = field(default_factory=list)
    evaluations: int = 0

    @property
    def contact_ok(self) -> bool:
        """Every contact condition holds."""
        return all(m.passed for m in self.contact)

    def to_dict(self, period: float) -> dict[str, Any]:
        """JSON-ready."""
        return {
            "step": self.index,
            "touchdown": self.touchdown,
            "touchdown_minus_T": None if self.touchdown is None else self.touchdown - period,
            "start_error": self.start_error,
            "tube_error": self.tube_error,
            "tube_time": self.tube_time,
            "contact_ok": self.contact_ok,
            "contact": [m.to_dict() for m in self.contact],
            "x_start": self.x_start.tolist(),
            "x_next": None if self.x_next is None else self.x_next.tolist(),
            "rhs_evaluations": self.evaluations,
        }


class HybridSimulator:
    """Stance dynamics under feed-forward plus computed-torque feedback, touchdown
    event, impact map and relabelling.

    The torque is ``Γ = w Γ_ct + (1 - w) Γ_ref`` with ``Γ_ref(t)`` the inverse
    dynamics of the reference and ``Γ_ct = inverse_dynamics(q, q̇, q̈_ref +
    kd (q̇_ref - q̇) + kp (q_ref - q))`` the computed-torque law (which contains the
    feed-forward); ``w = 1`` with feedback, ``w = 0`` feed-forward alone. The
    reference is indexed by the time since the step start, clamped at ``T``.

    Parameters
    ----------
    ref : Reference
        The step to track.
    biped : Biped
        The model (its CasADi functions are composed once here).
    config : Config
        Gains, integrator tolerances, dense factor, grid, feasibility tolerance.
    """

    def __init__(self, ref: Reference, biped: Biped, config: Config) -> None:
        self.ref, self.biped, self.config = ref, biped, config
        v = config.verify
        self.rtol, self.atol = v.rtol, v.atol
        self.count = (config.grid.samples - 1) * v.dense_factor + 1
        self._build()
        self.search_from = self._search_start()

    def _search_start(self) -> float:
        """When touchdown is looked for: from the last height maximum of the reference
        swing ankle before ``T`` (its final descent), and not before ``TOUCHDOWN_AFTER T``.

        A reference swing foot may graze the ground mid-swing within the feasibility
        tolerance (the clearance margin reports it); that graze is not a landing.
        """
        T = self.ref.T
        t = np.linspace(TOUCHDOWN_AFTER * T, T, self.count)
        q, dq, _ = self.ref.at(t)
        h = np.array(
            [float(self._height(np.concatenate([a, b]))) for a, b in zip(q, dq, strict=True)]
        )
        peaks = np.flatnonzero((h[1:-1] >= h[:-2]) & (h[1:-1] > h[2:])) + 1
        return float(t[peaks[-1]]) if peaks.size else TOUCHDOWN_AFTER * T

    def _build(self) -> None:
        n, fns, ref = self.ref.n, self.biped.functions, self.ref
        t, x = ca.SX.sym("t"), ca.SX.sym("x", 2 * n)
        kp, kd, w = ca.SX.sym("kp"), ca.SX.sym("kd"), ca.SX.sym("w")
        q, dq = x[:n], x[n:]
        s = ca.fmin(ca.fmax(t / ref.T, 0), 1)
        C = ca.DM(ref.coeffs)
        q_r = C @ ca.vertcat(*[s**k for k in range(5)])
        dq_r = C @ ca.vertcat(0, 1, 2 * s, 3 * s**2, 4 * s**3) / ref.T
        ddq_r = C @ ca.vertcat(0, 0, 2, 6 * s, 12 * s**2) / ref.T**2
        tau_ff = fns["inverse_dynamics"](q_r, dq_r, ddq_r)
        tau_ct = fns["inverse_dynamics"](q, dq, ddq_r + kd * (dq_r - dq) + kp * (q_r - q))
        tau = w * tau_ct + (1 - w) * tau_ff
        ddq = fns["forward_dynamics"](q, dq, tau)
        args, names = [t, x, kp, kd, w], ["t", "x", "kp", "kd", "w"]
        self._rhs = ca.Function("closed_loop", args, [ca.vertcat(dq, ddq)], names, ["dx"])
        pts = dict(zip(self.biped.point_names, fns["positions"](q), strict=True))
        R1 = fns["ground_reaction"](q, dq, ddq)
        zmp = fns["zmp"](q, dq, ddq)
        self._diag = ca.Function(
            "diagnostics",
            args,
            [tau, R1, zmp, pts["heel2"][1], pts["toe2"][1]],
            names,
            ["tau", "R1", "zmp", "heel2_y", "toe2_y"],
        )
        height = pts["A2"][1] - self.biped.params.foot.height
        self._height = ca.Function("ankle_height", [x], [height], ["x"], ["h"])
        self._mapped: dict[int, ca.Function] = {}

    def _gains(self, feedback: bool) -> tuple[float, float, float]:
        v = self.config.verify
        return (v.kp, v.kd, 1.0) if feedback else (0.0, 0.0, 0.0)

    def step(
        self, x0: np.ndarray, feedback: bool = True, index: int = 1, diagnose: bool = True
    ) -> StepOutcome:
        """Simulate one step from ``x0 = (q, q̇)`` to touchdown, impact and relabelling.

        Touchdown is the swing ankle height ``y_A2 - h_p`` crossing 0 downwards after
        :attr:`search_from` (at once if the ankle is already at or below the ground
        then); without it by ``TOUCHDOWN_BEFORE T`` the step fails (``touchdown`` None).
        """
        ref, n = self.ref, self.ref.n
        T = ref.T
        gains = self._gains(feedback)
        evals = [0]

        def rhs(t: float, x: np.ndarray) -> np.ndarray:
            evals[0] += 1
            return np.asarray(self._rhs(t, x, *gains)).ravel()

        def touchdown(t: float, x: np.ndarray) -> float:
            return float(self._height(x))

        touchdown.terminal = True  # type: ignore[attr-defined]
        touchdown.direction = -1  # type: ignore[attr-defined]
        grid = np.linspace(0.0, TOUCHDOWN_BEFORE * T, int(TOUCHDOWN_BEFORE * (self.count - 1)) + 1)
        t_mid = self.search_from
        opts = {"method": "DOP853", "rtol": self.rtol, "atol": self.atol}
        x0 = np.asarray(x0, dtype=float)
        eval_first = np.append(grid[grid < t_mid], t_mid) if diagnose else None
        first = solve_ivp(rhs, (0.0, t_mid), x0, t_eval=eval_first, **opts)
        x_mid = first.y[:, -1] if first.success else None
        ts, xs = [first.t], [first.y]
        t_td, x_minus = None, None
        if x_mid is not None and np.all(np.isfinite(x_mid)) and touchdown(t_mid, x_mid) <= 0:
            t_td, x_minus = t_mid, x_mid
        elif x_mid is not None and np.all(np.isfinite(x_mid)):
            sec = solve_ivp(
                rhs,
                (t_mid, grid[-1]),
                x_mid,
                events=touchdown,
                t_eval=grid[grid > t_mid] if diagnose else None,
                **opts,
            )
            ts.append(sec.t)
            xs.append(sec.y)
            if sec.status == 1 and sec.t_events[0].size:
                t_td, x_minus = float(sec.t_events[0][0]), sec.y_events[0][0]
        start_error = float(state_distance(x0, ref.x_star, n, T)[0])
        outcome = StepOutcome(
            index, t_td, start_error, math.nan, math.nan, x0, x_minus, None, evaluations=evals[0]
        )
        imp = None
        if x_minus is not None:
            imp = impact_quantities(self.biped, x_minus[:n], x_minus[n:])
            outcome.x_next = np.concatenate([imp.q_next, imp.dq_next])
        if diagnose:
            t_all = np.concatenate(ts)
            x_all = np.hstack(xs)
            if x_minus is not None:
                t_all = np.append(t_all, t_td)
                x_all = np.column_stack([x_all, x_minus])
            self._diagnose(outcome, t_all, x_all, gains, imp)
        outcome.evaluations = evals[0]
        return outcome

    def _diagnose(
        self,
        out: StepOutcome,
        t: np.ndarray,
        x: np.ndarray,
        gains: tuple[float, float, float],
        imp: ImpactQuantities | None,
    ) -> None:
        """Tube error and contact conditions along the simulated motion."""
        ref, n, cfg = self.ref, self.ref.n, self.config
        q_r, dq_r, _ = ref.at(t)
        err = state_distance(x.T, np.hstack([q_r, dq_r]), n, ref.T)
        k = int(np.argmax(np.where(np.isnan(err), INF, err)))
        out.tube_error, out.tube_time = float(err[k]), float(t[k])
        m = t.size
        if m not in self._mapped:
            self._mapped[m] = self._diag.map(m)
        tau, R1, zmp, heel, toe = (np.array(o) for o in self._mapped[m](t[None, :], x, *gains))
        lim, foot, tol = cfg.limits, self.biped.params.foot, cfg.solver.feasibility_tol
        mu = lim.friction
        Rx, Ry = R1[0], R1[1]
        inner = slice(1, -1) if imp is not None else slice(1, None)
        joints = [f"joint {j}" for j in range(1, n + 1)]
        out.contact = [
            worst_margin("no_takeoff", Ry, 0.0, INF, "N", tol, t),
            worst_margin("friction", mu * Ry - np.abs(Rx), 0.0, INF, "N", tol, t),
            worst_margin("zmp", zmp.ravel(), -foot.heel, foot.toe, "m", tol, t),
            worst_margin(
                "clearance",
                np.column_stack([heel.ravel(), toe.ravel()])[inner],
                0.0,
                INF,
                "m",
                tol,
                t[inner],
                ["heel", "toe"],
            ),
            worst_margin("torque", tau.T, -lim.torque_max, lim.torque_max, "N·m", tol, t, joints),
        ]
        if imp is None:
            out.contact.append(Margin("touchdown", -INF, "s", 0.0, None, "no touchdown"))
            return
        td = out.touchdown
        out.contact.extend(contact_impact_margins(imp, cfg, self.biped, td))
        flat = np.array([heel.ravel()[-1], toe.ravel()[-1]])
        out.contact.append(
            worst_margin("flat_landing", flat, 0.0, 0.0, "m", tol, None, ["heel", "toe"])
        )
        out.contact[-1].time = td

    def run(
        self, steps: int, feedback: bool = True, tube: float | None = None
    ) -> list[StepOutcome]:
        """Simulate up to ``steps`` steps from ``(q_ini, q̇_ini)``.

        Stops early after a step without touchdown, or, when ``tube`` is given,
        after the first step that leaves the tube.
        """
        x = self.ref.x_star.copy()
        out = []
        for k in range(1, steps + 1):
            o = self.step(x, feedback, k)
            out.append(o)
            left = tube is not None and not (o.tube_error <= tube)
            if o.x_next is None or left or not np.all(np.isfinite(o.x_next)):
                break
            x = o.x_next
        return out


@dataclass
class ReturnMap:
    """Linearization of the step map ``P: (q, q̇)ₖ ↦ (q, q̇)ₖ₊₁`` at the fixed point.

    Attributes
    ----------
    feedback : bool
        With the computed-torque feedback, or feed-forward alone.
    jacobian : (2n, 2n) array
        Central-difference Jacobian with step ``h``.
    eigenvalues : (2n,) complex array
        Largest modulus first.
    fixed_point_error : float
        Scaled distance of ``P(x*)`` from ``x*`` (rad).
    failed : int
        Perturbed steps without touchdown at the step ``h`` (the map is then unknown).
    h : float
        Finite-difference step used (rad, rad/s).
    tried : list of (h, spectral radius, failed)
        Every step tried, largest first.
    """

    feedback: bool
    jacobian: np.ndarray
    eigenvalues: np.ndarray
    fixed_point_error: float
    failed: int
    h: float
    tried: list[tuple[float, float, int]] = field(default_factory=list)

    @property
    def spectral_radius(self) -> float:
        """Largest eigenvalue modulus (infinite when a perturbed step failed)."""
        if self.failed or not np.all(np.isfinite(self.eigenvalues)):
            return INF
        return float(np.max(np.abs(self.eigenvalues)))

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready (eigenvalues as [re, im] pairs, largest modulus first)."""
        return {
            "feedback": self.feedback,
            "spectral_radius": self.spectral_radius,
            "eigenvalues": [[float(e.real), float(e.imag)] for e in self.eigenvalues],
            "moduli": [float(abs(e)) for e in self.eigenvalues],
            "fixed_point_error": self.fixed_point_error,
            "failed_steps": self.failed,
            "fd_step": self.h,
            "fd_steps_tried": [
                {"h": h, "spectral_radius": r, "failed": f} for h, r, f in self.tried
            ],
            "jacobian": self.jacobian.tolist(),
        }


def _jacobian(sim: HybridSimulator, feedback: bool, h: float) -> tuple[np.ndarray, int]:
    """Central differences of the step map at ``x*`` with step ``h`` (``4 n`` steps)."""
    x_star = sim.ref.x_star
    N = x_star.size
    J = np.full((N, N), math.nan)
    failed = 0
    for i in range(N):
        e = np.zeros(N)
        e[i] = h
        plus = sim.step(x_star + e, feedback, diagnose=False).x_next
        minus = sim.step(x_star - e, feedback, diagnose=False).x_next
        if plus is None or minus is None:
            failed += 1
            continue
        J[:, i] = (plus - minus) / (2 * h)
    return J, failed


def return_map(
    sim: HybridSimulator,
    feedback: bool,
    steps: tuple[float, ...] | None = None,
    keep_later: bool | None = None,
) -> ReturnMap:
    """Jacobian of the step map at the fixed point by central differences.

    The steps ``h`` are tried in order (:data:`FD_STEPS_FEEDBACK` or
    :data:`FD_STEPS_OPEN` by default) until two in a row give spectral radii within
    ``FD_AGREEMENT`` (relative) plus ``FD_FLOOR``; of that pair the earlier is kept
    (with feedback: least noise) or the later (feed-forward, ``keep_later``: least
    nonlinearity). A step at which a perturbed step misses its touchdown (the motion
    left the linear range) is skipped.
    """
    if steps is None:
        steps = FD_STEPS_FEEDBACK if feedback else FD_STEPS_OPEN
    if keep_later is None:
        keep_later = not feedback
    if not steps or not all(h > 0 for h in steps):
        raise ValueError(f"steps: expected finite-difference steps > 0, got {steps!r}")
    x_star, n, T = sim.ref.x_star, sim.ref.n, sim.ref.T
    centre = sim.step(x_star, feedback, diagnose=False).x_next
    fp = INF if centre is None else float(state_distance(centre, x_star, n, T)[0])
    tried: list[tuple[float, float, int]] = []
    maps: list[ReturnMap] = []
    for h in steps:
        J, failed = _jacobian(sim, feedback, h)
        eig = np.linalg.eigvals(J) if not failed else np.full(J.shape[0], math.nan, complex)
        eig = eig[np.argsort(-np.abs(eig))]
        current = ReturnMap(feedback, J, eig, fp, failed, h, tried)
        maps.append(current)
        tried.append((h, current.spectral_radius, failed))
        good = [m for m in maps if not m.failed]
        if len(good) >= 2 and good[-2] is maps[-2] and not failed:
            r0, r1 = good[-2].spectral_radius, good[-1].spectral_radius
            if abs(r1 - r0) <= FD_AGREEMENT * max(r0, r1) + FD_FLOOR:
                return good[-1] if keep_later else good[-2]
    good = [m for m in maps if not m.failed]
    if not good:
        return maps[-1]
    return good[-1] if keep_later else good[0]


# ----------------------------------------------------------------- the report


@dataclass
class SimulationSummary:
    """A multi-step run with one controller."""

    feedback: bool
    steps: list[StepOutcome]
    requested: int
    tube: float
    period: float

    @property
    def steps_in_tube(self) -> int:
        """Complete steps (with touchdown) whose motion stayed inside the tube."""
        k = 0
        for o in self.steps:
            if o.touchdown is None or not (o.tube_error <= self.tube):
                break
            k += 1
        return k

    @property
    def left_tube(self) -> tuple[int, float] | None:
        """(step, time since its start) where the state first left the tube."""
        for o in self.steps:
            if not (o.tube_error <= self.tube):
                return o.index, o.tube_time
            if o.touchdown is None:
                return o.index, math.nan
        return None

    @property
    def contact_ok(self) -> bool:
        """Contact conditions held along every simulated step."""
        return all(o.contact_ok for o in self.steps)

    @property
    def passed(self) -> bool:
        """All requested steps completed inside the tube with the contacts holding."""
        return (
            len(self.steps) == self.requested
            and self.steps_in_tube == self.requested
            and self.contact_ok
        )

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready."""
        left = self.left_tube
        return {
            "feedback": self.feedback,
            "requested_steps": self.requested,
            "simulated_steps": len(self.steps),
            "steps_in_tube": self.steps_in_tube,
            "left_tube": None if left is None else {"step": left[0], "time": left[1]},
            "tube": self.tube,
            "contact_ok": self.contact_ok,
            "max_tube_error": max((o.tube_error for o in self.steps), default=math.nan),
            "steps": [o.to_dict(self.period) for o in self.steps],
        }


@dataclass
class VerifyReport:
    """Everything :func:`verify` found."""

    result: GaitResult
    config: Config
    reference: Reference
    dense: list[Margin]
    dense_instants: int
    cyclicity: list[Agreement]
    record: list[Agreement]
    criterion: CriterionCheck
    closed_loop: SimulationSummary | None = None
    open_loop: SimulationSummary | None = None
    map_feedback: ReturnMap | None = None
    map_open: ReturnMap | None = None
    timings: dict[str, float] = field(default_factory=dict)

    def checks(self) -> list[tuple[str, bool]]:
        """Every pass/fail check by name (feed-forward stability is not one)."""
        out = [(f"dense:{m.name}", m.passed) for m in self.dense]
        out += [(a.name.replace(" ", ":"), a.passed) for a in self.cyclicity + self.record]
        out.append(("criterion", self.criterion.passed))
        if self.closed_loop is not None:
            cl = self.closed_loop
            out.append(
                (
                    "simulation:touchdown",
                    all(o.touchdown is not None for o in cl.steps)
                    and len(cl.steps) == cl.requested,
                )
            )
            out.append(("simulation:tube", cl.steps_in_tube == cl.requested))
            out.append(("simulation:contact", cl.contact_ok))
        if self.map_feedback is not None:
            out.append(("return_map", self.map_feedback.spectral_radius < 1.0))
        return out

    @property
    def failures(self) -> list[str]:
        """Names of the failing checks."""
        return [name for name, ok in self.checks() if not ok]

    @property
    def passed(self) -> bool:
        """Every check passed."""
        return not self.failures

    def to_dict(self) -> dict[str, Any]:
        """The ``verify.json`` document."""
        r, ref = self.result, self.reference
        doc: dict[str, Any] = {
            "mode": r.mode,
            "n": r.n,
            "speed": ref.V,
            "step_length": ref.d,
            "period": ref.T,
            "passed": self.passed,
            "failures": self.failures,
            "state_norm": "max(|q - q_ref|_inf, T |dq - dq_ref|_inf), rad",
            "dense": {
                "instants": self.dense_instants,
                "constraints": [m.to_dict() for m in self.dense],
            },
            "cyclicity": [a.to_dict() for a in self.cyclicity],
            "record": [a.to_dict() for a in self.record],
            "criterion": self.criterion.to_dict(),
            "verify_config": self.config.verify.to_dict(),
            "feasibility_tol": self.config.solver.feasibility_tol,
            "timings_s": self.timings,
        }
        if self.closed_loop is not None:
            doc["closed_loop"] = self.closed_loop.to_dict()
        if self.open_loop is not None:
            doc["feed_forward"] = {**self.open_loop.to_dict(), "pass_fail": False}
        if self.map_feedback is not None:
            doc["return_map_feedback"] = self.map_feedback.to_dict()
        if self.map_open is not None:
            doc["return_map_feed_forward"] = self.map_open.to_dict()
        return _plain(doc)


def _plain(obj: Any) -> Any:
    """JSON-safe copy: numpy to Python, non-finite floats to None."""
    if isinstance(obj, dict):
        return {k: _plain(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_plain(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _plain(obj.tolist())
    if isinstance(obj, bool | np.bool_):
        return bool(obj)
    if isinstance(obj, int | np.integer):
        return int(obj)
    if isinstance(obj, float | np.floating):
        return float(obj) if math.isfinite(obj) else None
    return obj


def verify(
    result: GaitResult,
    steps: int | None = None,
    simulate: bool = True,
    progress: Callable[[str], None] | None = None,
) -> VerifyReport:
    """Run every check on ``result``.

    Parameters
    ----------
    result : GaitResult
        A loaded result (``load_result``).
    steps : int, optional
        Steps to simulate; ``config.verify.steps`` by default.
    simulate : bool
        False: the dense re-check, cyclicity, record and criterion only.
    progress : callable, optional
        Called with a short message before each part.

    Raises
    ------
    VerifyInputError
        When the result cannot be verified at all.
    """
    say = progress or (lambda _msg: None)
    config = result_config(result)
    steps = config.verify.steps if steps is None else int(steps)
    if steps < 1:
        raise VerifyInputError(f"steps: expected an integer >= 1, got {steps}")
    timings: dict[str, float] = {}
    clock = time.perf_counter()
    biped = Biped(config.n, config.model)
    ref = reference_from_result(result, biped)
    say("dense re-check")
    dense, count = dense_check(ref, config, biped)
    cyc = cyclicity_check(ref, biped)
    rec = record_check(ref, result, biped)
    crit = criterion_check(ref, result, biped)
    timings["dense"] = time.perf_counter() - clock
    report = VerifyReport(result, config, ref, dense, count, cyc, rec, crit, timings=timings)
    if not simulate:
        return report
    sim = HybridSimulator(ref, biped, config)
    tube, T = config.verify.tube, ref.T
    clock = time.perf_counter()
    say(f"closed-loop simulation, {steps} steps")
    report.closed_loop = SimulationSummary(True, sim.run(steps, True), steps, tube, T)
    say("feed-forward simulation")
    report.open_loop = SimulationSummary(False, sim.run(steps, False, tube), steps, tube, T)
    timings["simulation"] = time.perf_counter() - clock
    clock = time.perf_counter()
    say("return map with feedback")
    report.map_feedback = return_map(sim, True)
    say("return map without feedback")
    report.map_open = return_map(sim, False)
    timings["return_map"] = time.perf_counter() - clock
    return report
