"""Pseudo-arclength continuation of an NLP's first-order (KKT) points in (x, V).

IPOPT finds minima at a fixed speed ``V``. Where a branch of minima turns back in
speed (a fold), its other half is saddle points, which a minimizer does not converge
to, and stepping the speed cannot pass the turning point. Here the KKT conditions at
a fixed active set ``A`` (constraint rows and decision bounds at a bound),

    ∇ₓf(x, V) + Σ_A λ_i ∇ₓG_i(x, V) = 0,     G_A(x, V) = b_A,

are N equations in the N + 1 unknowns ``z = (x, λ_A, V)``: a curve. It is followed by
Keller's predictor-corrector: a step ``ds`` along the tangent (the Jacobian's null
vector, oriented as the last), then Newton on the equations plus the row
``t · (z - z_pred) = 0``. Arclength is measured in ``(x, V)`` only (multipliers
have another scale).

Along the curve:

- a **fold** is where the tangent's speed component changes sign; it is located by
  bisection of the step until the bracket's speeds differ by at most :data:`FOLD_TOL`;
- a point's **kind** is the inertia of the reduced Hessian ``Zᵀ ∇ₓ²L Z`` (``Z`` a
  basis of the active rows' null space): a strict minimum has no negative eigenvalue,
  a saddle of index k has k;
- an **active-set event** is an inactive row reaching its bound or an active
  multiplier reaching zero; it is located by interpolation, and the set changes there.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import casadi as ca
import numpy as np
import scipy.linalg

#: a row within this (times 1 + |bound|) of its bound is active at a start
ACTIVE_TOL = 1e-6
#: a multiplier below this (times 1 + its largest) is zero: the row leaves the set
MULTIPLIER_TOL = 1e-9
#: Newton's corrector converges when its last update is below this (largest entry)
NEWTON_TOL = 1e-9
#: Newton iterations at most per corrector, and at a start (IPOPT's multipliers can be
#: far from the active set's own where they are large)
NEWTON_MAX, START_NEWTON = 8, 30
#: a start's KKT point must lie within this (largest entry) of the minimizer
START_DRIFT = 1e-3
#: the first, smallest and largest arclength steps (in (x, V), rad, m, rad/s and m/s)
FIRST_STEP, MIN_STEP, MAX_STEP = 0.01, 1e-5, 0.05
#: a fold's speed bracket is bisected until it is this wide (m/s)
FOLD_TOL = 1e-6
#: an eigenvalue of the reduced Hessian below -this (times its largest) is negative
INERTIA_TOL = 1e-9
#: rows whose gradients add less than this (relative) to the others' span are dependent
RANK_TOL = 1e-8
#: active-set events one continuation goes through at most
MAX_EVENTS = 8


@dataclass(frozen=True)
class KKTPoint:
    """A point of the curve: the decision vector, the speed, the active rows (indices
    into ``G = (g, x)``) with their bounds and multipliers, the unit tangent in ``z``
    (arclength in ``(x, V)``), the number of negative reduced-Hessian eigenvalues, the
    objective and every row's value ``G`` there."""

    x: np.ndarray
    V: float
    active: np.ndarray
    bound: np.ndarray
    lam: np.ndarray
    tangent: np.ndarray
    negative: int
    objective: float
    G: np.ndarray

    @property
    def minimum(self) -> bool:
        """A strict local minimum (for the active set): no negative eigenvalue."""
        return self.negative == 0


@dataclass(frozen=True)
class Passage:
    """What following the curve from a minimum in one direction of speed met first.

    ``kind``: ``"through"`` (it went ``span`` beyond the start still a minimum: the
    speed does not turn there; ``last`` is the point at exactly that speed),
    ``"fold"`` (the speed turned back: ``folds`` are the speed brackets of its turning
    points, and ``resumed`` the first minimum after
    the saddle half turned again, or None), ``"range"`` (it left the speed range) or
    ``"failed"`` (the corrector did not converge at the smallest step). ``last`` is the
    last point reached, ``events`` the active-set changes passed, ``steps`` the
    corrector solves taken."""

    kind: str
    last: KKTPoint
    folds: tuple[tuple[float, float], ...] = ()
    resumed: KKTPoint | None = None
    events: int = 0
    steps: int = 0

    @property
    def fold(self) -> tuple[float, float] | None:
        """The first turning point's speed bracket, or None."""
        return self.folds[0] if self.folds else None


class KKTSystem:
    """The KKT conditions of one NLP, as one CasADi function of ``(x, p, λ)``: the
    Lagrangian's gradient, the rows ``G = (g, x)`` and both their Jacobians in ``(x, V)``.

    ``nlp`` has the :class:`armswing.gait.nlp.transcription.Transcription` fields
    ``x, p, f, g, lbg, ubg, lbx, ubx`` and ``parameters(V)``; the speed is ``p[0]``.
    """

    def __init__(self, nlp) -> None:
        x, p = nlp.x, nlp.p
        n = x.numel()
        G = ca.vertcat(nlp.g, x)
        lam = type(x).sym("lam", G.numel())
        y = ca.vertcat(x, p[0])
        grad = ca.gradient(nlp.f + ca.dot(lam, G), x)
        self.function = ca.Function(
            "kkt", [x, p, lam], [grad, G, ca.jacobian(grad, y), ca.jacobian(G, y), nlp.f]
        )
        self.n, self.rows = n, G.numel()
        self.lower = np.concatenate([nlp.lbg, nlp.lbx])
        self.upper = np.concatenate([nlp.ubg, nlp.ubx])
        self.parameters: Callable[[float], np.ndarray] = nlp.parameters

    def evaluate(self, x: np.ndarray, V: float, active: np.ndarray, lam: np.ndarray):
        """``(gradient, G, d gradient / d(x, V), dG / d(x, V), f)`` as arrays."""
        full = np.zeros(self.rows)
        full[active] = lam
        out = self.function(x, self.parameters(V), full)
        return (*(np.array(o, float) for o in out[:4]), float(out[4]))

    def equations(self, z: np.ndarray, active: np.ndarray, bound: np.ndarray):
        """The residual ``F(z)`` and its Jacobian ``dF/dz`` (``N × N+1``), with the
        rows ``G`` and the objective at ``z``."""
        n, k = self.n, active.size
        x, lam, V = z[:n], z[n : n + k], float(z[-1])
        grad, G, dgrad, dG, f = self.evaluate(x, V, active, lam)
        G = G.ravel()
        J = np.zeros((n + k, n + k + 1))
        J[:n, :n], J[:n, -1] = dgrad[:, :n], dgrad[:, n]
        J[:n, n : n + k] = dG[active, :n].T
        J[n:, :n], J[n:, -1] = dG[active, :n], dG[active, n]
        return np.concatenate([grad.ravel(), G[active] - bound]), J, G, f, dgrad[:, :n], dG

    def start(self, x: np.ndarray, V: float, direction: float) -> KKTPoint:
        """The curve's point at a minimizer's ``x`` (IPOPT's, converged), corrected at
        fixed ``V``: the rows within :data:`ACTIVE_TOL` of a bound whose gradients are
        independent are the active set (the others, dependent on them, stay at their
        bounds to first order), their multipliers the least-squares ones. Its tangent
        points to increasing speed when ``direction > 0``.

        Raises
        ------
        ArithmeticError
            When Newton's corrector does not converge (the point is not regular), or
            converges away from ``x`` (by more than :data:`START_DRIFT`).
        """
        x = np.asarray(x, float)
        grad, G, _, dG, _ = self.evaluate(x, V, np.empty(0, int), np.empty(0))
        G = G.ravel()
        at_lo = np.abs(G - self.lower) <= ACTIVE_TOL * (1.0 + np.abs(_finite(self.lower)))
        at_hi = np.abs(G - self.upper) <= ACTIVE_TOL * (1.0 + np.abs(_finite(self.upper)))
        near = np.where(at_lo | at_hi)[0]
        active = np.sort(near[_independent(dG[near, : self.n])])
        bound = np.where(at_lo[active], self.lower[active], self.upper[active])
        J = dG[active, : self.n]
        lam = np.linalg.lstsq(J.T, -grad.ravel(), rcond=None)[0] if active.size else active
        z = np.concatenate([x, lam, [V]])
        seed = np.zeros(z.size)
        seed[-1] = math.copysign(1.0, direction)
        point = self._correct(z, active, bound, seed, fixed_speed=True, iterations=START_NEWTON)
        if point is None:
            raise ArithmeticError("Newton's corrector did not converge at the minimizer")
        if np.max(np.abs(point.x - x)) > START_DRIFT:
            raise ArithmeticError("the KKT point lies away from the minimizer")
        return point

    def _correct(
        self, z, active, bound, tangent, fixed_speed=False, anchor=None, iterations=NEWTON_MAX
    ):
        """Newton from ``z`` on ``F = 0`` plus the pseudo-arclength row
        ``tangent · (z - anchor) = 0`` in ``(x, V)`` (or ``V`` fixed); the point with its
        new tangent, or None (no convergence)."""
        n = self.n
        z, anchor = z.copy(), z.copy() if anchor is None else anchor
        metric = _metric(n, z.size)
        row = np.zeros(z.size)
        if fixed_speed:
            row[-1] = 1.0
        else:
            row = tangent * metric
        for _ in range(iterations):
            F, J, G, f, H, dG = self.equations(z, active, bound)
            if not np.all(np.isfinite(F)) or not np.all(np.isfinite(J)):
                return None
            M = np.vstack([J, row])
            rhs = -np.concatenate([F, [row @ (z - anchor)]])
            try:
                dz = _scaled_solve(M, rhs)
            except np.linalg.LinAlgError:
                return None
            z = z + dz
            if np.max(np.abs(dz[:n])) <= NEWTON_TOL and abs(dz[-1]) <= NEWTON_TOL:
                F, J, G, f, H, dG = self.equations(z, active, bound)
                t = _tangent(J, tangent, metric)
                if t is None:
                    return None
                negative = _negative_eigenvalues(H, dG[active, :n])
                return KKTPoint(z[:n], float(z[-1]), active, bound, z[n:-1], t, negative, f, G)
        return None

    def follow(
        self,
        start: KKTPoint,
        span: float,
        speeds: tuple[float, float],
        max_steps: int = 400,
    ) -> Passage:
        """Follow the curve from ``start`` (a minimum) along its tangent: see
        :class:`Passage`. ``span``: how far beyond the start's speed (m/s, in the
        tangent's direction) a minimum counts as ``through``; ``speeds``: the range."""
        way = math.copysign(1.0, start.tangent[-1])
        point, ds, steps, events, folds = start, FIRST_STEP, 0, 0, []

        def passage(kind: str, resumed: KKTPoint | None = None) -> Passage:
            return Passage(kind, point, tuple(folds), resumed, events, steps)

        while steps < max_steps:
            steps += 1
            new = self._step(point, ds)
            if new is None:
                if ds <= MIN_STEP:
                    return passage("failed")
                ds = max(ds / 2, MIN_STEP)
                continue
            event = self._event(new)
            if event is not None:
                moved = self._through_event(point, new, ds, event)
                if moved is None or events >= MAX_EVENTS:
                    return passage("failed")
                point, events = moved, events + 1
                continue
            if new.tangent[-1] * point.tangent[-1] < 0:  # the speed turns
                folds.append(self._locate_fold(point, ds))
            point, ds = new, min(ds * 1.5, MAX_STEP)
            if folds and len(folds) % 2 == 0 and point.minimum:
                return passage("fold", point)  # turned twice: a minimum again
            if not speeds[0] <= point.V <= speeds[1]:
                return passage("range")
            if not folds and (point.V - start.V) * way >= span and point.minimum:
                exact = self._at_speed(point, start.V + way * span)
                if exact is None:
                    return passage("failed")
                point = exact
                return passage("through")
        return passage("fold" if folds else "failed")

    def _at_speed(self, point: KKTPoint, V: float) -> KKTPoint | None:
        """The curve's point at speed ``V`` near ``point`` (Newton at fixed speed from
        ``point``'s tangent line)."""
        t = point.tangent
        z = _z(point) + t * (V - point.V) / t[-1]
        return self._correct(z, point.active, point.bound, t, fixed_speed=True)

    def _step(self, point: KKTPoint, ds: float) -> KKTPoint | None:
        z = _z(point)
        predicted = z + ds * point.tangent
        new = self._correct(predicted, point.active, point.bound, point.tangent, anchor=predicted)
        if new is None or np.max(np.abs(_z(new)[: self.n] - predicted[: self.n])) > ds:
            return None  # no convergence, or far from the prediction: another curve
        return new

    def _event(self, point: KKTPoint) -> tuple[str, int] | None:
        """The first rule ``point`` breaks: ``("enters", row)`` (an inactive row beyond
        its bound) or ``("leaves", position in the active set)`` (a multiplier of the
        wrong sign), or None."""
        G = point.G
        outside = np.maximum(self.lower - G, G - self.upper)
        outside[point.active] = -np.inf
        row = int(np.argmax(outside))
        if outside[row] > ACTIVE_TOL * (1.0 + abs(G[row])):
            return ("enters", row)
        sign = _sign(point, self.lower, self.upper)
        wrong = -sign * point.lam
        floor = MULTIPLIER_TOL * (1.0 + np.max(np.abs(point.lam), initial=0.0))
        if wrong.size and np.max(wrong) > floor:
            return ("leaves", int(np.argmax(wrong)))
        return None

    def _through_event(self, point, new, ds, event) -> KKTPoint | None:
        """The point past an event between ``point`` and ``new`` (a step ``ds``), the
        active set changed there: located by the linear interpolation of the breaking
        quantity, and continued with the new set."""
        kind, which = event
        if kind == "enters":
            g0, g1 = float(point.G[which]), float(new.G[which])
            b = self.upper[which] if g1 > self.upper[which] else self.lower[which]
            share = (b - g0) / (g1 - g0) if g1 != g0 else 1.0
            active = np.append(point.active, which)
            bound = np.append(point.bound, b)
            lam = np.append(point.lam, 0.0)
        else:
            l0, l1 = point.lam[which], new.lam[which]
            share = l0 / (l0 - l1) if l0 != l1 else 1.0
            keep = np.arange(point.active.size) != which
            active, bound, lam = point.active[keep], point.bound[keep], point.lam[keep]
        share = min(max(share, 0.0), 1.0)
        z = np.concatenate([point.x, lam, [point.V]])
        t = np.concatenate([point.tangent[: self.n], np.zeros(lam.size), point.tangent[-1:]])
        at = z + share * ds * t
        return self._correct(at, active, bound, t, anchor=at)

    def _locate_fold(self, point: KKTPoint, ds: float) -> tuple[float, float]:
        """The speed bracket of the turning point within a step ``ds`` from ``point``:
        bisection of the step on the sign of the tangent's speed component."""
        way = math.copysign(1.0, point.tangent[-1])
        lo, hi, V_lo = 0.0, ds, point.V
        V_hi = V_lo
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            at = self._step(point, mid)
            if at is None:
                break
            if at.tangent[-1] * way > 0:
                lo, V_lo = mid, at.V
            else:
                hi, V_hi = mid, at.V
            if hi - lo <= 1e-3 * MIN_STEP and abs(V_hi - V_lo) <= FOLD_TOL:
                break
        # the turning point's speed lies beyond both bracketing speeds by O(step²)
        turn = max(V_lo, V_hi) if way > 0 else min(V_lo, V_hi)
        return (min(V_lo, V_hi, turn), max(V_lo, V_hi, turn))


def _finite(values: np.ndarray) -> np.ndarray:
    return np.where(np.isfinite(values), values, 0.0)


def _independent(J: np.ndarray) -> np.ndarray:
    """Indices of a largest set of rows of ``J`` with independent gradients (pivoted
    QR of ``Jᵀ`` on the rows scaled to unit norm)."""
    if J.shape[0] == 0:
        return np.empty(0, int)
    scaled = J / np.maximum(np.linalg.norm(J, axis=1, keepdims=True), 1e-300)
    _, R, order = scipy.linalg.qr(scaled.T, mode="economic", pivoting=True)
    diag = np.abs(np.diag(R))
    rank = int(np.sum(diag > RANK_TOL * max(diag[0], 1e-300)))
    return order[:rank]


def _z(point: KKTPoint) -> np.ndarray:
    return np.concatenate([point.x, point.lam, [point.V]])


def _metric(n: int, size: int) -> np.ndarray:
    """The arclength's weights on ``z``: 1 on ``x`` and ``V``, 0 on the multipliers."""
    w = np.zeros(size)
    w[:n], w[-1] = 1.0, 1.0
    return w


def _sign(point: KKTPoint, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """The sign a multiplier must have: CasADi's, negative at a lower bound, positive
    at an upper one, either for an equality row (0: it never leaves)."""
    rows = point.active
    sign = np.where(point.bound == lower[rows], -1.0, 1.0)
    return np.where(lower[rows] == upper[rows], 0.0, sign)


def _scaled_solve(M: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """``M⁻¹ rhs`` after equilibrating rows and columns (the multipliers and the
    rows' units span many orders of magnitude)."""
    r = 1.0 / np.maximum(np.max(np.abs(M), axis=1), 1e-300)
    A = M * r[:, None]
    c = 1.0 / np.maximum(np.max(np.abs(A), axis=0), 1e-300)
    return c * np.linalg.solve(A * c[None, :], r * rhs)


def _tangent(J: np.ndarray, previous: np.ndarray, metric: np.ndarray) -> np.ndarray | None:
    """The null vector of ``J`` oriented along ``previous``, unit in the metric."""
    M = np.vstack([J, previous * metric])
    rhs = np.zeros(M.shape[0])
    rhs[-1] = 1.0
    try:
        t = _scaled_solve(M, rhs)
    except np.linalg.LinAlgError:
        return None
    size = math.sqrt(float(np.sum(metric * t * t)))
    if not math.isfinite(size) or size == 0.0:
        return None
    return t / size


def _negative_eigenvalues(H: np.ndarray, J_active: np.ndarray) -> int:
    """Negative eigenvalues of the Hessian reduced to the active rows' null space."""
    n = H.shape[0]
    if J_active.shape[0]:
        _, s, vt = np.linalg.svd(J_active)
        rank = int(np.sum(s > 1e-10 * max(s[0], 1e-300)))
        Z = vt[rank:].T
    else:
        Z = np.eye(n)
    if Z.shape[1] == 0:
        return 0
    sym = Z.T @ (0.5 * (H + H.T)) @ Z
    eig = np.linalg.eigvalsh(sym)
    return int(np.sum(eig < -INERTIA_TOL * max(np.max(np.abs(eig)), 1e-300)))
