"""Planar kinematics of the biped: joints, centres of mass, heel and toe.

One description serves both coordinate sets. Every point is built from the hip
``H`` and the absolute link angles; single support obtains ``H`` from the fixed
stance ankle, the impact model takes ``H`` as a floating base (docs/model.md).

Angles are absolute, counter-clockwise; a link at angle ``θ`` has unit vector
``u(θ) = (-sin θ, cos θ)``, pointing towards the trunk.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca

from armswing.model.parameters import BipedParameters, Link


def unit(theta: ca.SX) -> ca.SX:
    """Unit vector of a link at absolute angle ``theta``."""
    return ca.vertcat(-ca.sin(theta), ca.cos(theta))


def rotate(phi: ca.SX, v: tuple[float, float]) -> ca.SX:
    """Rotate the constant 2-vector ``v`` by ``phi`` (counter-clockwise)."""
    c, s = ca.cos(phi), ca.sin(phi)
    return ca.vertcat(c * v[0] - s * v[1], s * v[0] + c * v[1])


@dataclass(frozen=True)
class Body:
    """A rigid body as the dynamics sees it: mass, inertia, centre of mass, angle."""

    name: str
    mass: float
    inertia: float
    com: ca.SX
    angle: ca.SX


@dataclass(frozen=True)
class Skeleton:
    """Every named point and every body of one configuration."""

    points: dict[str, ca.SX]
    bodies: tuple[Body, ...]

    def com(self) -> ca.SX:
        """Whole-body centre of mass."""
        total = sum(b.mass for b in self.bodies)
        return sum((b.mass * b.com for b in self.bodies), ca.SX.zeros(2)) / total


def trunk_link(params: BipedParameters, n: int) -> Link:
    """The trunk of the n-link model: bare for n = 8, arms merged for n = 6."""
    return params.trunk if n == 8 else params.bound_trunk()


def stance_hip(params: BipedParameters, q: ca.SX) -> ca.SX:
    """Hip position in single support (stance ankle at ``(0, h_p)``)."""
    ankle = ca.vertcat(0.0, params.foot.height)
    return ankle + params.tibia.length * unit(q[0]) + params.femur.length * unit(q[1])


def skeleton(params: BipedParameters, n: int, q0: ca.SX, q: ca.SX, hip: ca.SX) -> Skeleton:
    """Points and bodies from the hip position and the absolute angles.

    Parameters
    ----------
    params : BipedParameters
        Physical parameters.
    n : int
        8 (arms) or 6 (arms bound to the trunk).
    q0 : SX
        Stance-foot angle (0 in single support).
    q : SX
        ``(n,)`` angles ``q1 … qn``.
    hip : SX
        ``(2,)`` hip position.
    """
    if n not in (6, 8):
        raise ValueError(f"n must be 6 or 8, got {n}")
    foot, tib, fem = params.foot, params.tibia, params.femur
    trunk = trunk_link(params, n)
    q1, q2, q3, q4, q5, q6 = (q[i] for i in range(6))

    K1 = hip - fem.length * unit(q2)
    A1 = K1 - tib.length * unit(q1)
    S = hip + trunk.length * unit(q3)
    K2 = hip - fem.length * unit(q4)
    A2 = K2 - tib.length * unit(q5)

    def foot_points(angle: ca.SX, ankle: ca.SX) -> tuple[ca.SX, ca.SX, ca.SX]:
        heel = ankle + rotate(angle, (-foot.heel, -foot.height))
        toe = ankle + rotate(angle, (foot.toe, -foot.height))
        com = ankle + rotate(angle, (foot.com_x, foot.com_y - foot.height))
        return heel, toe, com

    heel1, toe1, c_foot1 = foot_points(q0, A1)
    heel2, toe2, c_foot2 = foot_points(q6, A2)
    points = {
        "A1": A1,
        "K1": K1,
        "H": hip,
        "S": S,
        "K2": K2,
        "A2": A2,
        "heel1": heel1,
        "toe1": toe1,
        "heel2": heel2,
        "toe2": toe2,
    }
    bodies = [
        Body("foot1", foot.mass, foot.inertia, c_foot1, q0),
        Body("tibia1", tib.mass, tib.inertia, K1 - tib.com * unit(q1), q1),
        Body("femur1", fem.mass, fem.inertia, hip - fem.com * unit(q2), q2),
        Body("trunk", trunk.mass, trunk.inertia, hip + trunk.com * unit(q3), q3),
        Body("femur2", fem.mass, fem.inertia, hip - fem.com * unit(q4), q4),
        Body("tibia2", tib.mass, tib.inertia, K2 - tib.com * unit(q5), q5),
        Body("foot2", foot.mass, foot.inertia, c_foot2, q6),
    ]
    if n == 8:
        arm = params.arm
        for j in (7, 8):
            qj = q[j - 1]
            points[f"P{j}"] = S - arm.length * unit(qj)
            bodies.append(Body(f"arm{j - 6}", arm.mass, arm.inertia, S - arm.com * unit(qj), qj))
    return Skeleton(points=points, bodies=tuple(bodies))


def relative_angles(n: int, q0: ca.SX, q: ca.SX) -> ca.SX:
    """Actuated joint angles (child minus parent), joints ``1 … n``.

    Joint j's torque does work at the rate of this angle: the generalized forces
    are ``B Γ`` with ``B = (∂ rel / ∂ coordinates)ᵀ``.
    """
    rel = [q[0] - q0, q[1] - q[0], q[2] - q[1], q[3] - q[2], q[4] - q[3], q[5] - q[4]]
    if n == 8:
        rel += [q[6] - q[2], q[7] - q[2]]
    return ca.vertcat(*rel)


def anatomical_angles(q0: ca.SX, q: ca.SX) -> dict[str, ca.SX]:
    """Anatomical joint angles used for joint limits and plots (radians).

    Ankle dorsiflexion ``foot - tibia``, knee flexion ``femur - tibia`` (≥ 0: knee
    forward), hip flexion ``femur - trunk``; index 1 stance leg, 2 swing leg.
    """
    return {
        "ankle1": q0 - q[0],
        "knee1": q[1] - q[0],
        "hip1": q[1] - q[2],
        "hip2": q[3] - q[2],
        "knee2": q[3] - q[4],
        "ankle2": q[5] - q[4],
    }
