"""The criterion joint by joint: each joint's share of ``(1/d) ∫ ΓᵀΓ dt``.

The shares use the optimizer's own quadrature on the stored instants
(``grid.quadrature``; the trapezoidal rule on an even number of instants, as
:meth:`GaitProblem.evaluate` does), so they sum to the stored criterion.
"""

from __future__ import annotations

import numpy as np

from armswing.gait.paths.instants import weights
from armswing.gait.results.result import GaitResult


def joint_shares(
    tau: np.ndarray, period: float, step: float, rule: str, spacing: str = "even"
) -> np.ndarray:
    """``(1/d) ∫₀ᵀ Γᵢ² dt`` for each joint ``i`` (N²·m·s).

    Parameters
    ----------
    tau : (N, n) array
        Joint torques at the ``N`` instants of a grid from 0 to ``T`` (N·m), spaced
        by ``spacing`` (``grid.spacing``, :mod:`armswing.gait.paths.instants`).
    period, step : float
        ``T`` (s) and ``d`` (m).
    rule : str
        ``"simpson"`` or ``"trapezoid"``; Simpson's rule on an even ``N`` falls back
        to the trapezoidal rule.
    """
    tau = np.asarray(tau, dtype=float)
    w = weights(tau.shape[0], rule, spacing)
    return (w @ tau**2) * float(period) / float(step)


def criterion_shares(result: GaitResult) -> np.ndarray:
    """Each joint's share of ``result``'s criterion, from its stored trajectory.

    Raises
    ------
    ValueError
        When the result has no trajectory.
    """
    tau = result.sample("tau")
    if tau.shape[0] < 2:
        raise ValueError("the result has no trajectory (trajectory.csv missing or empty)")
    grid = (result.config or {}).get("grid") or {}
    if not isinstance(grid, dict):
        grid = {}
    rule, spacing = grid.get("quadrature", "simpson"), grid.get("spacing", "even")
    return joint_shares(tau, result.period, result.step_length, str(rule), str(spacing))
