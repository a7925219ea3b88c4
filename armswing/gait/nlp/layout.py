"""The decision vector: its order is written down here, once, and unpacked here only.

For ``n`` coordinates the vector has ``3 n - 2`` entries (22 for n = 8, 16 for n = 6):

======  ==========================  =====================================================
index   name                        meaning
======  ==========================  =====================================================
0       ``d``                       step length (m); the period is ``T = d / V``
1, 2    ``hip``                     hip position just before impact, relative to the
                                    stance ankle (m)
3       ``trunk``                   trunk angle ``q3⁻`` (rad)
4, 5    ``arms`` (n = 8 only)       arm angles ``q7⁻, q8⁻`` (rad)
next n  ``dq_minus``                joint velocities just before impact ``q̇⁻`` (rad/s)
next n  ``q_int``                   configuration at mid-step ``q(T/2)`` (rad)
n E     ``extra`` (E > 0 only)      the path family's corrections, joint by joint:
                                    joint 1's ``E`` coefficients, then joint 2's … (rad)
======  ==========================  =====================================================

``E`` is the number of correction coefficients per joint of the path family
(:mod:`armswing.gait.paths.families`): 0 for the paper's quartic, so its vectors (and every
result file written before path families existed) keep their ``3 n - 2`` entries.

The legs' angles just before impact follow from ``d`` and ``hip`` by inverse
geometry (both feet flat, knees forward).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np


@dataclass(frozen=True)
class DecisionParts:
    """Named views of one decision vector (numpy arrays or CasADi expressions)."""

    d: Any
    hip: Any
    trunk: Any
    arms: Any
    dq_minus: Any
    q_int: Any
    extra: Any = None
    """``n E`` correction coefficients, joint by joint (empty for E = 0)."""


@dataclass(frozen=True)
class DecisionLayout:
    """Order of the decision vector for ``n`` coordinates and ``extra`` path
    corrections per joint."""

    n: int
    extra: int = 0

    @property
    def size(self) -> int:
        """``3 n - 2 + n E``."""
        return 3 * self.n - 2 + self.n * self.extra

    @property
    def n_pose(self) -> int:
        """Entries before the velocities: d, hip (2), trunk and the arms."""
        return 4 + (self.n - 6)

    def names(self) -> list[str]:
        """One readable label per entry, in order."""
        labels = ["d", "hip_x", "hip_y", "q3_minus"]
        labels += ["q7_minus", "q8_minus"] if self.n == 8 else []
        labels += [f"dq{i}_minus" for i in range(1, self.n + 1)]
        labels += [f"q{i}_int" for i in range(1, self.n + 1)]
        labels += [f"a{i}_{j}" for i in range(1, self.n + 1) for j in range(1, self.extra + 1)]
        return labels

    def unpack(self, x: Any) -> DecisionParts:
        """Split ``x`` into its named parts (the only place that slices it)."""
        n, k = self.n, self.n_pose
        return DecisionParts(
            d=x[0],
            hip=x[1:3],
            trunk=x[3],
            arms=x[4:k],
            dq_minus=x[k : k + n],
            q_int=x[k + n : k + 2 * n],
            extra=x[k + 2 * n : k + 2 * n + n * self.extra],
        )

    def extra_matrix(self, x: Any) -> Any:
        """The corrections of ``x`` as an ``(n, E)`` matrix (numpy or CasADi)."""
        a = self.unpack(x).extra
        if isinstance(a, ca.SX | ca.MX):
            return ca.reshape(a, self.extra, self.n).T
        return np.asarray(a, dtype=float).reshape(self.n, self.extra)

    def with_extra(self, x: Any, extra: int, values: Any = None) -> np.ndarray:
        """``x`` (numeric, this layout) laid out for ``extra`` corrections per joint,
        the corrections set to ``values`` (``(n, extra)``; zeros by default)."""
        base = np.asarray(x, dtype=float)[: 3 * self.n - 2]
        a = np.zeros((self.n, extra)) if values is None else np.asarray(values, dtype=float)
        return np.concatenate([base, a.reshape(-1)])
