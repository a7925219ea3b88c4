"""Inverse geometry of a leg with both feet flat, knees forward.

A leg from ankle ``A`` to hip ``H`` is a two-link chain: tibia (length ``L_t``)
then femur (``L_f``), each at an absolute angle. With the knee forward, the tibia
turns clockwise from the ankle-hip line by ``α`` and the femur counter-clockwise by
``β`` (law of cosines), so the knee flexion ``femur - tibia = α + β ≥ 0``.
"""

from __future__ import annotations

import math

import casadi as ca


def leg_angles(
    ankle: ca.SX, hip: ca.SX, tibia: float, femur: float, reach_limit: float | None = None
) -> tuple[ca.SX, ca.SX]:
    """Absolute (tibia, femur) angles placing the hip at ``hip`` above ``ankle``.

    Works on CasADi expressions. Without ``reach_limit`` the result is undefined
    (NaN) beyond full extension; callers that take numbers check the reach first.
    With ``reach_limit`` (below ``tibia + femur``) the ankle–hip distance is
    saturated smoothly (C¹) above that limit, so an optimizer stepping out of reach
    still gets finite values and derivatives; below the limit the angles are exact.
    """
    r_vec = hip - ankle
    r = ca.norm_2(r_vec)
    if reach_limit is not None:
        gap = 0.5 * (tibia + femur - reach_limit)
        excess = ca.fmax(r - reach_limit, 0)
        r = ca.if_else(r <= reach_limit, r, reach_limit + excess / (1 + excess / gap))
    phi = ca.atan2(-r_vec[0], r_vec[1])  # angle of the ankle→hip line
    alpha = ca.acos((tibia**2 + r**2 - femur**2) / (2 * tibia * r))
    beta = ca.acos((femur**2 + r**2 - tibia**2) / (2 * femur * r))
    return phi - alpha, phi + beta


def max_reach(tibia: float, femur: float, knee_flexion_min: float) -> float:
    """Largest ankle–hip distance with the knee flexed by at least ``knee_flexion_min``."""
    return math.sqrt(tibia**2 + femur**2 + 2 * tibia * femur * math.cos(knee_flexion_min))


def min_reach(tibia: float, femur: float) -> float:
    """Smallest ankle–hip distance a knee can fold to (flexion π)."""
    return abs(tibia - femur)
