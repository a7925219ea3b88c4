"""Independent reference inverse dynamics of the planar biped, by recursive Newton–Euler.

Pure numpy, no CasADi, no Lagrangian: it exists only to validate the project's main
model. Conventions (the same as the main model's):

* plane x forward, y up, gravity along -y; every angle absolute, counter-clockwise
  positive; a link at angle θ has the unit vector ``u(θ) = (-sin θ, cos θ)``;
* single support, the stance foot is the fixed base (angle 0), its ankle at
  ``A1 = (0, h_p)``;
* coordinates ``q1`` stance tibia, ``q2`` stance femur, ``q3`` trunk, ``q4`` swing femur,
  ``q5`` swing tibia, ``q6`` swing foot, ``q7``, ``q8`` arms (``n = 8``); with ``n = 6``
  the arms are bound and the trunk is :meth:`BipedParameters.bound_trunk`;
* joint torque ``Γj`` acts counter-clockwise on the child link of joint ``j`` and
  ``-Γj`` on its parent.

Bodies are numbered like the coordinates: body ``j`` is the child of joint ``j`` and
has the angle ``qj``; body 0 is the stance foot (angle 0, at rest).

A point fixed in the robot is written as a sum of body-fixed vectors, each rotated by
its body's absolute angle: ``p = Σ_k R(θ_k) r_k``. Because ``d/dθ R(θ) = R(θ) Jr``
with ``Jr`` the rotation by +90°, its velocity and acceleration are exact:
``v = Σ R(θ_k) Jr r_k θ̇_k`` and ``a = Σ (R(θ_k) Jr r_k θ̈_k - R(θ_k) r_k θ̇_k²)``.
(``u(θ) = R(θ) ŷ``, so ``R Jr ŷ = u'(θ) = (-cos θ, -sin θ)`` and ``-R ŷ = u'' = -u``.)

The dynamics then runs from the free ends inward. For a body ``b`` with centre of mass
``c``, parent joint at ``J_b`` (force ``F_b`` and torque ``Γ_b`` from its parent) and
child joints at ``J_k`` (it applies ``F_k`` and ``Γ_k`` on each child, so it receives
``-F_k`` and ``-Γ_k``):

* Newton: ``F_b - Σ F_k - m g ŷ = m a_c``;
* Euler about ``c``: ``Γ_b - Σ Γ_k + (J_b - c) × F_b - Σ (J_k - c) × F_k = I θ̈_b``.

The stance foot is at rest, so the ground reaction is ``R1 = F_1 + m_foot g ŷ``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from armswing.model.parameters import BipedParameters

__all__ = [
    "PARENT",
    "BodyState",
    "body_states",
    "com_position",
    "inverse_dynamics_ne",
    "joint_power",
    "mechanical_energy",
    "zmp_ne",
]

#: Parent body of each body (= of each joint j, whose child is body j).
PARENT = {1: 0, 2: 1, 3: 2, 4: 3, 5: 4, 6: 5, 7: 3, 8: 3}

_ROT90 = np.array([[0.0, -1.0], [1.0, 0.0]])
_Y = np.array([0.0, 1.0])

# A point: list of (body index, body-fixed vector) terms.
_Terms = list[tuple[int, np.ndarray]]


@dataclass(frozen=True)
class BodyState:
    """Mass properties and exact kinematics of one rigid body (centre of mass ``c``)."""

    mass: float
    inertia: float
    joint: np.ndarray  # position of the body's parent joint J_b
    c: np.ndarray  # centre of mass position
    v: np.ndarray  # centre of mass velocity
    a: np.ndarray  # centre of mass acceleration
    theta: float
    omega: float
    alpha: float


def _rot(phi: float) -> np.ndarray:
    c, s = np.cos(phi), np.sin(phi)
    return np.array([[c, -s], [s, c]])


def _cross(a: np.ndarray, b: np.ndarray) -> float:
    """z-component of the planar cross product a × b."""
    return float(a[0] * b[1] - a[1] * b[0])


def _along(k: int, length: float) -> _Terms:
    """The term ``length * u(θ_k)``."""
    return [(k, np.array([0.0, length]))]


def _point(
    terms: _Terms, th: np.ndarray, dth: np.ndarray, ddth: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Exact position, velocity and acceleration of ``Σ R(θ_k) r_k``."""
    p, v, a = np.zeros(2), np.zeros(2), np.zeros(2)
    for k, r in terms:
        R = _rot(th[k])
        Rr = R @ r
        RJr = R @ (_ROT90 @ r)
        p += Rr
        v += RJr * dth[k]
        a += RJr * ddth[k] - Rr * dth[k] ** 2
    return p, v, a


def _check(n: int, *vectors: np.ndarray) -> list[np.ndarray]:
    if n not in (6, 8):
        raise ValueError(f"n must be 6 (arms bound) or 8 (arms free), got {n}")
    out = []
    for x in vectors:
        x = np.asarray(x, dtype=float).reshape(-1)
        if x.shape != (n,):
            raise ValueError(f"expected {n} coordinates, got shape {x.shape}")
        out.append(x)
    return out


def _geometry(params: BipedParameters, n: int) -> tuple[dict[int, _Terms], dict[int, _Terms]]:
    """Term lists of the parent joint ``J_b`` and the centre of mass of every body."""
    foot, tib, fem, arm = params.foot, params.tibia, params.femur, params.arm
    trunk = params.trunk if n == 8 else params.bound_trunk()
    hp = foot.height
    foot_com = np.array([foot.com_x, foot.com_y - hp])  # from the ankle, in the foot frame

    A1: _Terms = [(0, np.array([0.0, hp]))]
    K1 = A1 + _along(1, tib.length)
    H = K1 + _along(2, fem.length)
    S = H + _along(3, trunk.length)
    K2 = H + _along(4, -fem.length)
    A2 = K2 + _along(5, -tib.length)

    joints = {0: [], 1: A1, 2: K1, 3: H, 4: H, 5: K2, 6: A2}
    coms = {
        0: [*A1, (0, foot_com)],
        1: K1 + _along(1, -tib.com),
        2: H + _along(2, -fem.com),
        3: H + _along(3, trunk.com),
        4: H + _along(4, -fem.com),
        5: K2 + _along(5, -tib.com),
        6: [*A2, (6, foot_com)],
    }
    if n == 8:
        joints.update({7: S, 8: S})
        coms.update({7: S + _along(7, -arm.com), 8: S + _along(8, -arm.com)})
    return joints, coms


def _mass_properties(params: BipedParameters, n: int) -> dict[int, tuple[float, float]]:
    """(mass, inertia about the com) of every body."""
    foot, tib, fem, arm = params.foot, params.tibia, params.femur, params.arm
    trunk = params.trunk if n == 8 else params.bound_trunk()
    props = {
        0: (foot.mass, foot.inertia),
        1: (tib.mass, tib.inertia),
        2: (fem.mass, fem.inertia),
        3: (trunk.mass, trunk.inertia),
        4: (fem.mass, fem.inertia),
        5: (tib.mass, tib.inertia),
        6: (foot.mass, foot.inertia),
    }
    if n == 8:
        props.update({7: (arm.mass, arm.inertia), 8: (arm.mass, arm.inertia)})
    return props


def body_states(
    params: BipedParameters, n: int, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray
) -> dict[int, BodyState]:
    """Exact kinematics of every body (0 = stance foot, j = child of joint j)."""
    q, dq, ddq = _check(n, q, dq, ddq)
    th = np.concatenate(([0.0], q))
    dth = np.concatenate(([0.0], dq))
    ddth = np.concatenate(([0.0], ddq))
    joints, coms = _geometry(params, n)
    props = _mass_properties(params, n)
    states = {}
    for b in range(n + 1):
        c, v, a = _point(coms[b], th, dth, ddth)
        J = _point(joints[b], th, dth, ddth)[0]
        m, I = props[b]
        states[b] = BodyState(m, I, J, c, v, a, th[b], dth[b], ddth[b])
    return states


def _children(n: int) -> dict[int, list[int]]:
    kids: dict[int, list[int]] = {b: [] for b in range(n + 1)}
    for child in range(1, n + 1):
        kids[PARENT[child]].append(child)
    return kids


def _link_balance(
    body: BodyState,
    g: float,
    child_joints: list[np.ndarray],
    child_forces: list[np.ndarray],
    child_torques: list[float],
) -> tuple[np.ndarray, float]:
    """Newton and Euler for one link: the force and torque its parent applies on it."""
    m, c = body.mass, body.c
    # Newton: F - Σ F_k - m g ŷ = m a_c
    F = m * body.a + m * g * _Y + sum(child_forces, np.zeros(2))
    # Euler about the com: Γ - Σ Γ_k + (J - c) × F - Σ (J_k - c) × F_k = I α
    pairs = zip(child_joints, child_forces, strict=True)
    moment_children = sum(_cross(Jk - c, Fk) for Jk, Fk in pairs)
    gamma = body.inertia * body.alpha + sum(child_torques) - _cross(body.joint - c, F)
    gamma += moment_children
    return F, float(gamma)


def _recursion(
    params: BipedParameters, n: int, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray
) -> tuple[dict[int, np.ndarray], dict[int, float], dict[int, BodyState]]:
    """Joint forces F_j and torques Γ_j (on body j, from its parent), leaves first."""
    states = body_states(params, n, q, dq, ddq)
    kids = _children(n)
    g = params.gravity
    # Swing foot (6) -> swing tibia (5) -> swing femur (4); arms (7, 8); then the trunk (3)
    # receives the swing leg and the arms; stance femur (2); stance tibia (1).
    order = [6, 5, 4, 7, 8, 3, 2, 1] if n == 8 else [6, 5, 4, 3, 2, 1]
    forces: dict[int, np.ndarray] = {}
    torques: dict[int, float] = {}
    for b in order:
        ks = kids[b]
        forces[b], torques[b] = _link_balance(
            states[b],
            g,
            [states[k].joint for k in ks],
            [forces[k] for k in ks],
            [torques[k] for k in ks],
        )
    return forces, torques, states


def inverse_dynamics_ne(
    params: BipedParameters | None, n: int, q, dq, ddq
) -> tuple[np.ndarray, np.ndarray]:
    """Return (tau (n,), R1 (2,)) by recursive Newton–Euler.

    ``tau[j-1]`` is ``Γj``; ``R1`` is the ground reaction force on the stance foot.
    """
    params = params or BipedParameters()
    forces, torques, states = _recursion(params, n, q, dq, ddq)
    tau = np.array([torques[j] for j in range(1, n + 1)])
    # Stance foot at rest: R1 - F_1 - m_foot g ŷ = 0 (it receives -F_1 from the tibia).
    R1 = forces[1] + states[0].mass * params.gravity * _Y
    return tau, R1


def zmp_ne(params: BipedParameters | None, n: int, q, dq, ddq) -> float:
    """ZMP abscissa from the stance ankle: (Γ1 + com_x m_foot g - h_p R1x) / R1y."""
    params = params or BipedParameters()
    tau, R1 = inverse_dynamics_ne(params, n, q, dq, ddq)
    foot = params.foot
    return float((tau[0] + foot.com_x * foot.mass * params.gravity - foot.height * R1[0]) / R1[1])


def com_position(params: BipedParameters | None, n: int, q) -> np.ndarray:
    """Centre of mass of the whole robot (both feet included)."""
    params = params or BipedParameters()
    zeros = np.zeros(n)
    states = body_states(params, n, q, zeros, zeros)
    mass = sum(s.mass for s in states.values())
    return sum((s.mass * s.c for s in states.values()), np.zeros(2)) / mass


def mechanical_energy(params: BipedParameters | None, n: int, q, dq) -> float:
    """Kinetic plus gravitational potential energy (zero height at the ground)."""
    params = params or BipedParameters()
    states = body_states(params, n, q, dq, np.zeros(n))
    energy = 0.0
    for s in states.values():
        energy += 0.5 * s.mass * float(s.v @ s.v) + 0.5 * s.inertia * s.omega**2
        energy += s.mass * params.gravity * float(s.c[1])
    return energy


def joint_power(n: int, dq, tau) -> float:
    """Σ Γj (θ̇_child - θ̇_parent): the power the actuators put into the robot."""
    dth = np.concatenate(([0.0], np.asarray(dq, dtype=float).reshape(-1)))
    tau = np.asarray(tau, dtype=float).reshape(-1)
    return float(sum(tau[j - 1] * (dth[j] - dth[PARENT[j]]) for j in range(1, n + 1)))
