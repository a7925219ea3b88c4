"""The biped and its gait for other tools: URDF, MJCF and a gait table.

``tree``
    The biped as rigid bodies and hinges in 3-D (two roots: stance foot, trunk).
``urdf``
    :func:`urdf_text`: the single-support chain from the stance foot.
``mjcf``
    :func:`mjcf_text`: the floating robot under a planar root, for MuJoCo.
``gait``
    :class:`GaitTable`: joint targets and feed-forward torques over K steps.
"""

from __future__ import annotations

from armswing.export.mjcf import mjcf_text
from armswing.export.tree import Tree, stance_tree, trunk_tree
from armswing.export.urdf import urdf_text

__all__ = ["Tree", "mjcf_text", "stance_tree", "trunk_tree", "urdf_text"]
