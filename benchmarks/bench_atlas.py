"""Does the default search, starting from the atlas, reach the best gait, and at what
cost against the quick search without it?

    python benchmarks/bench_atlas.py [--json FILE [--resume]] [--cases K] [--atlas FILE]

Cases in neither the repository's configurations nor the atlas's speed grid: other
speeds, and other limits. Each is solved, side by side in one process, by

- ``quick``: the quick search without an atlas (the default before the atlas);
- ``default``: the quick search starting from the atlas (``armswing-opt``'s default);
- ``thorough``: the thorough search, with the atlas;
- ``wide``: the thorough search with 32 × 4 = 128 generated starts, with the atlas.

The reference of a case is the best gait any of them found. Printed per case: each
search's criterion, its gap to the reference and its wall time; then per search the
share of cases within 0.5 % of the reference and the median wall time. The compiled
libraries must be in the cache (run ``armswing-opt`` once per mode first).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
ROOT = Path(__file__).resolve().parents[1]

from armswing.config import load_config  # noqa: E402
from armswing.gait import GaitProblem, solve  # noqa: E402

#: (mode, overrides) of the cases
CASES = [
    ("swing", {"speed": 0.33}),
    ("swing", {"speed": 0.95}),
    ("swing", {"speed": 1.45}),
    ("swing", {"speed": 0.75, "limits.friction": 0.5}),
    ("swing", {"speed": 1.2, "arms.theta_max": 0.7}),
    ("held", {"speed": 0.45}),
    ("held", {"speed": 0.85}),
    ("held", {"speed": 1.05}),
    ("held", {"speed": 1.35}),
    ("held", {"speed": 0.9, "limits.torque_max": 100.0}),
    ("held", {"speed": 0.6, "arms.held_epsilon": 0.1}),
    ("held", {"speed": 1.1, "limits.knee_min_impact": 0.05}),
    ("bound", {"speed": 0.15}),
    ("bound", {"speed": 0.25}),
    ("bound", {"speed": 0.65}),
    ("bound", {"speed": 1.25}),
    ("bound", {"speed": 0.95, "limits.friction": 0.4}),
    ("bound", {"speed": 0.5, "limits.velocity_max": 6.0}),
]
#: the searches: (solver overrides)
SEARCHES = {
    "quick": {"solver.atlas": "none"},
    "default": {},
    "thorough": {"solver.search": "thorough"},
    "wide": {"solver.search": "thorough", "solver.starts": 32},
}
#: a search "reaches" the reference when within this relative gap
WITHIN = 0.005


def label(mode: str, overrides: dict) -> str:
    return mode + " " + " ".join(f"{k.split('.')[-1]}={v:g}" for k, v in overrides.items())


def run(mode: str, overrides: dict, search: dict, atlas: str | None) -> dict:
    """One search of one case: its criterion (None without a gait) and wall time."""
    extra = dict(search)
    if atlas is not None and extra.get("solver.atlas") != "none":
        extra["solver.atlas"] = atlas
    cfg = load_config(ROOT / "configs" / f"{mode}_0.8.yaml", {**overrides, **extra})
    tic = time.perf_counter()
    result = solve(GaitProblem(cfg))
    wall = time.perf_counter() - tic
    branch = (result.search.atlas or {}).get("branch")
    return {"criterion": result.criterion if result.success else None, "wall_s": wall,
            "ipopt_s": result.solve_time_total_s, "branch": branch}  # fmt: skip


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", type=Path, help="write the raw numbers here")
    ap.add_argument("--cases", type=int, default=len(CASES), help="first K cases only")
    ap.add_argument("--resume", action="store_true", help="keep the cases already in --json")
    ap.add_argument("--atlas", help="an atlas file instead of the shipped one")
    ap.add_argument("--searches", nargs="+", default=list(SEARCHES), choices=list(SEARCHES))
    args = ap.parse_args(argv)
    rows = []
    if args.resume and args.json and args.json.exists():
        rows = json.loads(args.json.read_text(encoding="utf-8"))
    done = {r["case"] for r in rows}
    for mode, overrides in CASES[: args.cases]:
        case = label(mode, overrides)
        if case in done:
            continue
        runs = {s: run(mode, overrides, SEARCHES[s], args.atlas) for s in args.searches}
        found = [r["criterion"] for r in runs.values() if r["criterion"] is not None]
        rows.append({"case": case, "reference": min(found) if found else None, "runs": runs})
        cells = []
        for s, r in runs.items():
            gap = (
                "-"
                if r["criterion"] is None
                else f"{100 * (r['criterion'] / min(found) - 1):+.1f}%"
            )
            cells.append(f"{s} {r['criterion'] or float('nan'):.6g} ({gap}, {r['wall_s']:.1f} s)")
        print(f"{case:32s} " + "  ".join(cells), flush=True)
        if args.json:
            args.json.write_text(json.dumps(rows, indent=1), encoding="utf-8")
    print()
    for s in args.searches:
        reached = [
            r["runs"][s]["criterion"] is not None
            and r["runs"][s]["criterion"] <= r["reference"] * (1 + WITHIN)
            for r in rows if r["reference"] is not None and s in r["runs"]
        ]  # fmt: skip
        walls = [r["runs"][s]["wall_s"] for r in rows if s in r["runs"]]
        print(f"{s:9s} within 0.5 % of the best in {sum(reached)} of {len(reached)} cases; "
              f"median wall {statistics.median(walls):.2f} s")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
