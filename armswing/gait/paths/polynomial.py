"""Fourth-order joint paths fixed by five boundary values (paper's (8)).

With normalized time ``s = t / T`` each path is ``q(s) = Σₖ cₖ sᵏ`` (k = 0 … 4),
fixed by ``q(0)``, ``q̇(0)``, ``q(T/2)``, ``q(T)``, ``q̇(T)``. The coefficients are a
constant linear map of ``(q(0), T q̇(0), q(T/2), q(T), T q̇(T))``.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

#: rows: q(0), dq/ds(0), q(1/2), q(1), dq/ds(1) as functions of the coefficients
_CONDITIONS = np.array(
    [
        [1, 0, 0, 0, 0],
        [0, 1, 0, 0, 0],
        [1, 1 / 2, 1 / 4, 1 / 8, 1 / 16],
        [1, 1, 1, 1, 1],
        [0, 1, 2, 3, 4],
    ],
    dtype=float,
)
#: coefficients = BOUNDARY_TO_COEFFS @ (q0, T dq0, q_half, q1, T dq1)
BOUNDARY_TO_COEFFS = np.linalg.inv(_CONDITIONS)


def coefficients(q_start, dq_start, q_int, q_end, dq_end, period):
    """Coefficient matrix ``(n, 5)`` of the paths in ``s`` (numpy or CasADi inputs).

    Parameters
    ----------
    q_start, dq_start, q_int, q_end, dq_end
        ``(n,)`` boundary values (rad, rad/s).
    period : float or SX
        Step duration ``T`` (s).
    """
    cols = [q_start, period * dq_start, q_int, q_end, period * dq_end]
    coeffs = [sum(float(BOUNDARY_TO_COEFFS[k, j]) * cols[j] for j in range(5)) for k in range(5)]
    if isinstance(coeffs[0], ca.SX | ca.MX):
        return ca.horzcat(*coeffs)
    return np.column_stack(coeffs)


def basis(s: float) -> np.ndarray:
    """``(3, 5)``: rows give ``q``, ``dq/ds`` and ``d²q/ds²`` at ``s`` per coefficient."""
    k = np.arange(5)
    with np.errstate(divide="ignore", invalid="ignore"):
        p0 = s**k
        p1 = np.where(k >= 1, k * s ** np.maximum(k - 1, 0), 0.0)
        p2 = np.where(k >= 2, k * (k - 1) * s ** np.maximum(k - 2, 0), 0.0)
    return np.vstack([p0, p1, p2])


def evaluate(coeffs: np.ndarray, period: float, t: np.ndarray) -> tuple[np.ndarray, ...]:
    """Numeric ``q, q̇, q̈`` of shape ``(len(t), n)`` at times ``t`` (s)."""
    coeffs = np.asarray(coeffs, dtype=float)
    rows = [basis(si / period) for si in np.atleast_1d(t)]
    q = np.array([coeffs @ r[0] for r in rows])
    dq = np.array([coeffs @ r[1] for r in rows]) / period
    ddq = np.array([coeffs @ r[2] for r in rows]) / period**2
    return q, dq, ddq
