"""Instantaneous flat-foot impact and the relabelling of the legs (paper's (4)-(9)).

Extended coordinates ``X = [q0, q1 … qn, x_H, y_H]`` (``n + 3``). At impact the
swing foot lands flat with an impulse ``I2 = (I2x, I2y, I2m)`` at its ankle; the
old stance foot leaves the ground (``R_e1 = 0``). The post-impact velocity solves

    [ A_e   -J_e2ᵀ ] [Ẋ⁺]   [A_e Ẋ⁻]
    [ J_e2   0     ] [I2 ] = [  0   ]
"""

from __future__ import annotations

import casadi as ca
import numpy as np


def impact_solve(A_e: ca.SX, J_e2: ca.SX, dX_minus: ca.SX) -> tuple[ca.SX, ca.SX]:
    """Post-impact velocity ``Ẋ⁺`` and impulse ``I2`` from the paper's (7).

    Uses the Schur complement on the symmetric positive definite ``A_e``:
    ``I2 = -(J A⁻¹ Jᵀ)⁻¹ J Ẋ⁻`` and ``Ẋ⁺ = Ẋ⁻ + A⁻¹ Jᵀ I2``, which is the unique
    solution of the block system above.
    """
    Ainv_Jt = spd_solve(A_e, J_e2.T)
    I2 = -spd_solve(J_e2 @ Ainv_Jt, J_e2 @ dX_minus)
    dX_plus = dX_minus + Ainv_Jt @ I2
    return dX_plus, I2


def spd_solve(A: ca.SX, B: ca.SX) -> ca.SX:
    """``A⁻¹ B`` for a symmetric positive definite ``A``, by its LDLᵀ factorization
    written out (no pivoting is needed).

    CasADi's ``solve`` of a symbolic matrix writes out a QR factorization: for the
    impact map that made the expression 3.4 times longer, and its first and second
    derivatives (the NLP's Jacobian and Hessian) 4.4 times (docs/performance.md).
    """
    N = A.shape[0]
    L = [[ca.SX(0)] * N for _ in range(N)]
    D = [ca.SX(0)] * N
    for j in range(N):
        D[j] = A[j, j] - sum((L[j][k] ** 2 * D[k] for k in range(j)), ca.SX(0))
        for i in range(j + 1, N):
            inner = sum((L[i][k] * L[j][k] * D[k] for k in range(j)), ca.SX(0))
            L[i][j] = (A[i, j] - inner) / D[j]
    columns = []
    for c in range(B.shape[1]):
        y: list = []
        for i in range(N):  # L y = b
            y.append(B[i, c] - sum((L[i][k] * y[k] for k in range(i)), ca.SX(0)))
        x: list = [ca.SX(0)] * N
        for i in reversed(range(N)):  # D Lᵀ x = y
            x[i] = y[i] / D[i] - sum((L[k][i] * x[k] for k in range(i + 1, N)), ca.SX(0))
        columns.append(ca.vertcat(*x))
    return ca.horzcat(*columns)


def relabel_permutation(n: int) -> np.ndarray:
    """Indices into ``X[0:n+1] = (q0, q1 … qn)`` giving ``q_ini`` (docs/model.md, the paper's E).

    ``q_ini = (q5, q4, q3, q2, q1, q0, q8, q7)``; for ``n = 6`` the arm entries drop.
    """
    perm = [5, 4, 3, 2, 1, 0]
    if n == 8:
        perm += [8, 7]
    return np.array(perm, dtype=int)
