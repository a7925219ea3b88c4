"""Lagrangian dynamics of a planar tree of rigid bodies, symbolically.

``lagrangian_terms`` returns the inertia matrix, the Coriolis/centrifugal vector
``C(z, ż) ż`` and the gravity vector of any coordinate vector ``z`` from which the
bodies' centres of mass and angles are expressions. The single-support model
(``z = q``) and the extended impact model (``z = X``) both come from it.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca

from armswing.model.kinematics import Body


@dataclass(frozen=True)
class LagrangianTerms:
    """``M(z) z̈ + h(z, ż) + G(z) = generalized forces``, plus the energies."""

    mass_matrix: ca.SX
    bias: ca.SX
    gravity: ca.SX
    kinetic: ca.SX
    potential: ca.SX


def lagrangian_terms(
    bodies: tuple[Body, ...], z: ca.SX, dz: ca.SX, gravity: float
) -> LagrangianTerms:
    """Inertia matrix, ``C ż``, gravity vector and energies of ``bodies`` in ``z``.

    Parameters
    ----------
    bodies : tuple of Body
        Each with its centre of mass and angle as expressions of ``z``.
    z, dz : SX
        Coordinates and their rates (column vectors of one length).
    gravity : float
        m/s², acting along ``-y``.
    """
    nz = z.shape[0]
    M = ca.SX.zeros(nz, nz)
    potential = ca.SX(0)
    for body in bodies:
        Jc = ca.jacobian(body.com, z)
        Jw = ca.jacobian(body.angle, z)
        M += body.mass * (Jc.T @ Jc) + body.inertia * (Jw.T @ Jw)
        potential += body.mass * gravity * body.com[1]
    kinetic = 0.5 * ca.dot(dz, M @ dz)
    # Lagrange: d/dt(M ż) - ∂T/∂z = M z̈ + (∂(M ż)/∂z) ż - ∂T/∂z
    bias = ca.jacobian(M @ dz, z) @ dz - ca.gradient(kinetic, z)
    grav = ca.gradient(potential, z)
    return LagrangianTerms(M, bias, grav, kinetic, potential)


def generalized_forces(
    bodies: tuple[Body, ...], z: ca.SX, dz: ca.SX, ddz: ca.SX, gravity: float
) -> ca.SX:
    """``M(z) z̈ + h(z, ż) + G(z)`` by projected Newton–Euler (Kane's form).

    ``Σ_b m_b J_bᵀ (a_b + g ŷ) + I_b ω_bᵀ α_b`` with the exact centre-of-mass
    accelerations ``a_b``: the same vector as :func:`lagrangian_terms` gives, from
    a smaller graph (no derivative of the inertia matrix).
    """
    total = ca.SX.zeros(z.shape[0])
    up = ca.vertcat(0, gravity)
    for body in bodies:
        Jc = ca.jacobian(body.com, z)
        Jw = ca.jacobian(body.angle, z)
        acc = point_acceleration(body.com, z, dz, ddz)
        alpha = Jw @ ddz + ca.jacobian(Jw @ dz, z) @ dz
        total += body.mass * (Jc.T @ (acc + up)) + body.inertia * (Jw.T @ alpha)
    return total


def point_acceleration(p: ca.SX, z: ca.SX, dz: ca.SX, ddz: ca.SX) -> ca.SX:
    """Exact acceleration of the point ``p(z)``: ``J z̈ + (∂(J ż)/∂z) ż``."""
    J = ca.jacobian(p, z)
    return J @ ddz + ca.jacobian(J @ dz, z) @ dz


def point_velocity(p: ca.SX, z: ca.SX, dz: ca.SX) -> ca.SX:
    """Velocity of the point ``p(z)``: ``J ż``."""
    return ca.jacobian(p, z) @ dz
