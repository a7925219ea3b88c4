"""Physics and maths of the biped model (``armswing.Biped``), for both models.

One base class holds every check; ``TestBiped8`` (9 links, arms) and ``TestBiped6``
(7 links, arms bound to the trunk) run it, in the style of Crocoddyl's unit tests.
Each Biped is built once per module; every random draw has a fixed seed.

Conventions restated (they are the model's): x forward, y up, gravity along -y;
absolute angles, counter-clockwise; a link at angle θ has the unit vector
u(θ) = (-sin θ, cos θ) pointing towards the trunk; the stance ankle is at (0, h_p).
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from armswing import Biped, BipedParameters

P = BipedParameters()
G = P.gravity


# ----------------------------------------------------------------------------- helpers
@pytest.fixture(scope="module")
def bipeds() -> dict[int, Biped]:
    """Each model built once for the whole module."""
    return {8: Biped(n=8), 6: Biped(n=6)}


def _rot(phi: float) -> np.ndarray:
    c, s = np.cos(phi), np.sin(phi)
    return np.array([[c, -s], [s, c]])


_J90 = np.array([[0.0, -1.0], [1.0, 0.0]])  # rotation by +90°


def _chain(terms, th, dth, ddth):
    """Position, velocity, acceleration of ``Σ R(θ_k) r_k`` (exact, planar)."""
    p, v, a = np.zeros(2), np.zeros(2), np.zeros(2)
    for k, r in terms:
        if k is None:  # a constant offset
            p = p + r
            continue
        Rr = _rot(th[k]) @ r
        RJr = _rot(th[k]) @ (_J90 @ r)
        p = p + Rr
        v = v + RJr * dth[k]
        a = a + RJr * ddth[k] - Rr * dth[k] ** 2
    return p, v, a


def _bodies_by_hand(n: int, q, dq, ddq):
    """Every body's (mass, inertia, c, v, a, θ, ω, α), written from the conventions.

    Body angles: 0 stance foot (fixed, angle 0), 1 … n as the coordinates. A length
    ``L`` along link k is the body-fixed vector (0, L) rotated by θ_k (= L u(θ_k)).
    Centres of mass (Assumption A1): from the knee for a tibia, the hip for a femur
    and the trunk, the shoulder for an arm; foot centre at (s_px, s_py - h_p) from its
    ankle in the foot frame.
    """
    f, tib, fem, arm = P.foot, P.tibia, P.femur, P.arm
    trunk = P.trunk if n == 8 else P.bound_trunk()
    th = np.r_[0.0, q]
    dth = np.r_[0.0, dq]
    ddth = np.r_[0.0, ddq]

    def along(k, length):
        return [(k, np.array([0.0, length]))]

    A1 = [(None, np.array([0.0, f.height]))]
    K1 = A1 + along(1, tib.length)
    H = K1 + along(2, fem.length)
    S = H + along(3, trunk.length)
    K2 = H + along(4, -fem.length)
    A2 = K2 + along(5, -tib.length)
    foot_c = np.array([f.com_x, f.com_y - f.height])
    spec = [
        (f.mass, f.inertia, [*A1, (0, foot_c)], 0),
        (tib.mass, tib.inertia, K1 + along(1, -tib.com), 1),
        (fem.mass, fem.inertia, H + along(2, -fem.com), 2),
        (trunk.mass, trunk.inertia, H + along(3, trunk.com), 3),
        (fem.mass, fem.inertia, H + along(4, -fem.com), 4),
        (tib.mass, tib.inertia, K2 + along(5, -tib.com), 5),
        (f.mass, f.inertia, [*A2, (6, foot_c)], 6),
    ]
    if n == 8:
        spec += [(arm.mass, arm.inertia, S + along(j, -arm.com), j) for j in (7, 8)]
    out = []
    for m, inertia, terms, k in spec:
        c, v, a = _chain(terms, th, dth, ddth)
        out.append((m, inertia, c, v, a, th[k], dth[k], ddth[k]))
    return out


def _fd_jacobian(fun, args, k, h=1e-6):
    """Central finite-difference Jacobian of ``fun(*args)`` with respect to ``args[k]``."""
    args = [np.atleast_1d(np.asarray(a, dtype=float)).ravel() for a in args]
    x = args[k]
    cols = []
    for i in range(x.size):
        xp, xm = x.copy(), x.copy()
        xp[i] += h
        xm[i] -= h
        fp = fun(*[xp if j == k else a for j, a in enumerate(args)])
        fm = fun(*[xm if j == k else a for j, a in enumerate(args)])
        cols.append((np.ravel(fp) - np.ravel(fm)) / (2 * h))
    return np.column_stack(cols)


def _casadi_jacobian(f: ca.Function, k: int, out: int = 0) -> ca.Function:
    """Symbolic Jacobian of output ``out`` of ``f`` with respect to input ``k``."""
    syms = [ca.SX.sym(f.name_in(i), *f.size_in(i)) for i in range(f.n_in())]
    res = f(*syms)
    res = list(res) if isinstance(res, tuple | list) else [res]
    return ca.Function(f"jac_{f.name()}_{k}_{out}", syms, [ca.jacobian(res[out], syms[k])])


def _numeric(f: ca.Function, out: int = 0):
    """``f`` as a numpy function returning output ``out``."""

    def call(*args):
        res = f(*args)
        res = list(res) if isinstance(res, tuple | list) else [res]
        return np.array(res[out], dtype=float)

    return call


def _assert_jacobian(f: ca.Function, args, k: int, out: int = 0) -> None:
    J = np.array(_casadi_jacobian(f, k, out)(*args), dtype=float)
    J_fd = _fd_jacobian(_numeric(f, out), args, k)
    assert J.shape == J_fd.shape
    scale = max(1.0, float(np.max(np.abs(J))))
    np.testing.assert_allclose(
        J, J_fd, rtol=1e-5, atol=1e-5 * scale, err_msg=f"{f.name()}: input {k}, output {out}"
    )


# ------------------------------------------------------------------------- the tests
class BipedModelTestBase:
    """Every check of one model; subclasses set ``N``."""

    N: int = 0

    @pytest.fixture
    def b(self, bipeds) -> Biped:
        return bipeds[self.N]

    def _arms(self, rng) -> np.ndarray:
        return rng.uniform(-0.5, 0.5, self.N - 6)

    def _pre_impact(self, b: Biped, rng):
        """A random flat-foot pre-impact configuration and its parameters.

        The hip is kept 2 cm inside both legs' reach, away from the straight knee
        where the inverse geometry is singular.
        """
        reach = P.tibia.length + P.femur.length - 0.02
        for _ in range(1000):
            d = rng.uniform(0.3, 0.6)
            hip = np.array([d / 2 + rng.uniform(-0.04, 0.04), rng.uniform(0.6, 0.72)])
            if max(np.hypot(*hip), np.hypot(hip[0] - d, hip[1])) < reach:
                break
        else:  # pragma: no cover
            raise AssertionError("no reachable hip drawn")
        trunk = rng.uniform(-0.2, 0.2)
        arms = self._arms(rng)
        return b.inverse_geometry(d, hip, trunk, arms), d, hip, trunk, arms

    # -- basic facts -------------------------------------------------------------------
    def test_sizes_and_total_mass(self, b):
        assert b.n == self.N
        assert b.B.shape == (self.N, self.N)
        assert b.total_mass == pytest.approx(45.052, abs=1e-9)
        X, dX = b.extended_state(np.zeros(self.N), np.zeros(self.N))
        assert X.shape == dX.shape == (self.N + 3,)

    # -- 1. energy ---------------------------------------------------------------------
    def test_energy_conserved_without_torques(self, b):
        n = self.N
        rng = np.random.default_rng(1)
        zero = np.zeros(n)

        def rhs(_t, x):
            return np.concatenate([x[n:], b.forward_dynamics(x[:n], x[n:], zero)])

        for _ in range(3):
            x0 = np.r_[rng.uniform(-0.5, 0.5, n), rng.uniform(-1.0, 1.0, n)]
            sol = solve_ivp(
                rhs, (0.0, 1.0), x0, method="DOP853", rtol=1e-11, atol=1e-11,
                t_eval=np.linspace(0.0, 1.0, 41),
            )  # fmt: skip
            assert sol.success, sol.message
            energies = np.array([b.energy(x[:n], x[n:]) for x in sol.y.T])
            total = energies.sum(axis=1)
            # the motion is not trivial: kinetic energy is exchanged with potential
            assert np.ptp(energies[:, 0]) > 10.0
            assert np.ptp(total) <= 1e-6 * abs(total[0])

    def test_energy_is_sum_over_bodies(self, b):
        """Kinetic and potential energy against a body-by-body sum."""
        rng = np.random.default_rng(11)
        n = self.N
        for _ in range(5):
            q, dq = rng.uniform(-0.6, 0.6, n), rng.uniform(-2.0, 2.0, n)
            kin, pot = b.energy(q, dq)
            bodies = _bodies_by_hand(n, q, dq, np.zeros(n))
            T_ref = sum(0.5 * m * v @ v + 0.5 * i * w**2 for m, i, _, v, _, _, w, _ in bodies)
            V_ref = sum(m * G * c[1] for m, _, c, *_ in bodies)
            assert kin == pytest.approx(T_ref, rel=1e-12)
            assert pot == pytest.approx(V_ref, rel=1e-12)
            assert kin == pytest.approx(0.5 * dq @ b.mass_matrix(q) @ dq, rel=1e-12)

    # -- 2. power ----------------------------------------------------------------------
    def test_power_equals_energy_rate(self, b):
        rng = np.random.default_rng(2)
        n, h = self.N, 1e-5
        for _ in range(5):
            q = rng.uniform(-0.5, 0.5, n)
            dq = rng.uniform(-1.5, 1.5, n)
            ddq = rng.uniform(-3.0, 3.0, n)
            tau = b.inverse_dynamics(q, dq, ddq)
            power = tau @ b.relative_rates(dq)

            def E(t, q=q, dq=dq, ddq=ddq):
                return sum(b.energy(q + t * dq + 0.5 * t**2 * ddq, dq + t * ddq))

            dEdt = (E(h) - E(-h)) / (2 * h)
            assert abs(power) > 1.0
            assert power == pytest.approx(dEdt, rel=1e-5, abs=1e-6)

    # -- 3. dynamics -------------------------------------------------------------------
    def test_forward_inverse_dynamics_are_inverse(self, b):
        rng = np.random.default_rng(3)
        n = self.N
        for _ in range(10):
            q, dq = rng.uniform(-0.8, 0.8, n), rng.uniform(-2.0, 2.0, n)
            ddq = rng.uniform(-5.0, 5.0, n)
            tau = b.inverse_dynamics(q, dq, ddq)
            np.testing.assert_allclose(b.forward_dynamics(q, dq, tau), ddq, atol=1e-9, rtol=0)
            tau = rng.uniform(-50.0, 50.0, n)
            ddq = b.forward_dynamics(q, dq, tau)
            np.testing.assert_allclose(b.inverse_dynamics(q, dq, ddq), tau, atol=1e-9, rtol=0)
            # and the equation of motion itself: A q̈ + C q̇ + G = B Γ
            lhs = b.mass_matrix(q) @ ddq + b.bias(q, dq) + b.gravity_vector(q)
            np.testing.assert_allclose(lhs, b.B @ tau, atol=1e-9, rtol=0)

    def test_mass_matrix_symmetric_positive_definite(self, b):
        rng = np.random.default_rng(4)
        for _ in range(10):
            M = b.mass_matrix(rng.uniform(-np.pi, np.pi, self.N))
            np.testing.assert_allclose(M, M.T, atol=1e-13, rtol=0)
            assert np.linalg.eigvalsh(M).min() > 1e-4

    def test_bias_quadratic_and_gravity(self, b):
        """C(q, q̇) q̇ is quadratic in q̇; G is the gradient of the potential energy."""
        rng = np.random.default_rng(5)
        n = self.N
        q, dq = rng.uniform(-0.6, 0.6, n), rng.uniform(-2.0, 2.0, n)
        np.testing.assert_allclose(b.bias(q, 3.0 * dq), 9.0 * b.bias(q, dq), rtol=1e-10)
        np.testing.assert_allclose(b.bias(q, np.zeros(n)), 0.0, atol=1e-14)
        V = _fd_jacobian(lambda x: b.energy(x, np.zeros(n))[1], [q], 0).ravel()
        np.testing.assert_allclose(b.gravity_vector(q), V, rtol=1e-6, atol=1e-6)

    def test_actuation_matrix(self, b):
        """B[i, j] = ∂(relative angle j)/∂q_i; child − parent, stance foot at rest."""
        n = self.N
        parent = {1: 0, 2: 1, 3: 2, 4: 3, 5: 4, 6: 5, 7: 3, 8: 3}
        expected = np.zeros((n, n))
        for j in range(1, n + 1):
            expected[j - 1, j - 1] = 1.0
            if parent[j] > 0:
                expected[parent[j] - 1, j - 1] = -1.0
        np.testing.assert_array_equal(b.B, expected)
        assert b.B[0, 0] == 1.0 and b.B[0, 1] == -1.0  # joints 1, 2 on q1
        assert b.B[2, 2] == 1.0 and b.B[2, 3] == -1.0  # stance hip, swing hip on q3
        if n == 8:
            assert b.B[2, 6] == -1.0 and b.B[2, 7] == -1.0  # shoulders react on the trunk
            assert b.B[6, 6] == 1.0 and b.B[7, 7] == 1.0
        dq = np.random.default_rng(6).uniform(-1, 1, n)
        np.testing.assert_allclose(b.relative_rates(dq), expected.T @ dq, atol=1e-15)
        np.testing.assert_allclose(b.B_inv @ b.B, np.eye(n), atol=1e-14)

    # -- 4. impact ---------------------------------------------------------------------
    def test_impact(self, b):
        rng = np.random.default_rng(7)
        n, f = self.N, P.foot
        for _ in range(6):
            q, d, _, _, _ = self._pre_impact(b, rng)
            dq = rng.uniform(-1.0, 1.0, n)
            X, dXm = b.extended_state(q, dq)
            dXp, I2 = b.impact(q, dq)
            A = b.extended_mass_matrix(X)
            J = b.contact_jacobian(X)
            scale = max(1.0, np.abs(A @ dXm).max())
            # paper's (5) and (6)
            np.testing.assert_allclose(A @ (dXp - dXm), J.T @ I2, atol=1e-9 * scale, rtol=0)
            np.testing.assert_allclose(J @ dXp, 0.0, atol=1e-9)
            # the impact does something
            assert np.abs(dXp - dXm).max() > 1e-3
            # kinetic energy lost, and exactly ½ ΔẊᵀ A_e ΔẊ (Carnot)
            Tm, Vm = b.extended_energy(X, dXm)
            Tp, Vp = b.extended_energy(X, dXp)
            assert Tp <= Tm
            delta = dXp - dXm
            assert Tm - Tp == pytest.approx(0.5 * delta @ A @ delta, rel=1e-8, abs=1e-10)
            # extended model agrees with the single-support one before impact
            T1, V1 = b.energy(q, dq)
            assert Tm == pytest.approx(T1, rel=1e-12) and Vm == pytest.approx(V1, rel=1e-12)
            assert Vp == Vm
            # Ẋ⁻: stance foot at rest, the rates, hip velocity by finite differences
            assert dXm[0] == 0.0 and X[0] == 0.0
            np.testing.assert_array_equal(X[1 : n + 1], q)
            np.testing.assert_array_equal(dXm[1 : n + 1], dq)
            pos = b.positions(q)
            np.testing.assert_allclose(X[n + 1 :], pos["H"], atol=1e-14)
            h = 1e-6
            v_hip = (b.positions(q + h * dq)["H"] - b.positions(q - h * dq)["H"]) / (2 * h)
            np.testing.assert_allclose(dXm[n + 1 :], v_hip, atol=1e-8)
            # the old stance foot is at rest before impact (heel and toe)
            np.testing.assert_allclose(b.takeoff_velocities(X, dXm), 0.0, atol=1e-12)
            # J_e2 by hand: A2 = H − L_fem u(q4) − L_tib u(q5), and the foot angle q6
            du = lambda t: np.array([-np.cos(t), -np.sin(t)])  # noqa: E731
            J_ref = np.zeros((3, n + 3))
            J_ref[:2, n + 1 :] = np.eye(2)
            J_ref[:2, 4] = -P.femur.length * du(q[3])
            J_ref[:2, 5] = -P.tibia.length * du(q[4])
            J_ref[2, 6] = 1.0
            np.testing.assert_allclose(J, J_ref, atol=1e-14)
            assert I2.shape == (3,)
            # the landing point is where inverse geometry put it
            np.testing.assert_allclose(pos["A2"], [d, f.height], atol=1e-12)

    # -- 5. ZMP ------------------------------------------------------------------------
    def test_zmp_from_moment_balance(self, b):
        """ZMP from the whole-body angular momentum about the origin, no model torques.

        dL_O/dt = M_O − Σ m_i g x_i, with L_O = Σ m_i (x ẏ − y ẋ) + I θ̇; the ground's
        moment about O is M_O = x_zmp R1y (the ground point of zero moment), and
        R1 = Σ m_i a_i + m g ŷ.
        """
        rng = np.random.default_rng(8)
        n = self.N
        for _ in range(10):
            q = rng.uniform(-0.4, 0.4, n)
            dq, ddq = rng.uniform(-1.0, 1.0, n), rng.uniform(-2.0, 2.0, n)
            bodies = _bodies_by_hand(n, q, dq, ddq)
            dL = sum(m * (c[0] * a[1] - c[1] * a[0]) + i * al for m, i, c, _, a, _, _, al in bodies)
            grav = sum(m * G * c[0] for m, _, c, *_ in bodies)
            M_O = dL + grav
            R1 = (
                sum(m * a for m, _, _, _, a, *_ in bodies)
                + sum(m for m, *_ in bodies) * np.r_[0, G]
            )
            np.testing.assert_allclose(b.ground_reaction(q, dq, ddq), R1, rtol=1e-10)
            assert R1[1] > 100.0
            zmp_ref = M_O / R1[1]  # from the stance ankle, which is at x = 0
            assert b.zmp(q, dq, ddq) == pytest.approx(zmp_ref, abs=1e-6)
            # and the centre of mass
            mass = sum(m for m, *_ in bodies)
            com = sum(m * c for m, _, c, *_ in bodies) / mass
            np.testing.assert_allclose(b.com(q), com, atol=1e-13)
            vcom = sum(m * v for m, _, _, v, *_ in bodies) / mass
            np.testing.assert_allclose(b.com_velocity(q, dq), vcom, atol=1e-12)

    def test_zmp_at_rest_is_com_projection(self, b):
        """At rest the ZMP is under the centre of mass."""
        q = np.random.default_rng(9).uniform(-0.3, 0.3, self.N)
        zero = np.zeros(self.N)
        assert b.zmp(q, zero, zero) == pytest.approx(b.com(q)[0], abs=1e-12)
        np.testing.assert_allclose(
            b.ground_reaction(q, zero, zero), [0.0, 45.052 * G], rtol=1e-12, atol=1e-10
        )

    # -- 6. Jacobians ------------------------------------------------------------------
    def test_jacobians_dynamics(self, b):
        rng = np.random.default_rng(10)
        n = self.N
        q, dq, ddq = rng.uniform(-0.5, 0.5, n), rng.uniform(-1, 1, n), rng.uniform(-2, 2, n)
        tau = rng.uniform(-30.0, 30.0, n)
        for k in range(3):
            _assert_jacobian(b.functions["inverse_dynamics"], [q, dq, ddq], k)
            _assert_jacobian(b.functions["forward_dynamics"], [q, dq, tau], k)
        _assert_jacobian(b.functions["zmp"], [q, dq, ddq], 0)
        _assert_jacobian(b.functions["ground_reaction"], [q, dq, ddq], 1)

    def test_jacobians_impact_geometry(self, b):
        rng = np.random.default_rng(12)
        n = self.N
        q, d, hip, trunk, arms = self._pre_impact(b, rng)
        dq = rng.uniform(-1.0, 1.0, n)
        for k in range(2):
            for out in range(2):
                _assert_jacobian(b.functions["impact"], [q, dq], k, out)
        X, _ = b.extended_state(q, dq)
        dXp, _ = b.impact(q, dq)
        for k in range(2):
            _assert_jacobian(b.functions["takeoff_velocities"], [X, dXp], k)
        ig = b.functions["inverse_geometry"]
        for k in range(4 if n == 8 else 3):
            _assert_jacobian(ig, [d, hip, trunk, arms], k)

    # -- 7. inverse geometry -----------------------------------------------------------
    def test_inverse_geometry_round_trip(self, b):
        rng = np.random.default_rng(13)
        hp = P.foot.height
        for _ in range(10):
            q, d, hip, trunk, arms = self._pre_impact(b, rng)
            pos = b.positions(q)
            np.testing.assert_allclose(pos["A2"], [d, hp], atol=1e-12)
            np.testing.assert_allclose(pos["A1"], [0.0, hp], atol=1e-15)
            np.testing.assert_allclose(pos["H"], [hip[0], hp + hip[1]], atol=1e-12)
            for point in ("heel1", "toe1", "heel2", "toe2"):
                assert pos[point][1] == pytest.approx(0.0, abs=1e-12), point
            assert pos["toe2"][0] - pos["heel2"][0] == pytest.approx(P.foot.length, abs=1e-12)
            assert q[2] == trunk and q[5] == 0.0
            np.testing.assert_array_equal(q[6:], arms)
            angles = b.anatomical_angles(q)
            assert angles["knee1"] > 0 and angles["knee2"] > 0
            # knees forward: each knee lies ahead of its ankle–hip line
            for knee, ankle in (("K1", "A1"), ("K2", "A2")):
                line, to_knee = pos["H"] - pos[ankle], pos[knee] - pos[ankle]
                assert line[0] * to_knee[1] - line[1] * to_knee[0] < 0, knee

    def test_inverse_geometry_out_of_reach(self, b):
        arms = np.zeros(self.N - 6)
        with pytest.raises(ValueError, match="out of reach of the stance leg"):
            b.inverse_geometry(0.5, [0.25, 0.9], 0.0, arms)
        with pytest.raises(ValueError, match="out of reach of the swing leg"):
            b.inverse_geometry(1.2, [0.1, 0.7], 0.0, arms)
        with pytest.raises(ValueError, match="arms"):
            b.inverse_geometry(0.5, [0.25, 0.7], 0.0, np.zeros(self.N - 5))

    # -- 8. relabelling ----------------------------------------------------------------
    def test_relabel(self, b):
        rng = np.random.default_rng(14)
        n = self.N
        full_E = [6, 5, 4, 3, 2, 1, 0] + ([8, 7] if n == 8 else [])  # on (q0 … qn)
        assert sorted(full_E) == list(range(n + 1))
        np.testing.assert_array_equal(np.array(full_E)[full_E], np.arange(n + 1))
        swap = {"A1": "A2", "A2": "A1", "K1": "K2", "K2": "K1", "H": "H", "S": "S"}
        swap |= {"heel1": "heel2", "heel2": "heel1", "toe1": "toe2", "toe2": "toe1"}
        if n == 8:
            swap |= {"P7": "P8", "P8": "P7"}
        for _ in range(5):
            q, d, _, _, _ = self._pre_impact(b, rng)
            dq = rng.uniform(-1.0, 1.0, n)
            dXp, _ = b.impact(q, dq)
            q_ini, dq_ini = b.relabel(q, dXp)
            expected = np.r_[q[4], q[3], q[2], q[1], q[0], 0.0]
            if n == 8:
                expected = np.r_[expected, q[7], q[6]]
            np.testing.assert_array_equal(q_ini, expected)
            assert q_ini[5] == 0.0
            np.testing.assert_array_equal(dq_ini, np.array(dXp)[full_E[1:]])
            # twice is the identity (the old swing foot was flat: q6 = 0)
            dX_pad = np.r_[dXp[6], dq_ini, dXp[n + 1 :]]
            q_back, dq_back = b.relabel(q_ini, dX_pad)
            np.testing.assert_array_equal(q_back, q)
            np.testing.assert_array_equal(dq_back, dXp[1 : n + 1])
            # geometry: the same robot, seen from the new stance ankle
            old, new = b.positions(q), b.positions(q_ini)
            np.testing.assert_allclose(new["A2"], [-d, P.foot.height], atol=1e-12)
            for name, old_name in swap.items():
                np.testing.assert_allclose(new[name], old[old_name] - [d, 0.0], atol=1e-12)
            # kinematics: the new stance leg gives the post-impact hip velocity
            _, dX_new = b.extended_state(q_ini, dq_ini)
            np.testing.assert_allclose(dX_new[n + 1 :], dXp[n + 1 :], atol=1e-10)
            # and the same energy: the relabelled state is the post-impact state
            X, _ = b.extended_state(q, dq)
            assert b.energy(q_ini, dq_ini)[0] == pytest.approx(
                b.extended_energy(X, dXp)[0], rel=1e-10
            )


class TestBiped8(BipedModelTestBase):
    """The 9-link robot with arms."""

    N = 8

    # -- 9. bound model ----------------------------------------------------------------
    def test_arms_moving_with_trunk_is_bound_model(self, bipeds):
        b9, b7 = bipeds[8], bipeds[6]
        rng = np.random.default_rng(15)
        for _ in range(10):
            q6, dq6, ddq6 = (rng.uniform(-lim, lim, 6) for lim in (0.6, 2.0, 5.0))
            q8, dq8, ddq8 = (np.r_[x, x[2], x[2]] for x in (q6, dq6, ddq6))
            tau9 = b9.inverse_dynamics(q8, dq8, ddq8)
            tau7 = b7.inverse_dynamics(q6, dq6, ddq6)
            np.testing.assert_allclose(tau9[:6], tau7, atol=1e-9, rtol=0)
            np.testing.assert_allclose(
                b9.ground_reaction(q8, dq8, ddq8), b7.ground_reaction(q6, dq6, ddq6),
                atol=1e-9, rtol=0,
            )  # fmt: skip
            assert b9.zmp(q8, dq8, ddq8) == pytest.approx(b7.zmp(q6, dq6, ddq6), abs=1e-12)
            assert sum(b9.energy(q8, dq8)) == pytest.approx(sum(b7.energy(q6, dq6)), rel=1e-12)
            np.testing.assert_allclose(b9.com(q8), b7.com(q6), atol=1e-14)
        # arms not following the trunk: different torques (the check can fail)
        q8 = np.r_[q6, q6[2] + 0.3, q6[2] - 0.2]
        tau9 = b9.inverse_dynamics(q8, dq8, ddq8)
        assert np.abs(tau9[:6] - b7.inverse_dynamics(q6, dq6, ddq6)).max() > 1e-3


class TestBiped6(BipedModelTestBase):
    """The 7-link robot, arms bound to the trunk."""

    N = 6

    def test_trunk_carries_the_arms(self, b):
        """The bound trunk's mass moments are those of the trunk and both arms."""
        q = np.array([0.1, -0.2, 0.3, 0.2, 0.1, 0.0])
        bodies = _bodies_by_hand(6, q, np.zeros(6), np.zeros(6))
        assert sum(m for m, *_ in bodies) == pytest.approx(45.052, abs=1e-12)
        assert bodies[3][0] == pytest.approx(P.trunk.mass + 2 * P.arm.mass, abs=1e-12)


# -------------------------------------------------------------------- 10. parameters
class TestParameters:
    def test_bound_trunk_values(self):
        trunk = BipedParameters().bound_trunk()
        assert round(trunk.mass, 2) == 29.27
        assert round(trunk.com, 5) == 0.21595
        assert round(trunk.inertia, 5) == 0.83686
        assert trunk.length == P.trunk.length
        # by hand: arm centre of mass (L_trunk − com_arm) above the hip
        a, t = P.arm, P.trunk
        h_arm = t.length - a.com
        com = (t.mass * t.com + 2 * a.mass * h_arm) / (t.mass + 2 * a.mass)
        inertia = (
            t.inertia + t.mass * (t.com - com) ** 2 + 2 * (a.inertia + a.mass * (h_arm - com) ** 2)
        )
        assert trunk.com == pytest.approx(com, rel=1e-14)
        assert trunk.inertia == pytest.approx(inertia, rel=1e-14)

    def test_total_mass(self):
        assert BipedParameters().total_mass == pytest.approx(45.052, abs=1e-12)

    def test_table_1(self):
        f = P.foot
        assert (f.mass, f.length, f.height, f.com_x, f.com_y, f.inertia) == (
            0.678, 0.2070, 0.06425, 0.0135, 0.0321, 0.00175,
        )  # fmt: skip
        assert f.heel + f.toe == pytest.approx(f.length, abs=1e-15)
        assert (P.tibia.mass, P.tibia.length, P.tibia.com, P.tibia.inertia) == (
            2.188, 0.392, 0.1685, 0.0276,
        )  # fmt: skip
        assert (P.femur.mass, P.femur.length, P.femur.com, P.femur.inertia) == (
            5.025, 0.392, 0.1685, 0.0664,
        )  # fmt: skip
        assert (P.trunk.mass, P.trunk.length, P.trunk.com, P.trunk.inertia) == (
            24.97, 0.5428, 0.2013, 0.6848,
        )  # fmt: skip
        assert (P.arm.mass, P.arm.length, P.arm.com, P.arm.inertia) == (
            2.15, 0.586, 0.2418, 0.0578,
        )  # fmt: skip
        assert G == 9.81

    @pytest.mark.parametrize("n", [8, 6])
    def test_overrides_change_dynamics(self, n, bipeds):
        heavy = BipedParameters.from_dict({"trunk": {"mass": 2 * 24.97}})
        assert heavy.trunk.mass == 2 * 24.97 and heavy.arm == P.arm
        b_heavy = Biped(n=n, params=heavy)
        q = np.random.default_rng(16).uniform(-0.3, 0.3, n)
        zero = np.zeros(n)
        R_ref = bipeds[n].ground_reaction(q, zero, zero)
        R_heavy = b_heavy.ground_reaction(q, zero, zero)
        np.testing.assert_allclose(R_heavy - R_ref, [0.0, 24.97 * 9.81], atol=1e-9)
        assert b_heavy.total_mass == pytest.approx(45.052 + 24.97, abs=1e-9)
        # the torques change too (the stance ankle carries the extra weight)
        tau_ref = bipeds[n].inverse_dynamics(q, zero, zero)
        assert abs(b_heavy.inverse_dynamics(q, zero, zero)[0] - tau_ref[0]) > 1.0
        foot = BipedParameters.from_dict({"foot": {"heel": 0.08, "toe": 0.127}})
        assert (foot.foot.heel, foot.foot.toe) == (0.08, 0.127)
        g = BipedParameters.from_dict({"gravity": 9.0})
        assert Biped(n=n, params=g).ground_reaction(q, zero, zero)[1] == pytest.approx(
            45.052 * 9.0, rel=1e-12
        )

    def test_unknown_override(self):
        with pytest.raises(KeyError, match=r"trunk\.weight"):
            BipedParameters.from_dict({"trunk": {"weight": 1.0}})
        with pytest.raises(KeyError, match="torso"):
            BipedParameters.from_dict({"torso": {"mass": 1.0}})


# ---------------------------------------------------------------------- 11. bad input
@pytest.mark.parametrize("n", [7, 0, 9])
def test_bad_n(n):
    with pytest.raises(ValueError, match="n must be 6"):
        Biped(n=n)
