"""What the checks found: the check records and the :class:`VerifyReport`.

Each record knows whether it passed and how it reads in ``verify.json``
(``to_dict``); :meth:`VerifyReport.checks` lists every pass/fail check by name.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from armswing.config import Config
from armswing.gait.results.reference import Reference
from armswing.gait.results.result import GaitResult

INF = math.inf
#: largest relative difference between the stored and the recomputed criterion
CRITERION_RTOL = 0.01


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


#: the ``gains`` of a run without feedback
NO_FEEDBACK = "none (feed-forward alone)"


@dataclass
class SimulationSummary:
    """A multi-step run with one controller: its gains ``kp`` (1/s²), ``kd`` (1/s)
    and how they were chosen (``gains``, words of
    :func:`~armswing.verify.simulation.gains_rule`)."""

    feedback: bool
    steps: list[StepOutcome]
    requested: int
    tube: float
    period: float
    kp: float = 0.0
    kd: float = 0.0
    gains: str = NO_FEEDBACK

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
            "kp": self.kp,
            "kd": self.kd,
            "gains": self.gains,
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
    early : list of float
        Touchdown times (s) of the perturbed steps at ``h`` that touched down early
        (before the unperturbed one by more than ``verify.early_contact_tol`` of the
        period): the map is not smooth there, and the differences measure the jump.
    """

    feedback: bool
    jacobian: np.ndarray
    eigenvalues: np.ndarray
    fixed_point_error: float
    failed: int
    h: float
    tried: list[tuple[float, float, int]] = field(default_factory=list)
    early: list[float] = field(default_factory=list)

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
            "early_touchdowns": [float(t) for t in self.early],
            "jacobian": self.jacobian.tolist(),
        }


class Checked:
    """Verdicts from a ``checks()`` list of ``(name, passed)`` pairs."""

    def checks(self) -> list[tuple[str, bool]]:  # pragma: no cover - overridden
        raise NotImplementedError

    @property
    def failures(self) -> list[str]:
        """Names of the failing checks."""
        return [name for name, ok in self.checks() if not ok]

    @property
    def passed(self) -> bool:
        """Every check passed."""
        return not self.failures


@dataclass
class VerifyReport(Checked):
    """Everything :func:`~armswing.verify.verify` found."""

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

    @property
    def not_rechecked(self) -> list[str]:
        """Constraints the gait was solved with that no check here covers: those added
        through the Python API (their functions are not in the result)."""
        return [str(c.get("name")) for c in self.result.api_constraints]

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
            "not_rechecked": self.not_rechecked,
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
