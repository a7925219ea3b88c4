"""Where the step is sampled, and the quadrature weights of the criterion there.

``grid.spacing`` chooses the instants ``s = t / T``:

- ``"even"`` (the paper's): ``s`` evenly spaced;
- ``"graded"``: ``s = (1 - cos πu) / 2`` for ``u`` evenly spaced, clustered toward
  both ends of the step, where the richer path families put their sharpest features
  (the last percent before the impact; docs/parametrization.md). The spacing at the
  ends is ``π² / (4 (N - 1))`` times the even one, in the middle ``π / 2`` times.

On graded instants the quadrature is the configured rule in ``u`` applied to
``f(s(u)) s'(u)``, an integrand as smooth as ``f``: the weights are the even ones
times ``s'(u) = (π / 2) sin πu`` (zero at the two ends). Grids nest in ``u`` as in
``s`` (the instants of 11 are instants of 51), so multipliers still carry from the
screening grid to the full one. Every grid the toolkit lays over a step for a problem
(its instants, the clearance sub-grid, the dense re-checks) comes from here, so a
denser grid is denser everywhere.
"""

from __future__ import annotations

import numpy as np

from armswing.config.sections import SPACINGS


def cosine_map(u: np.ndarray) -> np.ndarray:
    """``(1 - cos πu) / 2``: ``[0, 1]`` onto itself, symmetric about ``1/2``, with zero
    slope at both ends."""
    return (1.0 - np.cos(np.pi * np.asarray(u, dtype=float))) / 2.0


def _check(spacing: str) -> None:
    if spacing not in SPACINGS:
        raise ValueError(f"unknown grid spacing {spacing!r}; expected one of {SPACINGS}")


def _fractions(count: int) -> np.ndarray:
    """``u = k / (count - 1)``, each an exact fraction, so that grids nest in ``u``."""
    return np.arange(count) / (count - 1)


def instants(count: int, spacing: str = "even", end: float = 1.0) -> np.ndarray:
    """The ``count`` instants of a grid over ``[0, end]`` (normalized time ``t / T``
    by default; ``end = T`` for times), both ends included."""
    _check(spacing)
    if count < 2:
        raise ValueError(f"a grid needs at least 2 instants, got {count}")
    if spacing == "even":
        return np.linspace(0.0, end, count)
    s = cosine_map(_fractions(count))
    s[0], s[-1] = 0.0, 1.0
    return s * end


def quadrature_weights(count: int, rule: str) -> np.ndarray:
    """Weights on ``count`` evenly spaced instants over ``[0, 1]``.

    ``simpson`` is the composite Simpson rule (needs an odd number of instants),
    ``trapezoid`` the composite trapezoidal rule.
    """
    h = 1.0 / (count - 1)
    if rule == "simpson":
        if count % 2 == 0:
            raise ValueError("Simpson's rule needs an odd number of instants")
        w = np.ones(count)
        w[1:-1:2], w[2:-1:2] = 4.0, 2.0
        return w * h / 3.0
    if rule == "trapezoid":
        w = np.ones(count)
        w[[0, -1]] = 0.5
        return w * h
    raise ValueError(f"unknown quadrature {rule!r}; expected simpson or trapezoid")


def weights(count: int, rule: str, spacing: str = "even") -> np.ndarray:
    """Quadrature weights over ``[0, 1]`` on :func:`instants` ``(count, spacing)``.

    ``rule`` as :func:`quadrature_weights`; on an even ``count`` Simpson's rule is replaced
    by the trapezoidal one (a re-evaluation on another count of instants).
    """
    _check(spacing)
    rule = rule if (rule != "simpson" or count % 2) else "trapezoid"
    w = quadrature_weights(count, rule)
    if spacing == "graded":
        w = w * (np.pi / 2.0) * np.sin(np.pi * _fractions(count))
        w[[0, -1]] = 0.0
    return w
