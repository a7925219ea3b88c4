"""The paper's claims decided on the atlas: the lowest branch of each mode at every
speed of its grid, the speed ranges where a verdict holds or fails, and the speeds
where it rests on which branch is lowest (a crossing, or a second branch close by).

Used by ``scripts/make_reproduction.py``, which passes its own claim rules
(``decide``) so that the sweep and the atlas are judged alike.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

from armswing.atlas.build import crossings, lowest
from armswing.gait.search.branches import Atlas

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


def ranges(speeds: Sequence[float], flags: Sequence[bool]) -> str:
    """``flags`` over ``speeds`` as ranges: "0.1–0.45 yes, 0.5–1.6 no"."""
    if not speeds:
        return "–"
    parts, start = [], 0
    for k in range(1, len(speeds) + 1):
        if k == len(speeds) or flags[k] != flags[start]:
            span = (
                f"{speeds[start]:g}" if k - 1 == start else f"{speeds[start]:g}–{speeds[k - 1]:g}"
            )
            parts.append(f"{span} {'holds' if flags[start] else 'fails'}")
            start = k
    return ", ".join(parts)


def atlas_section(
    atlas: Atlas, decide: Callable[[list[dict]], list], figures: dict[str, str]
) -> str:
    """The Markdown section of the claims decided on ``atlas``."""
    rows = atlas_rows(atlas)
    by = {(r["mode"], round(r["speed"], 9)): r for r in rows}
    span = atlas.stamp.get("speeds", ["?", "?"])
    lines = [
        f"## The claims on the atlas: the lowest branch at every speed from {span[0]:g} to "
        f"{span[1]:g} m/s",
        f"The shipped atlas (`armswing-atlas`, [atlas.md](atlas.md)) follows every branch of "
        f"optima the anchors' thorough searches found, at every {atlas.step:g} m/s; here each "
        "claim is decided on the lowest gait of each mode at every speed of it (the same "
        "rules as above), then speed by speed.",
    ]
    lines += [f"![{name}]({link})" for name, link in figures.items()]
    lines += ["| # | verdict on the atlas | the facts |", "|---|---|---|"]
    for claim in decide(rows):
        lines.append(f"| {claim.key[-1]} | {claim.verdict()} | {claim.facts} |")
    lines += ["", "Speed by speed (on the lowest branches), and where the verdict rests on "
              "which branch is lowest: a speed where the second-lowest branch of either mode "
              "would give the other verdict.", "",
              "| ordering | holds / fails | rests on the branch at |", "|---|---|---|"]  # fmt: skip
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
        lines.append(f"| C_{low} < C_{high} ({key[-1]}) | {ranges(speeds, flags)} | "
                     f"{', '.join(fragile) or 'nowhere'} |")  # fmt: skip
    lines += [
        "",
        "Where the lowest branch of a mode changes (a crossing, or the end of a branch):",
        "",
    ]
    for mode in dict.fromkeys(b.mode for b in atlas.branches):
        found = [f"{a:g}–{b:g} m/s ({x} → {y})" for a, b, x, y in crossings(atlas, mode)]
        count = len(atlas.of_mode(mode))
        lines.append(
            f"- {mode}: {count} branches; lowest changes at {', '.join(found) or 'no speed'}"
        )
    return "\n".join(lines)
