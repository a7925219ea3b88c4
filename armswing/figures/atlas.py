"""Figures of an atlas: every branch of a mode over speed, and the modes' lowest
branches side by side.

``atlas_<mode>.png``: criterion (log scale), its excess over the lowest gait (%), step
length and period against speed,
one line per branch, each its own colour, line style and marker
(:func:`branch_style`); the lowest gait at each speed is drawn bold and grey, a
crossing of the lowest branch is a dotted line; large markers where the return map
was computed: filled when the closed loop is stable, hollow when unstable (radius
>= 1), red-edged when the simulated growth does not confirm the radius; points that
are not gaits (A7 or the dense check) black crosses; a located fold a bar in the
branch's colour. The legend says all this.
``atlas_modes.png``: the lowest criterion of each mode against speed.
Agg canvas, no pyplot.
"""

from __future__ import annotations

import math
from pathlib import Path

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from armswing.atlas.analysis import crossings, lowest
from armswing.atlas.trace import radius_check
from armswing.figures.gait import save_figures
from armswing.gait.search.branches import Atlas
from armswing.modes import arm_mode

_COLOURS = (
    "tab:blue",
    "tab:orange",
    "tab:green",
    "tab:red",
    "tab:purple",
    "tab:brown",
    "tab:pink",
    "tab:olive",
    "tab:cyan",
    "tab:gray",
)
#: line styles and markers: with the colours, a branch's style is its own up to 10 × 4
_LINES = ("-", "--", "-.", ":")
_MARKERS = ("o", "s", "^", "v", "D", "<", ">", "p", "h", "*")


def branch_style(k: int) -> tuple[str, str, str]:
    """The colour, line style and marker of the ``k``-th branch of a mode: no two of
    the first 40 alike (the colour and the marker step together, the line style every
    ten, and the marker shifts by one every ten too)."""
    return (
        _COLOURS[k % len(_COLOURS)],
        _LINES[(k // len(_COLOURS)) % len(_LINES)],
        _MARKERS[(k + k // len(_COLOURS)) % len(_MARKERS)],
    )


def mode_figure(atlas: Atlas, mode: str) -> Figure:
    """The branches of ``mode``: criterion, step length and period against speed."""
    fig = Figure(figsize=(10.0, 12.0), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(4, 1, sharex=True)
    quantities = (
        ("criterion", "C (N²·m·s)"),
        ("excess", "C above the lowest gait (%)"),
        ("step_length", "step length d (m)"),
        ("period", "period T (s)"),
    )
    floor = {round(v, 9): p.criterion for v, _, p in lowest(atlas, mode)}

    def value_of(p, name: str) -> float:
        if name != "excess":
            return getattr(p, name)
        base = floor.get(round(p.speed, 9))
        return math.nan if base is None else 100.0 * (p.criterion / base - 1.0)

    for k, branch in enumerate(atlas.of_mode(mode)):
        colour, line, marker = branch_style(k)
        v = [p.speed for p in branch.points]
        for ax, (name, _) in zip(axes, quantities, strict=True):
            y = [value_of(p, name) for p in branch.points]
            ax.plot(
                v,
                y,
                color=colour,
                ls=line,
                lw=1.1,
                marker=marker,
                ms=3,
                label=branch.id if ax is axes[0] else None,
            )
            for side, fold in enumerate(branch.folds):  # at the end's value: C there
                if fold is not None:
                    end = 0 if side == 0 else -1
                    ax.plot(sum(fold) / 2, y[end], "|", color=colour, ms=14, mew=2.0)
            for p, value in zip(branch.points, y, strict=True):
                if not p.success:
                    ax.plot(p.speed, value, "x", color="black", ms=7, mew=1.2)
                elif p.radius is not None:
                    unstable = p.radius >= 1.0
                    doubt = radius_check(p.radius, p.growth) in ("disagrees", "unmeasured")
                    ax.plot(
                        p.speed,
                        value,
                        marker,
                        ms=7,
                        color=colour,
                        mfc="none" if unstable else colour,
                        mec="red" if doubt else colour,
                    )
    low = lowest(atlas, mode)
    if low:
        for ax, (name, label) in zip(axes, quantities, strict=True):
            ax.plot(
                [v for v, _, _ in low],
                [value_of(p, name) for _, _, p in low],
                color="black",
                lw=3.0,
                alpha=0.3,
                zorder=0,
            )
            ax.set_ylabel(label)
            ax.grid(True, lw=0.3, alpha=0.5)
            for c in crossings(atlas, mode):
                ax.axvline(c.speed, color="black", ls=":", lw=0.8)
    axes[0].set_yscale("log")
    axes[1].set_yscale("symlog", linthresh=1.0)  # the crowded first percent readable
    axes[0].set_title(f"{arm_mode(mode).style.label}: branches of optima")
    handles, labels = axes[0].get_legend_handles_labels()
    keys = [
        (Line2D([], [], color="black", lw=3.0, alpha=0.3), "lowest gait"),
        (Line2D([], [], color="black", ls=":", lw=0.8), "crossing of the lowest"),
        (Line2D([], [], ls="", marker="o", ms=7, color="gray"), "large filled: stable loop"),
        (
            Line2D([], [], ls="", marker="o", ms=7, color="gray", mfc="none"),
            "large hollow: unstable loop",
        ),
        (
            Line2D([], [], ls="", marker="o", ms=7, color="gray", mec="red"),
            "red edge: radius not confirmed by simulation",
        ),
        (Line2D([], [], ls="", marker="x", ms=7, mew=1.2, color="black"), "×: not a gait"),
        (
            Line2D([], [], ls="", marker="|", ms=14, mew=2.0, color="gray"),
            "bar: fold (the speed turns back there)",
        ),
    ]
    fig.legend(
        handles + [h for h, _ in keys],
        labels + [t for _, t in keys],
        loc="outside right",
        fontsize=7,
    )
    axes[-1].set_xlabel("speed V (m/s)")
    return fig


def modes_figure(atlas: Atlas, modes: list[str]) -> Figure:
    """The lowest criterion of each mode against speed."""
    fig = Figure(figsize=(7.5, 4.5), layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.subplots()
    for mode in modes:
        low = lowest(atlas, mode)
        style = arm_mode(mode).style
        ax.plot(
            [v for v, _, _ in low],
            [p.criterion for _, _, p in low],
            color=style.color,
            ls=style.linestyle,
            lw=1.8,
            label=style.label,
        )
    ax.set_yscale("log")
    ax.set_xlabel("speed V (m/s)")
    ax.set_ylabel("lowest C (N²·m·s)")
    ax.grid(True, lw=0.3, alpha=0.5)
    ax.legend()
    ax.set_title("The lowest branch of each arm mode")
    return fig


def atlas_figures(atlas: Atlas, folder: Path, dpi: int = 110) -> list[Path]:
    """Write every figure of ``atlas`` into ``folder``; their paths."""
    modes = [m for m in dict.fromkeys(b.mode for b in atlas.branches)]
    figures = [(f"atlas_{mode}.png", mode_figure(atlas, mode)) for mode in modes]
    figures.append(("atlas_modes.png", modes_figure(atlas, modes)))
    return save_figures(figures, Path(folder), dpi)
