"""MJCF (MuJoCo) of the biped, held in the sagittal plane by a planar root.

The tree is :func:`armswing.export.tree.trunk_tree`: the trunk carries the root
joints ``root_x`` (slide along ``x``), ``root_z`` (slide along ``z``) and
``root_pitch`` (hinge about ``-y``, the trunk's absolute angle ``q3``), and every
limb hangs from it. ``root_x``, ``root_z`` are the hip's position (docs/model.md's
``x_H``, ``y_H``). Each hinge has a motor of ``±limits.torque_max``.

Only the feet touch the ground (their boxes, friction ``limits.friction``); every
other shape may touch the ground too (a fall), but no two parts of the robot collide.
Masses and inertias are given explicitly, never computed from the shapes.
"""

from __future__ import annotations

from xml.sax.saxutils import quoteattr

from armswing.export.tree import AXIS, Geom, Joint, Tree, children

#: s, integration step of the exported model
TIMESTEP = 0.0001
#: s, time constant of the soft foot-ground contact (MuJoCo's solref)
CONTACT_TIMECONST = 0.001
#: damping ratio of the soft contact (1: critical)
DAMPRATIO = 4.0
#: MuJoCo's integrator
INTEGRATOR = "implicitfast"
#: collision bits: the floor meets feet (1) and every other shape (2)
FOOT_BITS, LINK_BITS = 1, 2

_COLORS = {
    "trunk": "0.35 0.35 0.4 1",
    "1": "0.12 0.47 0.71 1",
    "2": "0.85 0.37 0.1 1",
}


def _v(x: tuple[float, ...]) -> str:
    return " ".join(repr(float(c)) for c in x)


def _color(body: str) -> str:
    return _COLORS["trunk"] if body == "trunk" else _COLORS[body[-1]]


def _geom(g: Geom, body: str, friction: float, timeconst: float) -> str:
    rgba = _color(body)
    if g.kind == "box":
        half = tuple(s / 2 for s in g.size)
        return (
            f'<geom name="{body}_sole" type="box" pos="{_v(g.pos)}" size="{_v(half)}" '
            f'rgba="{rgba}" contype="{FOOT_BITS}" conaffinity="0" condim="3" '
            f'friction="{friction!r} 0.005 0.0001" solref="{timeconst!r} {DAMPRATIO!r}"/>'
        )
    return (
        f'<geom type="capsule" fromto="{_v(g.pos)} {_v(g.end)}" size="{g.size[0]!r}" '
        f'rgba="{rgba}" contype="{LINK_BITS}" conaffinity="0"/>'
    )


def _body(tree: Tree, name: str, joint: Joint | None, depth: int, opts: dict) -> list[str]:
    pad = "  " * depth
    b = tree.bodies[name]
    pos = (0.0, 0.0, 0.0) if joint is None else joint.origin
    lines = [f"{pad}<body name={quoteattr(name)} pos={quoteattr(_v(pos))}>"]
    if joint is None:
        lines += [
            f'{pad}  <joint name="root_x" type="slide" axis="1 0 0"/>',
            f'{pad}  <joint name="root_z" type="slide" axis="0 0 1"/>',
            f'{pad}  <joint name="root_pitch" type="hinge" axis="{_v(AXIS)}"/>',
            f'{pad}  <camera name="side" mode="trackcom" pos="0 -3.2 -0.05" xyaxes="1 0 0 0 0 1"/>',
        ]
    else:
        lines.append(
            f'{pad}  <joint name={quoteattr(joint.name)} type="hinge" axis="{_v(AXIS)}" '
            f'range="{joint.lower!r} {joint.upper!r}"/>'
        )
    i = b.inertia
    lines.append(
        f'{pad}  <inertial pos="{_v(b.com)}" mass="{b.mass!r}" diaginertia="{i!r} {i!r} {i!r}"/>'
    )
    lines += [f"{pad}  {_geom(g, name, opts['friction'], opts['timeconst'])}" for g in b.geoms]
    for j in children(tree, name):
        lines += _body(tree, j.child, j, depth + 1, opts)
    lines.append(f"{pad}</body>")
    return lines


def mjcf_text(
    tree: Tree,
    timestep: float = TIMESTEP,
    timeconst: float = CONTACT_TIMECONST,
    integrator: str = INTEGRATOR,
) -> str:
    """The MJCF document of a trunk-rooted ``tree``.

    Parameters
    ----------
    tree : Tree
        :func:`~armswing.export.tree.trunk_tree` of a configuration.
    timestep : float
        s, MuJoCo's integration step.
    timeconst : float
        s, time constant of the soft foot-ground contact (at least twice ``timestep``).
    integrator : str
        MuJoCo's integrator (``RK4``, ``implicitfast``, ``Euler`` …).
    """
    if tree.root != "trunk":
        raise ValueError(f"the MJCF needs a tree rooted at the trunk, not at {tree.root!r}")
    stand = sum(abs(j.origin[2]) for j in tree.joints if j.name in ("knee_1", "ankle_1"))
    stand += tree.foot["height"]
    opts = {"friction": tree.friction, "timeconst": timeconst}
    out = [
        f"<mujoco model={quoteattr(tree.name)}>",
        "  <!-- written by armswing-export; conventions in docs/model.md. x forward, z up; "
        "hinge angles counter-clockwise seen from -y (axis 0 -1 0). -->",
        '  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>',
        f'  <option timestep="{timestep!r}" gravity="0 0 {-tree.gravity!r}" '
        f'cone="elliptic" integrator="{integrator}"/>',
        '  <visual><global offwidth="960" offheight="720"/></visual>',
        '  <asset><texture type="skybox" builtin="gradient" rgb1="0.93 0.94 0.97" '
        'rgb2="0.65 0.72 0.8" width="64" height="64"/></asset>',
        "  <worldbody>",
        '    <light pos="0 -2 4" dir="0 0.4 -1" directional="true"/>',
        f'    <geom name="floor" type="plane" size="100 10 0.1" rgba="0.8 0.8 0.75 1" '
        f'contype="0" conaffinity="{FOOT_BITS | LINK_BITS}" condim="3" '
        f'friction="{tree.friction!r} 0.005 0.0001" solref="{timeconst!r} {DAMPRATIO!r}"/>',
        *_body(tree, "trunk", None, 2, opts),
        "  </worldbody>",
        "  <actuator>",
    ]
    for j in tree.joints:
        out.append(
            f"    <motor name={quoteattr(j.name)} joint={quoteattr(j.name)} "
            f'ctrlrange="{-j.effort!r} {j.effort!r}"/>'
        )
    nq = 3 + len(tree.joints)
    standing = " ".join(["0", repr(stand)] + ["0"] * (nq - 2))
    out += [
        "  </actuator>",
        f'  <keyframe><key name="standing" qpos="{standing}"/></keyframe>',
        "</mujoco>",
    ]
    return "\n".join(out) + "\n"
