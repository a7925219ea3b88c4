"""Hybrid simulation: stance dynamics, touchdown event, impact map, relabelling.

:class:`HybridSimulator` integrates the forward dynamics from a step start under
feed-forward plus computed-torque feedback (or feed-forward alone), finds the
touchdown, applies the impact map and the relabelling, and judges the contact
conditions along the simulated motion. Distances to the orbit use the scaled
state norm :func:`state_distance`.
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
from scipy.integrate import solve_ivp

from armswing.config import Config, Verify
from armswing.gait.results.reference import Reference
from armswing.model.biped import Biped
from armswing.verify.dense import (
    ImpactQuantities,
    contact_impact_margins,
    dense_instants,
    impact_quantities,
    stance_margins,
    worst_margin,
)
from armswing.verify.report import INF, Margin, StepOutcome

#: touchdown is looked for after this fraction of the period at the earliest
TOUCHDOWN_AFTER = 0.5
#: a step without touchdown by this multiple of the period has failed
TOUCHDOWN_BEFORE = 1.5


def error_decay_rate(kp: float, kd: float) -> float:
    """Decay rate (1/s) of the slowest mode of the tracking error under computed
    torque, ``ë + kd ė + kp e = 0``: the least ``-Re s`` over the roots of
    ``s² + kd s + kp`` (0 when the error does not decay)."""
    if kp <= 0.0 or kd <= 0.0:
        return 0.0
    disc = kd * kd - 4.0 * kp
    return (kd - math.sqrt(disc)) / 2.0 if disc > 0.0 else kd / 2.0


def step_gains(period: float, per_step: float) -> tuple[float, float]:
    """Critically damped gains ``(kp, kd)`` whose error decays ``per_step`` time
    constants in a step of ``period`` seconds."""
    rate = per_step / period
    return rate * rate, 2.0 * rate


def feedback_gains(verify: Verify, period: float) -> tuple[float, float]:
    """The computed-torque gains ``(kp, kd)`` of ``armswing-verify`` for a step of
    ``period`` seconds: the fixed pair ``verify.kp``, ``verify.kd`` when given, else
    (the default) :func:`step_gains` with ``verify.time_constants``, so that the
    error decays as many time constants in a short step as in a long one."""
    if verify.kp is not None and verify.kd is not None:
        return float(verify.kp), float(verify.kd)
    return step_gains(period, verify.time_constants)


def gains_rule(verify: Verify, period: float) -> str:
    """How :func:`feedback_gains` chose the gains for ``period``, in words for reports."""
    if verify.kp is None:
        n = f"{verify.time_constants:g}"
        return (
            f"scaled to T by the step rule kp = ({n}/T)², kd = 2·{n}/T: critically "
            f"damped, {n} time constants of the error per step"
        )
    kp, kd = feedback_gains(verify, period)
    per_step = error_decay_rate(kp, kd) * period
    return f"fixed (verify.kp, verify.kd): {per_step:.3g} time constants of the error per step"


def state_distance(x: np.ndarray, x_ref: np.ndarray, n: int, period: float) -> np.ndarray:
    """Scaled state norm ``max(‖q - q_ref‖∞, T ‖q̇ - q̇_ref‖∞)`` (rad), row by row."""
    e = np.atleast_2d(np.asarray(x) - np.asarray(x_ref))
    return np.maximum(np.max(np.abs(e[:, :n]), axis=1), period * np.max(np.abs(e[:, n:]), axis=1))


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
        Gains (:func:`feedback_gains` for the reference's period; :attr:`kp`,
        :attr:`kd`), integrator tolerances, dense factor, grid, feasibility tolerance.
    """

    def __init__(self, ref: Reference, biped: Biped, config: Config) -> None:
        self.ref, self.biped, self.config = ref, biped, config
        v = config.verify
        self.rtol, self.atol = v.rtol, v.atol
        self.kp, self.kd = feedback_gains(v, ref.T)
        self.count = dense_instants(config)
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
        b0, b1, b2 = ref.family.basis_symbolic(s)
        q_r = C @ b0
        dq_r = C @ b1 / ref.T
        ddq_r = C @ b2 / ref.T**2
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
        sole = ca.fmin(pts["heel2"][1], pts["toe2"][1])
        self._sole = ca.Function("sole_height", [x], [sole], ["x"], ["h"])
        self._mapped: dict[int, ca.Function] = {}

    def _gains(self, feedback: bool) -> tuple[float, float, float]:
        return (self.kp, self.kd, 1.0) if feedback else (0.0, 0.0, 0.0)

    def step(
        self, x0: np.ndarray, feedback: bool = True, index: int = 1, diagnose: bool = True
    ) -> StepOutcome:
        """Simulate one step from ``x0 = (q, q̇)`` to touchdown, impact and relabelling.

        Touchdown is the first contact of the swing heel *or* toe: the lower of their
        heights crossing 0 downwards after :attr:`search_from` (at once if it is
        already at or below the ground then); without it by ``TOUCHDOWN_BEFORE T`` the
        step fails (``touchdown`` None). A first contact before the planned impact
        fails the step's ``early_contact`` margin (``verify.early_contact_tol``).
        """
        ref, n = self.ref, self.ref.n
        T = ref.T
        gains = self._gains(feedback)
        evals = [0]

        def rhs(t: float, x: np.ndarray) -> np.ndarray:
            evals[0] += 1
            return np.asarray(self._rhs(t, x, *gains)).ravel()

        def touchdown(t: float, x: np.ndarray) -> float:
            return float(self._sole(x))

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
        inner = slice(1, -1) if imp is not None else slice(1, None)
        out.contact = stance_margins(
            t, R1.T, zmp.ravel(), heel.ravel(), toe.ravel(), tau.T, cfg, self.biped, inner
        )
        if imp is None:
            out.contact.append(Margin("touchdown", -INF, "s", 0.0, None, "no touchdown"))
            return
        td = out.touchdown
        early = (td - ref.T) / ref.T
        out.contact.append(
            Margin("early_contact", early, "T", cfg.verify.early_contact_tol, td, "first contact")
        )
        out.contact.extend(contact_impact_margins(imp, cfg, self.biped, td))
        flat = np.array([heel.ravel()[-1], toe.ravel()[-1]])
        tol = cfg.solver.feasibility_tol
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
