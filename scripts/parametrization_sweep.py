"""The sweep over the paper's speeds with the study's converged family, by continuation.

    python scripts/parametrization_sweep.py compute [--modes swing,bound,held]
        [--speeds 0.2,0.3,…,1.2] [--study FILE] [--data FILE] [--sweep DIR]
    python scripts/parametrization_sweep.py merge A.json B.json [--data FILE]

Climbing the ladder at every one of the 33 cases costs 13–26 min a case on one core
(the study's graded edition); this sweep solves each mode's top family only, the
family at which that mode's study cases ended (``--study``, the study's data). The
study's cases are its anchors (copied). Every other speed, nearest to one already
solved first, is solved on the study's problem (its grid and family) from two
starts, the lower feasible one kept:

- speed continuation: the optimum of the nearest speed already solved, its point
  as the start at the new speed;
- the quartic: the thorough paper sweep's quartic optimum at this speed polished on
  the paper's grid (as the study does), laid into the top family exactly.

When neither is feasible, the quartic laid in is solved once more in a trust region
(:meth:`armswing.gait.ladder.Rungs.trusted`). Each kept optimum is made feasible
between the instants (:meth:`armswing.gait.ladder.Rungs.settle`) and re-checked by
``armswing-verify`` without simulation. Convergence in K is checked at the study's
speeds only, so away from them the criterion is an upper bound of the family's
optimum, and the report says so.

The data file has the study's format (``make_parametrization.py report
--sweep-data``) and is written after every case.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))

import make_parametrization as mp

SPEEDS = "0.2,0.3,0.4,0.5,0.6,0.7,0.8,0.9,1.0,1.1,1.2"


def _top(study_cases: list[dict], mode: str) -> dict | None:
    """The study case of ``mode`` that ended at the highest K (its last feasible rung)."""
    ends = [(mp._final(c), c) for c in study_cases if c["mode"] == mode and mp._final(c)]
    return max(ends, key=lambda e: e[0]["knots"])[1] if ends else None


def _order(speeds: list[float], anchors: list[float]) -> list[tuple[float, float]]:
    """``(speed, source)`` pairs, each speed after a solved neighbour: the unsolved
    speed nearest to any solved one first (the lower on a tie)."""
    solved, todo, out = list(anchors), [v for v in speeds if v not in anchors], []
    while todo:
        v, u = min(((v, u) for v in todo for u in solved), key=lambda p: (abs(p[0] - p[1]), p[0]))
        out.append((v, u))
        solved.append(v)
        todo.remove(v)
    return out


def solve_mode(mode: str, speeds: list[float], study: dict, args, data: dict, path: Path) -> None:
    """Every speed of ``mode`` (the study's cases copied, the others by continuation)."""
    from types import SimpleNamespace

    from armswing.config import apply_overrides, load_config
    from armswing.gait.ladder import Rungs, laid_in
    from armswing.gait.solve import solve

    cases = [c for c in study["cases"] if c["mode"] == mode]
    top_case = _top(cases, mode)
    if top_case is None:
        print(f"{mode}: no study case ended at a feasible rung; skipped", flush=True)
        return
    top = mp._final(top_case)
    knots, samples = int(top["knots"]), int(top["samples"])
    base = load_config(mp.ROOT / "configs" / f"{mode}_0.8.yaml")
    settings = {"solver.build": study["meta"]["build"],
                "solver.max_wall_time": study["meta"]["max_wall_time"],
                **study["meta"]["settings"]}  # fmt: skip
    rungs = Rungs(apply_overrides(base, settings))
    problem = rungs.problem(knots, samples)
    solved: dict[float, Any] = {}  # speed -> an object with .params, on `problem`'s family
    for c in cases:
        final = mp._final(c)
        if final is None or c["speed"] not in speeds:
            continue
        x = c["converged"]["params"]
        if final["knots"] != knots:  # a lower rung: laid into the top family exactly
            low = rungs.problem(final["knots"], samples)
            x = laid_in(SimpleNamespace(params=x), low, problem, c["speed"])
        solved[c["speed"]] = SimpleNamespace(params=list(x))
        _put(data, {**c, "from_study": True}, path)
    for v, u in _order(speeds, list(solved)):
        if any(c["mode"] == mode and c["speed"] == v and c.get("finished") for c in data["cases"]):
            continue
        clock = time.perf_counter()
        paper, paper_problem, case = mp.paper_quartic(rungs, mode, v, Path(args.sweep))
        if not paper.success:
            case.update(finished=True, stopped="the quartic optimum is not a gait here")
            _put(data, case, path)
            continue
        tries = []
        for name, start in (
            (f"speed continuation from {u:g} m/s", solved[u].params),
            ("quartic laid in", laid_in(paper, paper_problem, problem, v)),
        ):
            tic = time.perf_counter()
            res = solve(problem, speed=v, starts=0, initial_guesses=[start], log=mp._log)
            res, prob = rungs.settle(problem, v, res, log=mp._log)
            tries.append((name, res, prob, time.perf_counter() - tic))
            print(f"{mode} {v:g} K={knots} {name}: {res.criterion:.6g} {res.success}", flush=True)
        if not any(t[1].success for t in tries):
            tic = time.perf_counter()
            res = rungs.trusted(problem, v, paper, paper_problem, log=mp._log)
            res, prob = rungs.settle(problem, v, res, log=mp._log)
            tries.append(("quartic laid in, trust region", res, prob, time.perf_counter() - tic))
        good = [t for t in tries if t[1].success] or tries
        name, best, prob, secs = min(good, key=lambda t: (not t[1].success, t[1].criterion))
        case["rungs"] = [mp._rung_record(knots, best, prob, secs, name)]
        case["starts"] = [{"start": t[0], "criterion": t[1].criterion, "success": t[1].success}
                          for t in tries]  # fmt: skip
        case["climb"], case["rises"] = [], []
        if best.success:
            case["converged"] = mp._gait_record(best, prob)
            solved[v] = best
            stopped = (f"K = {knots}, the family at which the study's {mode} cases ended; "
                       f"best of {len(tries)} starts ({name}); convergence in K not "
                       "checked at this speed")  # fmt: skip
        else:
            stopped = f"K = {knots}: no start reached a feasible optimum"
        case.update(finished=True, stopped=stopped, commit=data["meta"]["commit"],
                    wall_s=time.perf_counter() - clock)  # fmt: skip
        print(f"{mode} {v:g}: {stopped} ({case['wall_s']:.0f} s)", flush=True)
        rungs.forget_instants()
        _put(data, case, path)


def _put(data: dict, case: dict, path: Path) -> None:
    """Replace the case of the same mode and speed, and write the file."""
    key = (case["mode"], case["speed"])
    data["cases"] = [c for c in data["cases"] if (c["mode"], c["speed"]) != key] + [case]
    mp._save(data, path)


def compute(args: argparse.Namespace) -> int:
    study = json.loads(Path(args.study).read_text(encoding="utf-8"))
    modes = args.modes.split(",")
    speeds = [round(float(v), 6) for v in args.speeds.split(",")]
    path = Path(args.data)
    meta = {**study["meta"], "method": "continuation", "study_commit": study["meta"]["commit"],
            "commit": mp._commit(), "modes": modes, "speeds": speeds, "rungs": None,
            "started": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())}  # fmt: skip
    meta.pop("notes", None)
    meta.pop("finished", None)
    data: dict[str, Any] = {"meta": meta, "cases": []}
    if path.is_file() and args.resume:
        data = json.loads(path.read_text(encoding="utf-8"))
    for mode in modes:
        solve_mode(mode, speeds, study, args, data, path)
    data["meta"]["finished"] = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    mp._save(data, path)
    return 0


def merge(args: argparse.Namespace) -> int:
    """One data file from several runs of ``compute`` over different modes."""
    parts = [json.loads(Path(p).read_text(encoding="utf-8")) for p in args.parts]
    meta = dict(parts[0]["meta"])
    for p in parts[1:]:
        if p["meta"]["settings"] != meta["settings"] or p["meta"]["commit"] != meta["commit"]:
            print("merge: the parts differ in settings or commit", file=sys.stderr)
            return 2
    meta["modes"] = [m for p in parts for m in p["meta"]["modes"]]
    meta["started"] = min(p["meta"]["started"] for p in parts)
    meta["finished"] = max(p["meta"].get("finished", "(unfinished)") for p in parts)
    cases = [c for p in parts for c in p["cases"]]
    mp._save({"meta": meta, "cases": cases}, Path(args.data))
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = ap.add_subparsers(dest="command", required=True)
    c = sub.add_parser("compute", help="solve the sweep's cases")
    c.add_argument("--modes", default="swing,bound,held")
    c.add_argument("--speeds", default=SPEEDS)
    c.add_argument("--study", default=str(mp.DATA), help="the study's data (its anchors)")
    c.add_argument("--data", default=str(mp.SWEEP_DATA))
    c.add_argument("--sweep", default=str(mp.ROOT / "results" / "sweep_paper"),
                   help="thorough paper sweep whose quartic optima are one start")  # fmt: skip
    c.add_argument("--resume", action="store_true", help="keep the finished cases of --data")
    m = sub.add_parser("merge", help="one data file from runs over different modes")
    m.add_argument("parts", nargs="+")
    m.add_argument("--data", default=str(mp.SWEEP_DATA))
    args = ap.parse_args(argv)
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    return compute(args) if args.command == "compute" else merge(args)


if __name__ == "__main__":
    sys.exit(main())
