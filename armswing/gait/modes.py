"""Arm modes (paper's section 6): what each adds to the problem.

- ``swing``: 9-link robot, arms free within ``|qj - q3| ≤ θ_max`` (paper's (21)).
- ``held``: 9-link robot, arms aligned with the trunk at ``T⁻`` in angle and rate
  (paper's (19)), and just after impact ``|q̇j⁺ - q̇3⁺| ≤ ε`` (paper's (20), read as
  a bound on the absolute difference).
- ``bound``: 7-link robot, arms merged into the trunk; nothing to add.
"""

from __future__ import annotations

import casadi as ca

from armswing.gait.constraints import Group
from armswing.gait.samples import ImpactSample, PathSample

MODES = ("swing", "held", "bound")


def coordinates(mode: str) -> int:
    """Number of single-support coordinates of the model the mode uses."""
    if mode not in MODES:
        raise ValueError(f"unknown arm mode {mode!r}; expected one of {', '.join(MODES)}")
    return 6 if mode == "bound" else 8


def mode_path_groups(mode: str, s: PathSample, arms) -> list[Group]:
    """Path constraints of the mode at one instant."""
    if mode != "swing":
        return []
    rel = s.q[6:8] - s.q[2]
    return [Group("arm_swing", rel, -arms.theta_max, arms.theta_max, unit="rad")]


def mode_impact_groups(mode: str, s: ImpactSample, arms) -> list[Group]:
    """Impact constraints of the mode."""
    if mode != "held":
        return []
    q, dq, dXp = s.q_minus, s.dq_minus, s.dX_plus
    pose = ca.vertcat(q[6] - q[2], q[7] - q[2], dq[6] - dq[2], dq[7] - dq[2])
    groups = [Group("held_pose_at_impact", pose, 0.0, 0.0, unit="rad, rad/s")]
    if arms.held_epsilon is not None:
        eps = arms.held_epsilon
        rel = ca.vertcat(dXp[7] - dXp[3], dXp[8] - dXp[3])
        groups.append(Group("held_rate_after_impact", rel, -eps, eps, unit="rad/s"))
    return groups
