"""Self-checks of the Newton–Euler reference alone (closed forms, finite differences)."""

from __future__ import annotations

import numpy as np
import pytest

from armswing.model.parameters import BipedParameters

from .newton_euler import (
    PARENT,
    body_states,
    com_position,
    inverse_dynamics_ne,
    joint_power,
    mechanical_energy,
    zmp_ne,
)

P = BipedParameters()
G = P.gravity
M = P.total_mass
FOOT, ARM = P.foot, P.arm
SEED = 1234


def _zeros(n: int) -> np.ndarray:
    return np.zeros(n)


def _path(n: int, rng: np.random.Generator):
    """A smooth trajectory q(t) = q0 + A sin(ω t + φ) and its exact derivatives."""
    q0 = rng.uniform(-0.6, 0.6, n)
    amp = rng.uniform(0.1, 0.5, n)
    omega = rng.uniform(1.0, 4.0, n)
    phase = rng.uniform(0.0, 2 * np.pi, n)

    def q(t):
        return q0 + amp * np.sin(omega * t + phase)

    def dq(t):
        return amp * omega * np.cos(omega * t + phase)

    def ddq(t):
        return -amp * omega**2 * np.sin(omega * t + phase)

    return q, dq, ddq


def _d1(f, t, h=1e-3):
    """Fourth-order central first derivative."""
    return (-f(t + 2 * h) + 8 * f(t + h) - 8 * f(t - h) + f(t - 2 * h)) / (12 * h)


def _d2(f, t, h=1e-3):
    """Fourth-order central second derivative."""
    return (-f(t + 2 * h) + 16 * f(t + h) - 30 * f(t) + 16 * f(t - h) - f(t - 2 * h)) / (12 * h**2)


def _subtree(j: int, n: int) -> list[int]:
    """Bodies distal to joint j (body j and everything hanging from it)."""
    out = [j]
    for b in range(1, n + 1):
        a = b
        while a != 0:
            a = PARENT[a]
            if a == j:
                out.append(b)
                break
    return out


# --------------------------------------------------------------------------- statics


@pytest.mark.parametrize("n", [6, 8])
def test_vertical_robot_at_rest(n):
    """Straight and vertical: only the feet's forward com offset loads the joints."""
    tau, R1 = inverse_dynamics_ne(P, n, _zeros(n), _zeros(n), _zeros(n))
    swing_foot = FOOT.mass * G * FOOT.com_x
    expected = np.full(n, swing_foot)
    if n == 8:
        expected[6:] = 0.0  # arms hang straight below the shoulders
    np.testing.assert_allclose(tau, expected, rtol=0, atol=1e-12)
    np.testing.assert_allclose(R1, [0.0, M * G], rtol=0, atol=1e-10)
    assert zmp_ne(P, n, _zeros(n), _zeros(n), _zeros(n)) == pytest.approx(
        2 * FOOT.mass * FOOT.com_x / M, abs=1e-14
    )


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_horizontal_arm_at_rest(sign):
    """Arm 1 horizontal (forward for sign=+1, backward for -1), everything else vertical."""
    q = np.zeros(8)
    q[6] = sign * np.pi / 2  # u(π/2) = (-1, 0): the hand S - L u(q7) is ahead of S
    tau, R1 = inverse_dynamics_ne(P, 8, q, _zeros(8), _zeros(8))
    arm = sign * ARM.mass * G * ARM.com  # weight of arm 1 at ±com_arm from the shoulder
    foot = FOOT.mass * G * FOOT.com_x  # weight of the swing foot ahead of its ankle
    expected = [arm + foot] * 3 + [foot] * 3 + [arm, 0.0]
    np.testing.assert_allclose(tau, expected, rtol=0, atol=1e-12)
    np.testing.assert_allclose(R1, [0.0, M * G], rtol=0, atol=1e-10)


def test_horizontal_trunk_at_rest():
    """Trunk pointing forward (q3 = -π/2), arms hanging from the shoulder, legs vertical."""
    q = np.zeros(8)
    q[2] = -np.pi / 2  # u(-π/2) = (1, 0)
    tau, _ = inverse_dynamics_ne(P, 8, q, _zeros(8), _zeros(8))
    foot = FOOT.mass * G * FOOT.com_x
    trunk = P.trunk.mass * G * P.trunk.com + 2 * ARM.mass * G * P.trunk.length
    expected = [trunk + foot] * 3 + [foot] * 3 + [0.0, 0.0]
    np.testing.assert_allclose(tau, expected, rtol=0, atol=1e-11)


@pytest.mark.parametrize("n", [6, 8])
def test_static_torque_is_gravity_moment_of_subtree(n):
    """At rest, Γj = g Σ_{b distal to j} m_b (x_b - x_joint j), for random poses."""
    rng = np.random.default_rng(SEED)
    for _ in range(10):
        q = rng.uniform(-1.5, 1.5, n)
        tau, _ = inverse_dynamics_ne(P, n, q, _zeros(n), _zeros(n))
        states = body_states(P, n, q, _zeros(n), _zeros(n))
        for j in range(1, n + 1):
            xj = states[j].joint[0]
            moment = sum(states[b].mass * (states[b].c[0] - xj) for b in _subtree(j, n))
            assert tau[j - 1] == pytest.approx(G * moment, abs=1e-10)


@pytest.mark.parametrize("n", [6, 8])
def test_rest_ground_reaction_is_weight_and_zmp_is_com(n):
    rng = np.random.default_rng(SEED)
    for _ in range(10):
        q = rng.uniform(-1.5, 1.5, n)
        _, R1 = inverse_dynamics_ne(P, n, q, _zeros(n), _zeros(n))
        np.testing.assert_allclose(R1, [0.0, M * G], rtol=0, atol=1e-10)
        # ankle at x = 0: at rest the ZMP is the vertical projection of the com
        assert zmp_ne(P, n, q, _zeros(n), _zeros(n)) == pytest.approx(
            com_position(P, n, q)[0], abs=1e-12
        )


def test_zero_gravity_rest_gives_zero_loads():
    p0 = BipedParameters.from_dict({"gravity": 0.0})
    q = np.random.default_rng(SEED).uniform(-1, 1, 8)
    tau, R1 = inverse_dynamics_ne(p0, 8, q, _zeros(8), _zeros(8))
    np.testing.assert_allclose(tau, 0.0, atol=1e-14)
    np.testing.assert_allclose(R1, 0.0, atol=1e-14)


# --------------------------------------------------------------------------- dynamics


def test_swing_foot_as_pendulum():
    """Only the swing foot moves, about its fixed ankle: Γ6 = (I + m d²) q̈6 + m g x_c."""
    d = np.array([FOOT.com_x, FOOT.com_y - FOOT.height])
    for phi, w, acc in [(0.0, 0.0, 3.0), (0.4, 2.0, -1.5), (-0.7, -3.0, 0.0)]:
        q, dq, ddq = _zeros(8), _zeros(8), _zeros(8)
        q[5], dq[5], ddq[5] = phi, w, acc
        tau, _ = inverse_dynamics_ne(P, 8, q, dq, ddq)
        c, s = np.cos(phi), np.sin(phi)
        x_c = c * d[0] - s * d[1]  # com abscissa relative to the ankle
        gamma6 = (FOOT.inertia + FOOT.mass * d @ d) * acc + FOOT.mass * G * x_c
        assert tau[5] == pytest.approx(gamma6, abs=1e-12)


@pytest.mark.parametrize("n", [6, 8])
def test_body_kinematics_match_finite_differences(n):
    rng = np.random.default_rng(SEED)
    for _ in range(5):
        q, dq, ddq = _path(n, rng)
        t = rng.uniform(0, 2)
        exact = body_states(P, n, q(t), dq(t), ddq(t))
        for b in range(n + 1):

            def pos(s, b=b, q=q):
                return body_states(P, n, q(s), _zeros(n), _zeros(n))[b].c

            np.testing.assert_allclose(exact[b].v, _d1(pos, t), rtol=0, atol=1e-9)
            np.testing.assert_allclose(exact[b].a, _d2(pos, t), rtol=0, atol=1e-7)


@pytest.mark.parametrize("n", [6, 8])
def test_ground_reaction_is_total_momentum_rate(n):
    """R1 = M (c̈ + g ŷ), c̈ by finite differences of the whole-robot com position."""
    rng = np.random.default_rng(SEED)
    for _ in range(10):
        q, dq, ddq = _path(n, rng)
        t = rng.uniform(0, 2)
        _, R1 = inverse_dynamics_ne(P, n, q(t), dq(t), ddq(t))
        acc = _d2(lambda s, q=q: com_position(P, n, q(s)), t)
        np.testing.assert_allclose(R1, M * (acc + np.array([0.0, G])), rtol=0, atol=1e-5)


@pytest.mark.parametrize("n", [6, 8])
def test_actuator_power_is_energy_rate(n):
    """Σ Γj (θ̇_child - θ̇_parent) = dE/dt (the ground does no work on the fixed foot)."""
    rng = np.random.default_rng(SEED)
    for _ in range(10):
        q, dq, ddq = _path(n, rng)
        t = rng.uniform(0, 2)
        tau, _ = inverse_dynamics_ne(P, n, q(t), dq(t), ddq(t))

        def energy(s, q=q, dq=dq):
            return np.array([mechanical_energy(P, n, q(s), dq(s))])

        rate = _d1(energy, t)[0]
        assert joint_power(n, dq(t), tau) == pytest.approx(rate, abs=1e-7)


def test_bound_arms_equal_seven_link_model():
    """Arms moving exactly with the trunk (q7 = q8 = q3) = the n = 6 model with bound_trunk."""
    rng = np.random.default_rng(SEED)
    for _ in range(10):
        q6, dq6, ddq6 = (rng.uniform(-1, 1, 6) * s for s in (0.6, 2.0, 5.0))
        q8, dq8, ddq8 = (np.concatenate((x, [x[2], x[2]])) for x in (q6, dq6, ddq6))
        tau6, R6 = inverse_dynamics_ne(P, 6, q6, dq6, ddq6)
        tau8, R8 = inverse_dynamics_ne(P, 8, q8, dq8, ddq8)
        np.testing.assert_allclose(tau8[:6], tau6, rtol=0, atol=1e-10)
        np.testing.assert_allclose(R8, R6, rtol=0, atol=1e-10)


def test_rejects_bad_input():
    with pytest.raises(ValueError, match="n must be"):
        inverse_dynamics_ne(P, 7, _zeros(7), _zeros(7), _zeros(7))
    with pytest.raises(ValueError, match="expected 8"):
        inverse_dynamics_ne(P, 8, _zeros(6), _zeros(8), _zeros(8))


@pytest.mark.parametrize("n", [6, 8])
def test_body_table_matches_parameters(n):
    """Mass and inertia of each body, as listed in the parameters (bound trunk for n = 6)."""
    trunk = P.trunk if n == 8 else P.bound_trunk()
    expected = [FOOT, P.tibia, P.femur, trunk, P.femur, P.tibia, FOOT] + [ARM] * (n - 6)
    states = body_states(P, n, _zeros(n), _zeros(n), _zeros(n))
    assert sorted(states) == list(range(n + 1))
    for b, part in enumerate(expected):
        assert (states[b].mass, states[b].inertia) == (part.mass, part.inertia)
