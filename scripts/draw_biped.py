"""Draw the 9-link biped, its absolute angles q1..q8 and its torques Γ1..Γ8.

The drawing comes from the model itself: every point is ``Biped(8).positions(q)``.
The pose is a walking one: the stance leg, trunk and arms from
``inverse_geometry(d=0.5, ...)`` (the stance foot flat, its ankle at ``(0, h_p)``),
the swing leg then set to mid-swing (knee flexed, foot off the ground).

Usage::

    python scripts/draw_biped.py [--output docs/figures/biped.png]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Arc, FancyArrowPatch, Polygon

ROOT = Path(__file__).resolve().parents[1]
try:
    from armswing import Biped
except ImportError:  # running from a checkout without the package installed
    sys.path.insert(0, str(ROOT))
    from armswing import Biped

DEFAULT_OUTPUT = ROOT / "docs" / "figures" / "biped.png"

STANCE, SWING, TRUNK, ARM, TORQUE = "#1f4e79", "#6a9fd4", "#444444", "#2e8b57", "#c0392b"


def walking_pose(b: Biped) -> np.ndarray:
    """A representative mid-swing configuration of the 9-link robot."""
    q = b.inverse_geometry(0.5, [0.2, 0.7], 0.1, [0.45, -0.35])
    q[3], q[4], q[5] = 0.6, -0.55, -0.1  # swing femur, tibia, foot
    return q


def angle_arc(ax, origin, theta, radius, label, color, ref="vertical", lpad=1.35, label_at=None):
    """Arc from the reference direction to a link's direction, with its label.

    The direction of a link at absolute angle θ is ``u(θ) = (-sin θ, cos θ)``, i.e.
    at 90° + θ counted from +x; a foot's sole is at θ from +x.
    """
    base = 90.0 if ref == "vertical" else 0.0
    end = base + np.degrees(theta)
    x0, y0 = origin
    ref_dir = np.radians(base)
    ax.plot(
        [x0, x0 + 1.25 * radius * np.cos(ref_dir)],
        [y0, y0 + 1.25 * radius * np.sin(ref_dir)],
        ls=(0, (2, 2)),
        lw=0.8,
        color="0.45",
        zorder=2,
    )
    ax.add_patch(
        Arc(
            origin,
            2 * radius,
            2 * radius,
            theta1=min(base, end),
            theta2=max(base, end),
            color=color,
            lw=1.2,
            zorder=4,
        )
    )
    # arrow head at the link's end of the arc
    tip = np.radians(end)
    back = np.radians(end - np.sign(theta) * 6.0)
    ax.annotate(
        "",
        xy=(x0 + radius * np.cos(tip), y0 + radius * np.sin(tip)),
        xytext=(x0 + radius * np.cos(back), y0 + radius * np.sin(back)),
        arrowprops={"arrowstyle": "-|>", "color": color, "lw": 1.0, "mutation_scale": 8},
        zorder=4,
    )
    # label in the middle of the arc, or beside the reference line for a small angle
    if label_at is None:
        label_at = 0.5 * (base + end) if abs(theta) > 0.3 else base - np.sign(theta) * 22.0
    mid = np.radians(label_at)
    ax.text(
        x0 + lpad * radius * np.cos(mid),
        y0 + lpad * radius * np.sin(mid),
        label,
        color=color,
        fontsize=11,
        ha="center",
        va="center",
        zorder=6,
    )


def torque(ax, point, label, offset, ccw_radius=0.028):
    """A counter-clockwise torque symbol at a joint and its label."""
    x, y = point
    ax.add_patch(
        FancyArrowPatch(
            (x + ccw_radius, y - 0.004),
            (x - 0.004, y + ccw_radius),
            connectionstyle="arc3,rad=0.55",
            arrowstyle="-|>",
            mutation_scale=7,
            color=TORQUE,
            lw=1.0,
            zorder=5,
        )
    )
    ax.text(x + offset[0], y + offset[1], label, color=TORQUE, fontsize=11, zorder=6)


def draw(output: Path) -> Path:
    b = Biped(8)
    q = walking_pose(b)
    p = b.positions(q)
    hp = b.params.foot.height

    fig, ax = plt.subplots(figsize=(6.4, 7.6), dpi=110)
    # ground
    ax.axhline(0.0, color="0.3", lw=1.2, zorder=1)
    ax.fill_between([-0.5, 0.8], -0.03, 0.0, color="0.88", zorder=0, hatch="////", lw=0)

    def seg(a, c, color, lw):
        ax.plot(
            [p[a][0], p[c][0]],
            [p[a][1], p[c][1]],
            color=color,
            lw=lw,
            zorder=3,
            solid_capstyle="round",
        )

    # feet: sole heel–toe, ankle above
    for heel, toe, ankle, color in (
        ("heel1", "toe1", "A1", STANCE),
        ("heel2", "toe2", "A2", SWING),
    ):
        ax.add_patch(
            Polygon(
                [p[heel], p[toe], p[ankle]],
                closed=True,
                fc=color,
                ec=color,
                alpha=0.35,
                lw=1.5,
                zorder=2,
            )
        )
    seg("A1", "K1", STANCE, 5)
    seg("K1", "H", STANCE, 6)
    seg("H", "K2", SWING, 6)
    seg("K2", "A2", SWING, 5)
    seg("H", "S", TRUNK, 9)
    seg("S", "P7", ARM, 4)
    seg("S", "P8", ARM, 4)
    for name in ("A1", "K1", "H", "S", "K2", "A2"):
        ax.plot(*p[name], "o", ms=7, mfc="white", mec="k", mew=1.3, zorder=7)
    for name in ("P7", "P8"):
        ax.plot(*p[name], "o", ms=4, color=ARM, zorder=7)

    # absolute angles, each from the vertical at the link's lower end (its axis points
    # towards the trunk: ankle→knee, knee→hip, hip→shoulder, hand→shoulder)
    angle_arc(ax, p["A1"], q[0], 0.11, r"$q_1$", STANCE)
    angle_arc(ax, p["K1"], q[1], 0.12, r"$q_2$", STANCE, lpad=1.1)
    angle_arc(ax, p["H"], q[2], 0.16, r"$q_3$", TRUNK, lpad=1.1)
    angle_arc(ax, p["K2"], q[3], 0.10, r"$q_4$", SWING, lpad=1.55)
    angle_arc(ax, p["A2"], q[4], 0.10, r"$q_5$", SWING, lpad=1.6)
    angle_arc(ax, p["A2"], q[5], 0.09, r"$q_6$", SWING, ref="horizontal", lpad=1.45, label_at=-30.0)
    angle_arc(ax, p["P7"], q[6], 0.10, r"$q_7$", ARM, lpad=1.5)
    angle_arc(ax, p["P8"], q[7], 0.10, r"$q_8$", ARM, lpad=1.5)

    # torques on the child link of each joint, counter-clockwise positive
    torque(ax, p["A1"], r"$\Gamma_1$", (0.035, -0.045))
    torque(ax, p["K1"], r"$\Gamma_2$", (0.03, -0.025))
    torque(ax, p["H"], r"$\Gamma_3,\Gamma_4$", (-0.15, -0.02))
    torque(ax, p["K2"], r"$\Gamma_5$", (0.035, -0.03))
    torque(ax, p["A2"], r"$\Gamma_6$", (0.035, 0.035))
    torque(ax, p["S"], r"$\Gamma_7,\Gamma_8$", (0.03, 0.02))

    # frame
    o = np.array([-0.45, 0.0])
    for vec, lab in (((0.12, 0.0), "$x$"), ((0.0, 0.12), "$y$")):
        ax.annotate(
            "", xy=o + vec, xytext=o, arrowprops={"arrowstyle": "-|>", "lw": 1.4, "color": "k"}
        )
        ax.text(
            *(o + 1.18 * np.array(vec) + (0.0, 0.03 if vec[1] == 0 else 0.0)),
            lab,
            fontsize=12,
            ha="center",
            va="center",
        )
    ax.text(o[0] - 0.01, o[1] - 0.025, "$g$ along $-y$", fontsize=9, color="0.3", va="top")
    # h_p and the stance ankle
    ax.annotate(
        "",
        xy=(-0.15, hp),
        xytext=(-0.15, 0.0),
        arrowprops={"arrowstyle": "<->", "lw": 0.8, "color": "0.3"},
    )
    ax.plot([-0.17, p["A1"][0]], [hp, hp], ls=":", lw=0.8, color="0.4")
    ax.text(-0.225, 0.5 * hp, "$h_p$", fontsize=10, va="center", color="0.25")
    ax.text(0.02, -0.055, "stance foot (ankle at $(0, h_p)$)", fontsize=8, color=STANCE)
    ax.text(0.36, 0.095, "swing foot", fontsize=8, color=SWING)
    ax.set_title(
        "Planar 9-link biped: absolute angles (counter-clockwise\n"
        "from the vertical) and joint torques on the child link",
        fontsize=10,
    )

    ax.set_aspect("equal")
    ax.set_xlim(-0.5, 0.8)
    ax.set_ylim(-0.09, 1.42)
    ax.axis("off")
    fig.tight_layout()
    output.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(output, dpi=110)
    plt.close(fig)
    return output


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output", type=Path, default=DEFAULT_OUTPUT, help="PNG to write")
    args = parser.parse_args(argv)
    print(draw(args.output))


if __name__ == "__main__":
    main()
