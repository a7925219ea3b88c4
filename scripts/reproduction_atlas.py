"""The paper's claims decided on the atlas: the lowest branch of each mode at every
speed of its grid, the speed ranges where a verdict holds or fails, and the speeds
where it rests on which branch is lowest (a crossing, or a second branch close by).

Used by ``scripts/make_reproduction.py``, which passes its own claim rules
(``decide``) so that the sweep and the atlas are judged alike.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

from reproduction_claims import ranges_plain

from armswing.atlas.analysis import branch_count, crossings, lowest, lowest_changes
from armswing.atlas.trace import radius_check
from armswing.gait.search.branches import Atlas
from armswing.gait.search.optima import DISTINCT

#: the orderings the claims rest on: (claim, cheaper mode, dearer mode)
ORDERINGS = (("claim1", "swing", "bound"), ("claim2", "bound", "held"), ("claim3", "swing", "held"))


def atlas_rows(atlas: Atlas) -> list[dict[str, Any]]:
    """One summary-like row per mode and speed: the lowest gait there."""
    rows = []
    for mode in dict.fromkeys(b.mode for b in atlas.branches):
        for v, branch, p in lowest(atlas, mode):
            share = 100.0 * p.arms_share
            rows.append({"mode": mode, "speed": v, "criterion": p.criterion, "success": True,
                         "criterion_arms": p.criterion_arms, "branch": branch.id,
                         "arms_share_pct": share, "case_id": f"{mode}_{v:g}"})  # fmt: skip
    return rows


def _second(atlas: Atlas, mode: str, v: float, first: str) -> float | None:
    """The criterion of the next-lowest gait of ``mode`` at ``v``, on another branch."""
    others = [p.criterion for b in atlas.of_mode(mode) if b.id != first for p in b.points
              if p.success and abs(p.speed - v) < 1e-9]  # fmt: skip
    return min(others, default=None)


def ranges(speeds: Sequence[float], flags: Sequence[bool], step: float = 0.0) -> str:
    """``flags`` over ``speeds`` as ranges: "0.1–0.45 yes, 0.5–1.6 no"; with a grid
    ``step``, a run also breaks where a speed of the grid is missing ("no gait")."""
    if not speeds:
        return "–"
    parts, start = [], 0
    for k in range(1, len(speeds) + 1):
        gap = k < len(speeds) and step > 0 and speeds[k] - speeds[k - 1] > 1.5 * step
        if k == len(speeds) or flags[k] != flags[start] or gap:
            span = (
                f"{speeds[start]:g}" if k - 1 == start else f"{speeds[start]:g}–{speeds[k - 1]:g}"
            )
            parts.append(f"{span} {'holds' if flags[start] else 'fails'}")
            if gap:
                a, b = speeds[k - 1] + step, speeds[k] - step
                where = f"{a:g}" if b - a < 0.5 * step else f"{a:g}–{b:g}"
                parts.append(f"{where} not compared (a mode without a gait)")
            start = k
    return ", ".join(parts)


#: merge tolerances (criterion relative, step length m) the branch count is shown for;
#: the first is the atlas's own rule (armswing.gait.search.optima.DISTINCT)
TOLERANCES = ((DISTINCT.criterion, DISTINCT.where), (1e-3, 5e-3), (3e-3, 5e-3), (1e-2, 1e-2))


def _covered(atlas: Atlas) -> dict[str, list[float]]:
    """The speeds of each mode where a thorough search checked the lowest branch."""
    out: dict[str, list[float]] = {}
    for c in atlas.stamp.get("coverage") or []:
        out.setdefault(c["mode"], []).append(round(float(c["speed"]), 9))
    return out


def _ends_table(atlas: Atlas, modes: list[str]) -> list[str]:
    lines = [
        "| mode | branches | ends: range | fold | merged | solver | not a gait | "
        "one-point branches | folds located to 1e-6 m/s (branch, speed) |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for mode in modes:
        own = atlas.of_mode(mode)
        words = [e.split()[0] for b in own for e in b.ends]
        folds = sorted({f"{b.id} {(f[0] + f[1]) / 2:.5f}" for b in own for f in b.folds if f})
        lines.append(
            f"| {mode} | {len(own)} | {words.count('range')} | {words.count('fold')} | "
            f"{words.count('merged')} | {words.count('solver')} | {words.count('not_gait')} | "
            f"{sum(len(b.points) == 1 for b in own)} | {', '.join(folds) or 'none'} |"
        )
    return lines


def _count_table(atlas: Atlas, modes: list[str]) -> list[str]:
    head = " | ".join(f"C {c:g}, d {1000 * d:g} mm" for c, d in TOLERANCES)
    lines = [f"| mode | {head} |", "|---|" + "---|" * len(TOLERANCES)]
    for mode in modes:
        counts = [branch_count(atlas, mode, c, d) for c, d in TOLERANCES]
        lines.append(f"| {mode} | " + " | ".join(str(n) for n in counts) + " |")
    return lines


def _radius_lines(atlas: Atlas, modes: list[str]) -> list[str]:
    lines = ["| mode | return maps | unstable (radius ≥ 1) | largest radius | confirmed by "
             "simulation | both below 0.2 | disagree or unmeasured |",
             "|---|---|---|---|---|---|---|"]  # fmt: skip
    for mode in modes:
        pts = [(b.id, p) for b in atlas.of_mode(mode) for p in b.points if p.radius is not None]
        unstable = [f"{i} {p.speed:g} ({p.radius:.3g})" for i, p in pts if p.radius >= 1.0]
        verdicts = [radius_check(p.radius, p.growth) for _, p in pts]
        bad = [f"{i} {p.speed:g} (radius {p.radius:.3g}, simulated "
               f"{'–' if p.growth is None else f'{p.growth:.3g}'})"
               for (i, p), v in zip(pts, verdicts, strict=True)
               if v in ("disagrees", "unmeasured")]  # fmt: skip
        top = max((p.radius for _, p in pts), default=None)
        lines.append(f"| {mode} | {len(pts)} | {len(unstable)}{': ' if unstable else ''}"
                     f"{', '.join(unstable)} | {'–' if top is None else f'{top:.3g}'} | "
                     f"{verdicts.count('confirmed')} | {verdicts.count('both small')} | "
                     f"{', '.join(bad) or 'none'} |")  # fmt: skip
    return lines


def atlas_section(
    atlas: Atlas, decide: Callable[[list[dict]], list], figures: dict[str, str]
) -> str:
    """The Markdown section of the claims decided on ``atlas``."""
    rows = atlas_rows(atlas)
    by = {(r["mode"], round(r["speed"], 9)): r for r in rows}
    modes = list(dict.fromkeys(b.mode for b in atlas.branches))
    span = atlas.stamp.get("speeds", ["?", "?"])
    covered = _covered(atlas)
    anchors = atlas.stamp.get("anchors") or []
    lines = [
        f"## The claims on the atlas: the lowest branch at every speed from {span[0]:g} to "
        f"{span[1]:g} m/s",
        f"The shipped atlas (`armswing-atlas`, [atlas.md](atlas.md)) follows, every "
        f"{atlas.step:g} m/s, each gait the thorough searches found at its {len(anchors)} "
        f"anchor speeds ({ranges_plain(anchors)} m/s). Each claim is decided by the rules "
        "above on each mode's lowest gait at every speed, then speed by speed.",
    ]
    lines = [lines[0], "", lines[1], ""]  # blank lines: Markdown paragraphs
    lines += [f"![{name}]({link})" for name, link in figures.items()]
    lines += ["", "| # | verdict on the atlas | the facts |", "|---|---|---|"]
    for claim in decide(rows):
        lines.append(f"| {claim.key[-1]} | {claim.verdict()} | {claim.facts} |")
    lines += ["", "Speed by speed, on the lowest branches. *Rests on the branch*: either "
              "mode's second-lowest branch would turn the verdict. *Checked at*: anchors "
              "where a thorough search of both modes found no lower gait; between them one "
              "may exist unseen.", "",
              "| ordering | holds / fails | rests on the branch at | checked at (both modes) |",
              "|---|---|---|---|"]  # fmt: skip
    for key, low, high in ORDERINGS:
        speeds = sorted(v for (m, v) in by if m == low and (high, v) in by)
        flags = [by[(low, v)]["criterion"] < by[(high, v)]["criterion"] for v in speeds]
        fragile = []
        for v, flag in zip(speeds, flags, strict=True):
            a, b = by[(low, v)], by[(high, v)]
            alt_a = _second(atlas, low, v, a["branch"])
            alt_b = _second(atlas, high, v, b["branch"])
            if (alt_b is not None and (a["criterion"] < alt_b) != flag) or (
                alt_a is not None and (alt_a < b["criterion"]) != flag
            ):
                fragile.append(f"{v:g}")
        both = sorted(set(covered.get(low, [])) & set(covered.get(high, [])) & set(speeds))
        lines.append(
            f"| C_{low} < C_{high} ({key[-1]}) | {ranges(speeds, flags, atlas.step)} | "
            f"{', '.join(fragile) or 'no speed'} | {ranges_plain(both) or 'none'} |"
        )
    below = [c for c in atlas.stamp.get("coverage") or [] if c.get("below")]
    lines += [
        "",
        "A thorough search below the atlas's lowest branch at its own speed: "
        + (
            ", ".join(
                f"{c['mode']} {c['speed']:g} m/s (C {c['search']:.6g} against {c['lowest']})"
                for c in below
            )
            or "at no anchor speed"
        )
        + ".",
    ]
    lines += [
        "",
        "How the branches end ([atlas.md](atlas.md#how-the-branches-are-traced)); "
        "`merged`: it reached another anchor's gait on another branch.",
        "",
        *_ends_table(atlas, modes),
    ]
    lines += [
        "",
        "Branches counted as one when their gaits agree in criterion (relative) and "
        "step length at every shared speed, by merge rule (first column: the atlas's):",
        "",
        *_count_table(atlas, modes),
    ]
    lines += [
        "",
        "Where a mode's lowest branch changes: at a crossing of two criteria "
        "(interpolated) or a gap (a branch ends or has no gait there):",
        "",
    ]
    for mode in modes:
        found = [f"{c.speed:.3f} m/s ({c.below} → {c.above})" for c in crossings(atlas, mode)]
        gaps = [
            f"{a:g}–{b:g} m/s ({x} → {y})"
            for a, b, x, y, both in lowest_changes(atlas, mode)
            if not both
        ]
        lines.append(
            f"- {mode}: crossings at {', '.join(found) or 'no speed'}; "
            f"gaps at {', '.join(gaps) or 'no speed'}"
        )
    lines += [
        "",
        "The closed loop's return map every 0.1 m/s of each branch (gains scaled to "
        "the step's duration), and whether a simulated perturbation confirms its radius:",
        "",
        *_radius_lines(atlas, modes),
    ]
    return "\n".join(lines)
