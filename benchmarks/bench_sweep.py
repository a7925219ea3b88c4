"""Sweep benchmark: the paper's sweep with 1 and with 2 workers, side by side.

Reports wall time, cases per minute and the speed-up, and checks that both runs
reach the same optima (relative difference of every case's criterion). By default
it runs configs/sweep_paper.yaml in full (3 modes x 11 speeds, 8 starts: long);
``--starts`` and ``--speeds`` shrink it for a quick comparison, and ``--build``
picks the NLP build; ``--direct`` adds the same sweep without screening (every
start solved on the full grid), the slow path whose optima the screened one must
match.

Usage::

    python benchmarks/bench_sweep.py [--starts 8] [--speeds 0.2 0.3 ...]
        [--build compiled] [--search quick] [--workers 1 2] [--direct] [--keep DIR]
        [--json benchmarks/results_sweep.json]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import tempfile
import time
from pathlib import Path

# the timed sweeps measure the compiled build: a missing library is compiled in the
# foreground at first use (benchmarks/bench_cold.py measures the first run)
os.environ.setdefault("ARMSWING_BACKGROUND_COMPILE", "0")

from armswing.config import BUILDS
from armswing.presets import PRESETS
from armswing.sweep import load_summary, load_sweep, run_sweep


def one_sweep(config: str, overrides: dict, workers: int, out: Path) -> dict:
    """Run the sweep into ``out`` with ``workers`` processes; time it."""
    plan = load_sweep(config, overrides)
    tic = time.perf_counter()
    outcome = run_sweep(plan, out, workers=workers, force=True)
    wall = time.perf_counter() - tic
    rows = load_summary(out)["cases"]
    return {
        "workers": workers,
        "wall_s": wall,
        "cases": len(rows),
        "cases_per_min": 60.0 * len(rows) / wall,
        "all_succeeded": outcome.all_succeeded,
        "criteria": {r["case_id"]: r["criterion"] for r in rows},
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", default="configs/sweep_paper.yaml")
    ap.add_argument("--starts", type=int, help="starts per case (default: the config's)")
    ap.add_argument("--speeds", type=float, nargs="+", help="speed axis (default: the config's)")
    ap.add_argument("--build", choices=BUILDS)
    ap.add_argument(
        "--search",
        choices=list(PRESETS),
        help="the search preset (default: the config's); quick also turns the "
        "cross-mode pass off, thorough turns it on",
    )
    ap.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    ap.add_argument(
        "--direct",
        action="store_true",
        help="also run the sweep without screening (solver.screen_samples: null) on the "
        "largest worker count, and compare its optima and time",
    )
    ap.add_argument(
        "--keep",
        help="write the sweep folders under this folder (default: a "
        "temporary one, removed at the end)",
    )
    ap.add_argument("--json", default="benchmarks/results_sweep.json")
    args = ap.parse_args(argv)
    overrides: dict = {}
    if args.starts:
        overrides["solver.starts"] = args.starts
    if args.speeds:
        overrides["sweep.axes.speed"] = args.speeds
    if args.build:
        overrides["solver.build"] = args.build
    if args.search:
        overrides["solver.search"] = args.search
        overrides["sweep.cross_mode"] = args.search == "thorough"
    runs = []
    with tempfile.TemporaryDirectory(prefix="armswing-bench-") as scratch:
        tmp = args.keep or scratch
        for workers in args.workers:
            run = one_sweep(args.config, overrides, workers, Path(tmp) / f"w{workers}")
            runs.append(run)
            print(
                f"{workers} worker(s): {run['wall_s']:.1f} s for {run['cases']} cases "
                f"({run['cases_per_min']:.1f} cases/min), all feasible: {run['all_succeeded']}",
                flush=True,
            )
        if args.direct:
            workers = max(args.workers)
            direct = {**overrides, "solver.screen_samples": None}
            slow = one_sweep(args.config, direct, workers, Path(tmp) / "direct")
            slow["screening"] = False
            print(
                f"without screening, {workers} worker(s): {slow['wall_s']:.1f} s, "
                f"all feasible: {slow['all_succeeded']}",
                flush=True,
            )
    base = runs[0]
    if args.direct:
        fast = runs[-1]
        slow["time_ratio_to_screened"] = slow["wall_s"] / fast["wall_s"]
        slow["relative_difference"] = {
            k: (fast["criteria"][k] - v) / abs(v)
            for k, v in slow["criteria"].items()
            if v and fast["criteria"].get(k) is not None
        }
        same = sum(abs(d) <= 1e-5 for d in slow["relative_difference"].values())
        print(
            f"screened vs direct: {slow['time_ratio_to_screened']:.1f}x faster; "
            f"{same} of {len(slow['relative_difference'])} cases within 1e-5 relative",
            flush=True,
        )
    for run in runs[1:]:
        run["speedup"] = base["wall_s"] / run["wall_s"]
        diffs = [
            abs(run["criteria"][k] - v) / abs(v)
            for k, v in base["criteria"].items()
            if v and run["criteria"].get(k) is not None and math.isfinite(v)
        ]
        run["max_relative_difference"] = max(diffs, default=0.0)
        print(
            f"speed-up {run['workers']} vs {base['workers']}: {run['speedup']:.2f}x; "
            f"largest relative criterion difference {run['max_relative_difference']:.2e}"
        )
    with open(args.json, "w", encoding="utf-8") as fh:
        record = {"overrides": overrides, "runs": runs}
        if args.direct:
            record["direct"] = slow
        json.dump(record, fh, indent=2)
    print(f"written {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
