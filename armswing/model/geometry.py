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
    ankle: ca.SX, hip: ca.SX, tibia: float, femur: float
) -> tuple[ca.SX, ca.SX]:
    """Absolute (tibia, femur) angles placing the hip at ``hip`` above ``ankle``.

    Works on CasADi expressions. Undefined (NaN) when the hip is out of reach;
    callers that take numbers check :func:`reach` first.
    """
    r_vec = hip - ankle
    r = ca.norm_2(r_vec)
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
