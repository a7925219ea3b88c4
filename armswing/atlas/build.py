"""Trace an atlas: plan its tasks, run them on an executor with every outcome kept on
disk (so an interrupted atlas resumes), and assemble the branches.

The plan: thorough searches at the anchor speeds find the distinct optima
(:func:`armswing.atlas.trace.anchor`); each is followed up and down the speed
(:func:`armswing.atlas.trace.follow`) until the range ends, it reaches another
anchor's optimum (whose own following takes over), or it ends for a stated reason
(a located fold, where the speed turns back; the solver; no gait).
The followed pieces that are the same optimum wherever they overlap are one branch
(:func:`assemble`); the anchors' searches are the atlas's coverage
(:func:`armswing.atlas.analysis.coverage`).
"""

from __future__ import annotations

import dataclasses
import datetime
import hashlib
import json
import math
import traceback
from collections.abc import Callable, Sequence
from concurrent.futures import Executor, Future, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from armswing.atlas import trace
from armswing.atlas.analysis import coverage
from armswing.atlas.parts import read_part, write_part
from armswing.config import Config
from armswing.gait.search.branches import (
    PROBLEM_KEYS,
    Atlas,
    AtlasPoint,
    Branch,
    problem_digest,
)
from armswing.gait.search.optima import DISTINCT
from armswing.util.files import atomic_write_json
from armswing.util.progress import counted

#: the atlas's speed range and step by default (m/s)
SPEEDS = (0.1, 1.6, 0.05)
#: m/s, the highest speed a configuration accepts (``speed``: in (0, 5])
MAX_SPEED = 5.0
#: most speeds of an atlas's grid (the default: 31)
MAX_SPEEDS = 1000
#: the anchor speeds' spacing by default (m/s) from :data:`FINE_BELOW` up; each anchor
#: is a thorough search, so the anchors are also the atlas's coverage
ANCHOR_EVERY = 0.1
#: below this speed (m/s) the anchors are every :data:`FINE_EVERY` (second optima are
#: known there)
FINE_BELOW = 0.4
FINE_EVERY = 0.05
#: refinements of an anchor's thorough search at least: each is a gait to follow
ANCHOR_REFINE = 8
#: the return map is computed at the speeds of this spacing (m/s), from the lowest
RADIUS_EVERY = 0.1


@dataclass(frozen=True)
class AtlasPlan:
    """What an atlas is traced for: the configuration (as a dict, searching
    thoroughly and without an atlas of its own), the modes, the speeds it is
    recorded at, the anchor speeds and the speeds with a return map."""

    config: dict[str, Any]
    digest: str
    modes: tuple[str, ...]
    speeds: tuple[float, ...]
    anchors: tuple[float, ...]
    radius_at: tuple[float, ...]

    @property
    def step(self) -> float:
        return self.speeds[1] - self.speeds[0] if len(self.speeds) > 1 else 0.05


def _grid(low: float, high: float, step: float) -> tuple[float, ...]:
    count = math.floor((high - low) / step + 1e-9) + 1
    return tuple(round(low + k * step, 9) for k in range(count))


def make_plan(
    config: Config,
    modes: Sequence[str],
    low: float = SPEEDS[0],
    high: float = SPEEDS[1],
    step: float = SPEEDS[2],
    anchor_every: float = ANCHOR_EVERY,
) -> AtlasPlan:
    """The plan of the atlas of ``config``'s problem for ``modes`` over ``[low, high]``."""
    if not (0 < low <= high <= MAX_SPEED) or step <= 0 or anchor_every <= 0:
        raise ValueError(
            f"expected 0 < low <= high <= {MAX_SPEED:g} m/s (the configuration's "
            f"speeds) and a step > 0, got {low:g}, {high:g}, {step:g}"
        )
    if (high - low) / step + 1 > MAX_SPEEDS:
        raise ValueError(
            f"expected at most {MAX_SPEEDS} speeds, got {low:g} to {high:g} by {step:g}"
        )
    speeds = _grid(low, high, step)
    anchors = _anchors(speeds, step, anchor_every)
    rstep = max(1, round(RADIUS_EVERY / step))
    data = config.to_dict()
    refine = max(int(data["solver"]["refine"]), ANCHOR_REFINE)
    data["solver"] = {**data["solver"], "search": "thorough", "atlas": "none", "refine": refine}
    return AtlasPlan(
        data, problem_digest(config), tuple(modes), speeds, tuple(anchors), speeds[::rstep]
    )


def _anchors(speeds: tuple[float, ...], step: float, every: float) -> tuple[float, ...]:
    """The anchor speeds: from the lowest, every :data:`FINE_EVERY` (at least every
    grid step) below :data:`FINE_BELOW`, every ``every`` from there, and the highest."""
    fine, coarse = max(1, round(FINE_EVERY / step)), max(1, round(every / step))
    below = [v for v in speeds if v < FINE_BELOW - 1e-9]
    above = [v for v in speeds if v >= FINE_BELOW - 1e-9]
    chosen = [*below[::fine], *above[::coarse], speeds[-1]]
    return tuple(sorted(dict.fromkeys(chosen)))


class AtlasPlanError(ValueError):
    """An atlas folder that holds the tasks of another plan."""


@dataclass(frozen=True)
class Progress:
    """One finished task: ``done`` of the ``total`` tasks of its ``phase`` (anchors,
    branches, return maps: a phase's tasks are known only when it starts), its key
    and a line on it."""

    done: int
    total: int
    key: str
    text: str
    phase: str = ""


def trace_atlas(
    plan: AtlasPlan,
    folder: Path,
    executor: Executor,
    notify: Callable[[Progress], None] = lambda _p: None,
) -> Atlas:
    """Run ``plan`` on ``executor``, keeping each task's outcome in ``folder/parts``
    (those already there are not run again), and write ``atlas.json`` there.

    Raises
    ------
    AtlasPlanError
        When ``folder`` holds the tasks of another plan (problem, modes or speeds).
    """
    parts = folder / "parts"
    parts.mkdir(parents=True, exist_ok=True)
    stamp = {
        "digest": plan.digest,
        "modes": list(plan.modes),
        "speeds": list(plan.speeds),
        "anchors": list(plan.anchors),
        "solver": plan.config["solver"],
    }
    kept = _stored(parts / "plan.json")
    if kept is not None and kept != json.loads(json.dumps(stamp)):
        raise AtlasPlanError(f"{folder} holds the tasks of an atlas of another problem or plan")
    atomic_write_json(parts / "plan.json", stamp)
    base = {"config": plan.config}
    anchor_specs = {
        f"anchor-{mode}-{V:.3f}": (trace.anchor, {**base, "mode": mode, "speed": V})
        for mode in plan.modes
        for V in plan.anchors
    }
    failed: list[str] = []
    anchors = _run(anchor_specs, parts, executor, notify, _anchor_text, failed, "anchors")
    follow_specs = {}
    for outcome in anchors.values():
        mode, V = outcome["mode"], float(outcome["speed"])
        stops = {
            str(a["speed"]): [[o["criterion"], o["step_length"]] for o in a["optima"]]
            for a in anchors.values()
            if a["mode"] == mode and a["speed"] != V
        }
        for i, optimum in enumerate(outcome["optima"]):
            up = [v for v in plan.speeds if v >= V]
            down = [v for v in reversed(plan.speeds) if v <= V]
            for way, speeds in (("up", up), ("down", down)):
                spec = {
                    **base,
                    "mode": mode,
                    "speed": V,
                    "params": optimum["params"],
                    "criterion": optimum["criterion"],
                    "step_length": optimum["step_length"],
                    "speeds": speeds,
                    "grid": list(plan.speeds),
                    "stops": stops,
                    "anchor": [V, i],
                    "way": way,
                }
                follow_specs[f"follow-{mode}-{V:.3f}-{i}-{way}"] = (trace.follow, spec)
    followed = _run(follow_specs, parts, executor, notify, _follow_text, failed, "branches")
    pieces = [(follow_specs[k][1], v) for k, v in followed.items()]
    span = (plan.speeds[0], plan.speeds[-1])
    branches = [b for m in plan.modes for b in assemble(m, pieces, span)]
    radius_specs = {}
    for b in branches:
        at = [[p.speed, list(p.params)] for p in b.points if _on(p.speed, plan.radius_at)]
        tag = hashlib.sha256(json.dumps(at).encode()).hexdigest()[:8]
        radius_specs[f"radius-{b.mode}-{tag}"] = (  # by its points, not its number
            trace.radii,
            {**base, "mode": b.mode, "points": at, "branch": b.id},
        )
    found = _run(radius_specs, parts, executor, notify, _radius_text, failed, "return maps")
    for key, outcome in found.items():
        spec = radius_specs[key][1]
        decays = outcome.get("decays") or [None] * len(outcome["radii"])
        maps = {
            round(v, 9): (r, g)
            for (v, _), r, g in zip(spec["points"], outcome["radii"], decays, strict=True)
        }
        k = next(i for i, b in enumerate(branches) if b.id == spec["branch"])
        points = tuple(
            dataclasses.replace(p, radius=maps[v][0], growth=maps[v][1])
            if (v := round(p.speed, 9)) in maps
            else p
            for p in branches[k].points
        )
        branches[k] = dataclasses.replace(branches[k], points=points)
    atlas = Atlas({**_stamp(plan), "failed": failed}, tuple(branches))
    atlas.stamp["coverage"] = coverage(atlas, list(anchors.values()))
    atomic_write_json(folder / "atlas.json", atlas.to_dict())
    return atlas


def _stamp(plan: AtlasPlan) -> dict[str, Any]:
    return {
        "digest": plan.digest,
        "problem": {k: plan.config[k] for k in PROBLEM_KEYS},
        "modes": list(plan.modes),
        "speeds": [plan.speeds[0], plan.speeds[-1]],
        "speed_step": plan.step,
        "anchors": list(plan.anchors),
        "search": "thorough",
        "created": datetime.date.today().isoformat(),
    }


def _run(
    specs: dict[str, tuple[Callable, dict]],
    parts: Path,
    executor: Executor,
    notify: Callable[[Progress], None],
    describe: Callable[[dict, dict], str],
    failed: list[str],
    phase: str = "",
) -> dict[str, dict]:
    """Run the tasks not yet in ``parts``, counting them within their ``phase``; the
    outcomes of those that did not fail, by key (the failed ones' keys are added to
    ``failed``)."""
    outcomes: dict[str, dict] = {}
    done, total = 0, len(specs)
    futures: dict[Future, str] = {}
    for key, (fn, spec) in specs.items():
        stored = read_part(parts / f"{key}.json", spec)  # None unless sealed for this task
        if stored is not None and "error" not in stored:  # (a failed task runs again)
            outcomes[key] = stored
            done += 1
        else:
            futures[executor.submit(_guarded, fn, spec)] = key
    for future in as_completed(futures):
        key = futures[future]
        outcome = future.result()
        write_part(parts / f"{key}.json", specs[key][1], outcome)
        outcomes[key] = outcome
        done += 1
        notify(Progress(done, total, key, describe(specs[key][1], outcome), phase))
    failed.extend(k for k in specs if "error" in outcomes[k])
    return {k: outcomes[k] for k in specs if "error" not in outcomes[k]}


def _guarded(fn: Callable[[dict], dict], spec: dict) -> dict:
    """``fn(spec)``, or the error it raised as an outcome (kept, and reported)."""
    try:
        return fn(spec)
    except Exception as exc:  # a task's failure is recorded, the others go on
        return {"error": f"{type(exc).__name__}: {exc}", "traceback": traceback.format_exc()}


def _stored(path: Path) -> dict | None:
    try:
        return json.loads(path.read_text()) if path.is_file() else None
    except (OSError, ValueError):
        return None


def _anchor_text(spec: dict, outcome: dict) -> str:
    if "error" in outcome:
        return f"{spec['mode']} at {spec['speed']:g} m/s: failed ({outcome['error']})"
    crits = ", ".join(f"{o['criterion']:.6g}" for o in outcome["optima"])
    found = counted(len(outcome["optima"]), "optimum", "optima")
    return f"{spec['mode']} at {spec['speed']:g} m/s: {found} ({crits})"


def _follow_text(spec: dict, outcome: dict) -> str:
    head = f"{spec['mode']} from {spec['speed']:g} m/s, optimum {spec['anchor'][1]}, {spec['way']}"
    if "error" in outcome:
        return f"{head}: failed ({outcome['error']})"
    legs, part = [], outcome
    while part is not None:
        pts = part["points"]
        span = f"to {pts[-1]['speed']:g} m/s" if pts else "nowhere"
        fold = f" at {part['fold'][0]:.4g}-{part['fold'][1]:.4g} m/s" if part.get("fold") else ""
        legs.append(f"{span}, {counted(len(pts), 'point')}, ends: {part['end']}{fold}")
        part = part.get("turned")
    return f"{head}: {'; back '.join(legs)}"


def _radius_text(spec: dict, outcome: dict) -> str:
    if "error" in outcome:
        return f"return maps of {spec['branch']}: failed ({outcome['error']})"
    known = [r for r in outcome["radii"] if r is not None]
    top = f", largest radius {max(known):.3g}" if known else ""
    return f"return maps of {spec['branch']}: {len(outcome['radii'])} points{top}"


def _on(speed: float, speeds: Sequence[float]) -> bool:
    return any(math.isclose(speed, v, abs_tol=1e-9) for v in speeds)


def _same(a: dict, b: dict) -> bool:
    return DISTINCT(a["criterion"], b["criterion"], a["step_length"], b["step_length"])


@dataclass
class _Half:
    """One stretch of a followed piece: a piece's first, or the minimum its saddle half
    turned into at a second fold (``turned_from``: the half before the folds,
    ``fold_in``: the second fold's bracket)."""

    spec: dict
    way: str
    outcome: dict
    anchor: tuple | None
    turned_from: int | None = None
    fold_in: list | None = None  # the fold it comes from: [low, high] m/s


def _halves(pieces: Sequence[tuple[dict, dict]], mode: str) -> list[_Half]:
    out: list[_Half] = []
    for spec, outcome in pieces:
        if spec["mode"] != mode:
            continue
        way, anchor, previous, fold_in = spec["way"], tuple(spec["anchor"]), None, None
        while outcome is not None:  # a turned half goes on the same way from a second fold
            out.append(_Half(spec, way, outcome, anchor, previous, fold_in))
            previous, outcome, anchor = len(out) - 1, outcome.get("turned"), None
            fold_in = outcome.get("fold_back") if outcome is not None else None
    return out


#: which end word wins when pieces of one branch end at the same speed differently
_RANK = {"range": 0, "fold": 1, "merged": 2, "not_gait": 3, "solver": 4}


def assemble(
    mode: str, pieces: Sequence[tuple[dict, dict]], span: tuple[float, float]
) -> list[Branch]:
    """The branches of ``mode`` from its followed pieces (spec, outcome).

    The merge rule: a piece (or the half of a piece beyond a fold), longest pieces
    first, joins the branch whose gaits it equals
    (:data:`armswing.gait.search.optima.DISTINCT`: criterion to 1e-4, step length
    to 2 mm) at every speed they share; two branches it joins so become one only if
    they too are equal at every speed they share. So a piece that meets a branch at
    some speeds but not all stays apart, and one that meets two different branches
    where they touch does not make them one. Each end says why the branch
    ends there (:data:`armswing.gait.search.branches.END_WORDS`): ``range`` at the
    ``span``'s ends, else the word of the piece that ended there (``solver``,
    ``not_gait``, ``fold``: the speed turns back and the branch goes on as saddle
    points, ``fold <id>``: which turn into the minima of ``<id>`` at a second fold, ``merged <id>``:
    it reached an optimum of another anchor that lies on ``<id>``)."""
    halves = _halves(pieces, mode)
    live = [k for k, h in enumerate(halves) if h.outcome["points"]]
    by_speed = {k: {round(p["speed"], 9): p for p in halves[k].outcome["points"]} for k in live}
    groups: dict[int, list[int]] = {}  # the longest pieces first, each to every group
    points_of: dict[int, dict[float, dict]] = {}  # its gaits agree with everywhere

    def agree(a: dict[float, dict], b: dict[float, dict]) -> bool:
        shared = a.keys() & b.keys()
        return bool(shared) and all(_same(a[v], b[v]) for v in shared)

    for k in sorted(live, key=lambda k: (-len(by_speed[k]), k)):
        homes = [g for g, pts in points_of.items() if agree(pts, by_speed[k])]
        if not homes:
            groups[k], points_of[k] = [], {}
            homes = [k]
        home = homes[0]
        groups[home].append(k)
        for v, p in by_speed[k].items():
            points_of[home].setdefault(v, p)
        for g in homes[1:]:  # the piece joins them: one branch if they agree everywhere
            if agree(points_of[home], points_of[g]):
                groups[home] += groups.pop(g)
                for v, p in points_of.pop(g).items():
                    points_of[home].setdefault(v, p)
    drafts = []
    for members in groups.values():
        points: dict[float, dict] = {}
        for i in members:
            for v, p in by_speed[i].items():
                if v not in points or p["criterion"] < points[v]["criterion"]:
                    points[v] = p
        drafts.append((members, [points[v] for v in sorted(points)]))
    drafts.sort(key=lambda d: (d[1][0]["speed"], d[1][0]["criterion"]))
    group_of = {i: k for k, (members, _) in enumerate(drafts) for i in members}
    by_anchor: dict[tuple, list[int]] = {}
    for k, h in enumerate(halves):
        if h.anchor is not None:
            by_anchor.setdefault(h.anchor, []).append(k)

    def name(k: int | None) -> str:
        return "?" if k is None or k not in group_of else f"{mode}/{group_of[k] + 1}"

    branches = []
    for g, (members, ordered) in enumerate(drafts):
        ends, folds = ["solver", "solver"], [None, None]
        for side, way, extreme, bound in (
            (0, "down", ordered[0], span[0]),
            (1, "up", ordered[-1], span[1]),
        ):
            v = round(extreme["speed"], 9)
            found: list[tuple[str, list | None]] = []
            for i in members:
                h = halves[i]
                pts = h.outcome["points"]
                if h.way == way and round(pts[-1]["speed"], 9) == v:
                    found += _end_of(h, halves, by_anchor, group_of, g, name)
                if h.way != way and round(pts[0]["speed"], 9) == v and h.fold_in:
                    found.append((f"fold {name(h.turned_from)}", h.fold_in))
                if h.anchor is not None and round(h.anchor[0], 9) == v:  # an empty twin
                    for t in by_anchor.get(h.anchor, []):
                        twin = halves[t]
                        if twin.way == way and not twin.outcome["points"]:
                            found.append((twin.outcome["end"], None))
            if math.isclose(extreme["speed"], bound, abs_tol=1e-9):
                found = [("range", None)]
            if found:
                ends[side], folds[side] = min(found, key=lambda e: _RANK[e[0].split()[0]])
        fold_pair = tuple(None if f is None else (float(f[0]), float(f[1])) for f in folds)
        points = tuple(_atlas_point(p) for p in ordered)
        branches.append(
            Branch(
                f"{mode}/{g + 1}", mode, points, (ends[0], ends[1]), (fold_pair[0], fold_pair[1])
            )
        )
    return branches


def _end_of(h: _Half, halves, by_anchor, group_of, g: int, name) -> list[tuple[str, list | None]]:
    """How a half that reaches its branch's end says it ended (nothing when it merged
    into its own branch: the half that goes on says)."""
    end = h.outcome["end"]
    if end == "fold":
        turned = next(
            (
                k
                for k, o in enumerate(halves)
                if o.turned_from is not None and halves[o.turned_from] is h
            ),
            None,
        )
        word = "fold" if turned is None else f"fold {name(turned)}"
        return [(word, h.outcome.get("fold"))]
    if end in ("merged", "joins"):
        target = tuple(h.outcome["joins"]) if h.outcome.get("joins") else None
        last = h.outcome["points"][-1]
        others = [
            k
            for k in by_anchor.get(target, [])
            if k in group_of and _same(halves[k].outcome["points"][0], last)
        ]
        if not others:  # the anchor's own following did not start from that gait
            return [("solver", None)]
        if group_of[others[0]] == g:
            return []
        return [(f"merged {name(others[0])}", None)]
    return [(end, None)]


def _atlas_point(p: dict) -> AtlasPoint:
    return AtlasPoint(
        speed=float(p["speed"]),
        params=tuple(float(v) for v in p["params"]),
        criterion=float(p["criterion"]),
        criterion_arms=float(p["criterion_arms"]),
        step_length=float(p["step_length"]),
        period=float(p["period"]),
        success=bool(p["success"]),
        radius=p["radius"],
    )
