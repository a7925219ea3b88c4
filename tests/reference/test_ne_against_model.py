"""The main (CasADi/Lagrangian) model against the independent Newton–Euler reference.

Skipped until ``from armswing import Biped`` works.
"""

from __future__ import annotations

import numpy as np
import pytest

from armswing.model.parameters import BipedParameters

from .newton_euler import inverse_dynamics_ne

try:
    from armswing import Biped
except ImportError as exc:  # the main model is not written yet
    pytest.skip(f"armswing.Biped not importable: {exc}", allow_module_level=True)

N_STATES = 20
TOL = 1e-9
P = BipedParameters()


def _states(n: int) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    rng = np.random.default_rng(0)
    out = []
    for _ in range(N_STATES):
        q = rng.uniform(-0.6, 0.6, n)
        dq = rng.uniform(-2.0, 2.0, n)
        ddq = rng.uniform(-5.0, 5.0, n)
        out.append((q, dq, ddq))
    return out


def _flat(x) -> np.ndarray:
    return np.asarray(x, dtype=float).reshape(-1)


@pytest.fixture(scope="module", params=[8, 6], ids=["n8", "n6"])
def model_and_n(request):
    n = request.param
    return Biped(n=n), n


def test_inverse_dynamics(model_and_n):
    model, n = model_and_n
    for q, dq, ddq in _states(n):
        tau_ref, _ = inverse_dynamics_ne(P, n, q, dq, ddq)
        tau = _flat(model.inverse_dynamics(q, dq, ddq))
        assert tau.shape == (n,)
        np.testing.assert_allclose(tau, tau_ref, rtol=0, atol=TOL, err_msg=f"q={q}")


def test_ground_reaction(model_and_n):
    model, n = model_and_n
    for q, dq, ddq in _states(n):
        _, R1_ref = inverse_dynamics_ne(P, n, q, dq, ddq)
        R1 = _flat(model.ground_reaction(q, dq, ddq))
        assert R1.shape == (2,)
        np.testing.assert_allclose(R1, R1_ref, rtol=0, atol=TOL, err_msg=f"q={q}")


def test_zmp(model_and_n):
    model, n = model_and_n
    foot, g = P.foot, P.gravity
    for q, dq, ddq in _states(n):
        tau_ref, R1_ref = inverse_dynamics_ne(P, n, q, dq, ddq)
        numerator = tau_ref[0] + foot.com_x * foot.mass * g - foot.height * R1_ref[0]
        zmp_ref = numerator / R1_ref[1]
        zmp = float(_flat(model.zmp(q, dq, ddq))[0])
        # a 1e-9 error on Γ1 or R1 moves the ZMP by about 1e-9 (1 + |zmp|) / |R1y|
        tol = TOL * (1.0 + abs(zmp_ref)) * max(1.0, 1.0 / abs(R1_ref[1]))
        assert zmp == pytest.approx(zmp_ref, abs=tol), f"q={q}"
