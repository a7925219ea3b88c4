"""Named positions in the model's vectors (docs/model.md, "Links and coordinates").

Indices are 0-based: the paper's ``q3`` (the trunk) is ``q[TRUNK]``, ``q[2]``.

- Coordinates ``q = [q1 … qn]``: the six leg and trunk angles, then the arms
  (n = 8 only).
- Torques ``Γ = [Γ1 … Γn]``: joint ``j`` at index ``j - 1``, the two shoulders last.
- Extended coordinates ``X = [q0, q1, …, qn, x_H, y_H]`` of the impact: coordinate
  ``k`` of ``q`` sits at ``X[extended(k)]``.
"""

from __future__ import annotations

__all__ = [
    "ARM1",
    "ARM2",
    "ARMS",
    "LEG_JOINTS",
    "N_ARMS",
    "N_BOUND",
    "SHOULDER1",
    "SHOULDER2",
    "SHOULDERS",
    "STANCE_FEMUR",
    "STANCE_TIBIA",
    "SWING_FEMUR",
    "SWING_FOOT",
    "SWING_TIBIA",
    "TRUNK",
    "extended",
    "extended_coordinates",
]

# coordinates (absolute angles from the vertical, the swing foot's from the horizontal)
STANCE_TIBIA, STANCE_FEMUR, TRUNK, SWING_FEMUR, SWING_TIBIA, SWING_FOOT = range(6)
ARM1, ARM2 = 6, 7
#: the arm coordinates (n = 8)
ARMS = (ARM1, ARM2)

#: number of coordinates with the arms bound to the trunk (7 links) and with free arms (9)
N_BOUND, N_ARMS = 6, 8

# torques: joint j at index j - 1; the legs' joints 1-6, then the shoulders
SHOULDER1, SHOULDER2 = 6, 7
#: the shoulder torques (n = 8)
SHOULDERS = (SHOULDER1, SHOULDER2)
#: the ankles, knees and hips (joints 1-6) in a torque or relative-rate vector
LEG_JOINTS = slice(0, 6)


def extended(k: int) -> int:
    """Index in the extended coordinates ``X = [q0, q1, …, qn, x_H, y_H]`` of ``q[k]``."""
    return k + 1


def extended_coordinates(n: int) -> slice:
    """The entries ``q1 … qn`` of the extended coordinates (or of their rates)."""
    return slice(extended(0), extended(n - 1) + 1)
