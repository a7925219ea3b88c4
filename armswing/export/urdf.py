"""URDF of the single-support biped (root: the stance foot), for Pinocchio and others.

The tree is :func:`armswing.export.tree.stance_tree`: a fixed-base chain from the
stance foot, whose joint angles are the relative angles of docs/model.md and whose
joint efforts are ``Γ1 … Γn``. A floating model is the same file loaded with a free
root joint (e.g. ``pinocchio.buildModelFromUrdf(path, pinocchio.JointModelFreeFlyer())``).
"""

from __future__ import annotations

import math
from xml.sax.saxutils import quoteattr

from armswing.export.tree import AXIS, Geom, Tree

#: rad/s written for an unbounded joint velocity (URDF needs a number)
UNBOUNDED_VELOCITY = 1.0e3


def _v(x: tuple[float, ...]) -> str:
    return " ".join(repr(float(c)) for c in x)


def _geom(g: Geom) -> str:
    if g.kind == "box":
        shape, origin, rpy = f'<box size="{_v(g.size)}"/>', g.pos, (0.0, 0.0, 0.0)
    else:
        (x0, y0, z0), (_, _, z1) = g.pos, g.end
        length = abs(z1 - z0)
        shape = f'<cylinder radius="{g.size[0]!r}" length="{length!r}"/>'
        origin, rpy = (x0, y0, (z0 + z1) / 2), (0.0, 0.0, 0.0)
    return f'<origin xyz="{_v(origin)}" rpy="{_v(rpy)}"/><geometry>{shape}</geometry>'


def urdf_text(tree: Tree) -> str:
    """The URDF document of ``tree`` (SI units, joint axes about ``-y``)."""
    out = [
        '<?xml version="1.0"?>',
        f"<!-- {tree.name}: written by armswing-export; conventions in docs/model.md. "
        "x forward, z up; joint angles counter-clockwise seen from -y. -->",
        f"<robot name={quoteattr(tree.name)}>",
    ]
    for body in tree.bodies.values():
        i = body.inertia
        out += [
            f"  <link name={quoteattr(body.name)}>",
            "    <inertial>",
            f'      <origin xyz="{_v(body.com)}" rpy="0 0 0"/>',
            f'      <mass value="{body.mass!r}"/>',
            f'      <inertia ixx="{i!r}" ixy="0" ixz="0" iyy="{i!r}" iyz="0" izz="{i!r}"/>',
            "    </inertial>",
        ]
        for g in body.geoms:
            out.append(f"    <visual>{_geom(g)}</visual>")
            if g.contact:
                out.append(f"    <collision>{_geom(g)}</collision>")
        out.append("  </link>")
    for j in tree.joints:
        vel = UNBOUNDED_VELOCITY if math.isinf(j.velocity) else j.velocity
        out += [
            f'  <joint name={quoteattr(j.name)} type="revolute">',
            f"    <parent link={quoteattr(j.parent)}/>",
            f"    <child link={quoteattr(j.child)}/>",
            f'    <origin xyz="{_v(j.origin)}" rpy="0 0 0"/>',
            f'    <axis xyz="{_v(AXIS)}"/>',
            f'    <limit lower="{j.lower!r}" upper="{j.upper!r}" effort="{j.effort!r}" '
            f'velocity="{vel!r}"/>',
            "  </joint>",
        ]
    out.append("</robot>")
    return "\n".join(out) + "\n"
