"""The parametrization study: what the paper's 4th-order paths cost.

    python scripts/make_parametrization.py compute [--modes swing,bound,held]
        [--speeds 0.4,0.8,1.2] [--max-knots 15] [--build sx] [--data FILE]
        [--sweep DIR | --quartic-from FILE] [--knots-from FILE] [--reuse FILE]
        [--resume] [--set KEY=VALUE]
    python scripts/make_parametrization.py report [--data FILE] [--sweep-data FILE]
        [--md FILE] [--figures DIR]

``compute`` takes, for each mode and speed, the quartic optimum of the thorough
paper sweep (``--sweep``, read only; or, with ``--quartic-from``, the quartic a
study's data stored, from that sweep), polishes it on the paper's grid, and climbs
the ladder of B-spline families K = 1, 3, 7, 15 on one problem
(:func:`armswing.gait.ladder.ladder.climb_ladder`: every rung on the top rung's grid with
the same constraint-only instants), each rung warm started from the previous
optimum, until the criterion falls by less than :data:`CONVERGED_PCT` % in one
refinement. Every reported gait is re-checked by ``armswing-verify`` without
simulation (dense re-check, cyclicity, record, criterion) and judged by the
validity rules (``success``). Cases go speed by speed, and the data file is
written after each, and after each rung of a case's climb and of its common phase
with that rung's problem, point and multipliers, and after each solve of a climb's
rung in its trust region and each start (and trust-region solve) of a common-phase
rung: ``--resume`` goes on with an interrupted case from the last rung its climb
kept (and the trust region of the rung after it, from its last kept solve) and the
rungs its common phase kept (and the starts of the rung after them; none of them is
solved again). With
``--knots-from`` (a study's data) each mode climbs to the K its study cases
ended at: the sweep over the paper's speeds (``--reuse`` copies the study's cases).

``report`` writes ``docs/parametrization.md`` and its figures from the data files
only: every number on the page is computed here from the data; nothing is typed in.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
try:
    import armswing  # noqa: F401
except ImportError:  # run from a checkout without installing the package
    sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "scripts"))

import numpy as np  # noqa: E402

CONVERGED_PCT = 0.5
DATA = ROOT / "docs" / "data" / "parametrization.json"
SWEEP_DATA = ROOT / "docs" / "data" / "parametrization_sweep.json"
SWEEP_EVEN = ROOT / "docs" / "data" / "parametrization_sweep_even.json"
PREVIOUS_DATA = ROOT / "docs" / "data" / "parametrization_even.json"
MD = ROOT / "docs" / "parametrization.md"
FIGURES = ROOT / "docs" / "figures"


# --------------------------------------------------------------------------- compute


def _gait_record(result, problem) -> dict[str, Any]:
    """What the report needs of one gait: numbers and its trajectory."""
    n = result.n
    rows = np.asarray(result.trajectory, dtype=float)
    return {
        "criterion": result.criterion,
        "criterion_arms": result.criterion_arms,
        "step_length": result.step_length,
        "period": result.period,
        "paths": result.paths,
        "params": result.params,
        "samples": problem.samples,
        "t": np.round(np.asarray(result.trajectory_t, dtype=float), 6).tolist(),
        "q": np.round(rows[:, :n], 5).tolist(),  # for the figures only
        "tau": np.round(rows[:, 3 * n : 4 * n], 3).tolist(),
    }


def _rung_record(knots: int, result, problem, seconds: float, start: str = "",
                 check: bool = True) -> dict[str, Any]:  # fmt: skip
    from armswing.verify import verify

    failures: list[str] | None = None
    quad = None
    if check and result.success:
        try:
            checked = verify(result, simulate=False)
            failures, quad = checked.failures, checked.criterion.value
        except Exception as exc:  # reported, never hidden
            failures = [f"verify raised {type(exc).__name__}: {exc}"]
    worst = max(result.violations.items(), key=lambda kv: kv[1]["violation"], default=None)
    return {
        "knots": knots,
        "extra": problem.family.extra,
        "samples": problem.samples,
        "constraint_instants": int(problem.constraint_instants.size),
        "start": start,
        "criterion": result.criterion,
        "criterion_arms": result.criterion_arms,
        "success": bool(result.success),
        "reason": None if result.success else result.starts[result.best_start].reason,
        "status": result.status,
        "iterations": result.iterations,
        "solve_time_s": result.solve_time_total_s,
        "wall_s": seconds,
        "max_violation": result.max_violation,
        "worst": None if worst is None else worst[0],
        "verify_failures": failures,
        "criterion_quad": quad,
    }


def _log(line: str, indent: str = "  ") -> None:
    """``line`` on standard output, after the time of day (UTC), so that a long run's
    log says where its time went."""
    print(f"{time.strftime('%H:%M:%S', time.gmtime())} {indent}{line}", flush=True)


def _save(data: dict, path: Path) -> None:
    from armswing.io import atomic_write_text

    atomic_write_text(path, json.dumps(data, separators=(",", ":")) + "\n")


def _commit() -> str:
    try:
        out = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT,
                             capture_output=True, text=True, check=True)  # fmt: skip
        return out.stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def _drop(a: float, b: float) -> float:
    """% by which ``b`` is below ``a``."""
    return 100.0 * (a - b) / a


class QuarticMissingError(Exception):
    """A case's quartic optimum is in neither the sweep nor the stored study."""


class QuarticOrigins:
    """Where each case's quartic optimum comes from: the thorough paper sweep's case
    folders (``--sweep``), or, with ``--quartic-from``, the quartic a study's data
    stored for the case (polished on the paper's grid already, so polishing it again
    moves it by IPOPT's tolerance only)."""

    def __init__(self, sweep_dir: Path, stored: Path | None = None) -> None:
        self.sweep_dir = sweep_dir
        self.stored = stored
        self._cases: dict[tuple[str, float], dict] = {}
        if stored is None:
            return
        try:
            cases = json.loads(stored.read_text(encoding="utf-8"))["cases"]
            for c in cases:
                if "quartic" in c and "paper" in c:
                    self._cases[(c["mode"], float(c["speed"]))] = c
        except OSError as exc:
            raise QuarticMissingError(f"--quartic-from {stored}: {exc.strerror}") from exc
        except (ValueError, KeyError, TypeError) as exc:
            raise QuarticMissingError(f"--quartic-from {stored}: not a study's data "
                                      f"({type(exc).__name__}: {exc})") from exc  # fmt: skip

    def folder(self, mode: str, v: float) -> Path:
        """The sweep's folder of the case (named as the sweep names it)."""
        from armswing.sweep.plan import case_id

        return self.sweep_dir / "cases" / case_id(mode, v, {}, {})

    def check(self, mode: str, v: float) -> None:
        """Raise :class:`QuarticMissingError` when the case has no quartic optimum here."""
        if self.stored is not None and (mode, v) not in self._cases:
            raise QuarticMissingError(f"{self.stored}: no stored quartic of {mode} at {v:g} m/s")
        folder = self.folder(mode, v)
        if self.stored is None and not (folder / "result.json").is_file():
            raise QuarticMissingError(f"{folder}: no result.json (run the thorough paper "
                                      "sweep, armswing-sweep configs/sweep_paper.yaml, or "
                                      "pass --quartic-from a study's data)")  # fmt: skip

    def get(self, mode: str, v: float) -> tuple[np.ndarray, dict]:
        """The quartic's decision vector and the case's ``quartic_source`` record."""
        from armswing.gait.results.result_file import read_result_folder

        self.check(mode, v)
        if self.stored is not None:
            c = self._cases[(mode, v)]
            where = {"data": _relative(self.stored), "criterion": c["paper"]["criterion"],
                     "from": c.get("quartic_source")}  # fmt: skip
            return np.asarray(c["quartic"]["params"], dtype=float), where
        folder = self.folder(mode, v)
        origin = read_result_folder(folder)
        where = {"folder": f"results/sweep_paper/cases/{folder.name}",
                 "criterion": origin.criterion}  # fmt: skip
        return np.asarray(origin.params, dtype=float), where


def _relative(path: Path) -> str:
    """``path`` relative to the checkout when it is inside it."""
    try:
        return str(path.resolve().relative_to(ROOT))
    except ValueError:
        return str(path)


def paper_quartic(rungs, mode: str, v: float, origins: QuarticOrigins) -> tuple[Any, Any, dict]:
    """The case's quartic optimum (:class:`QuarticOrigins`) polished on the paper's
    grid (even instants, as the rest of the toolkit has it): ``(result, problem,
    case)``, ``case`` a new case record with its ``paper`` and ``quartic`` entries."""
    from armswing.config import apply_overrides
    from armswing.gait.search.solve import solve

    case: dict[str, Any] = {"mode": mode, "speed": v, "finished": False}
    clock = time.perf_counter()
    paper_problem = rungs.problem(0)
    if paper_problem.spacing != "even":
        from armswing.gait.nlp.problem import GaitProblem

        paper_problem = GaitProblem(apply_overrides(paper_problem.config, {"grid.spacing": "even"}))
    params, case["quartic_source"] = origins.get(mode, v)
    paper = solve(paper_problem, speed=v, starts=0, initial_guesses=[params])
    case["paper"] = _rung_record(0, paper, paper_problem, time.perf_counter() - clock)
    case["quartic"] = _gait_record(paper, paper_problem)
    _log(f"{mode} {v:g} quartic (paper grid): {paper.criterion:.6g} {paper.success}", "")
    return paper, paper_problem, case


def solve_case(rungs, base, mode: str, v: float, max_knots: int, origins: QuarticOrigins,
               steps: list[int] | None = None,
               save: Callable[[dict], None] | None = None,
               unfinished: dict | None = None) -> dict:  # fmt: skip
    """One case: its quartic optimum at ``v`` (``origins``) polished on the
    paper's grid, then the ladder up to ``max_knots`` (stopping at convergence):
    the rungs ``steps`` that are at most ``max_knots`` (by default ``1, 3, 7, …``).

    ``save`` is called with the unfinished case after each rung of the climb (its
    ``climb_so_far``: K, criterion, success, solve time; and ``climb_kept``, each rung
    the climb kept, :func:`armswing.gait.ladder.ladder.saved_rung`), so that a run stopped on
    the way keeps what it measured; and after each rung of the common phase (its
    ``common_kept``, the phase's rungs so far); and, while a rung of the climb is in
    its trust region, after each solve there (its ``climb_unfinished``,
    :func:`armswing.gait.ladder.unfinished.saved_unfinished`); and, while a rung of the common
    phase is being solved, after each of its starts and each solve of its rescue's
    trust region (its ``common_unfinished``, :func:`armswing.gait.ladder.unfinished.saved_common`).
    ``unfinished``, such a case, is gone on with from its last kept rung (and that
    rung's trust region), and its common phase from the rungs it kept (and the starts
    of the rung it was stopped in)."""
    from armswing.config import apply_overrides
    from armswing.gait.ladder.ladder import (
        CommonStop,
        climb_ladder,
        ladder_knots,
        restored_rung,
        saved_rung,
        stale_climb,
    )
    from armswing.gait.ladder.unfinished import (
        restored_common,
        restored_unfinished,
        saved_common,
        saved_unfinished,
    )

    clock = time.perf_counter()
    paper, paper_problem, case = paper_quartic(rungs, mode, v, origins)
    if not paper.success:
        case.update(finished=True, stopped="the quartic optimum is not a gait here")
        return case
    kept = list((unfinished or {}).get("climb_kept", []))
    resume = [restored_rung(d, rungs, v) for d in kept]
    if stale_climb(resume, paper):  # (with its common phase)
        _log(f"{mode} {v:g}: the stored climb starts from a quartic at "
             f"{resume[0].result.criterion:.6g}, outside the basin of the quartic's "
             f"{paper.criterion:.6g}; climbing again", "")  # fmt: skip
        resume = []
    if resume:
        case["climb_so_far"] = [r for r in unfinished.get("climb_so_far", [])
                                if r["knots"] <= resume[-1].knots]  # fmt: skip
        case["climb_kept"] = kept
        _log(f"{mode} {v:g}: going on from the stored climb at K = {resume[-1].knots} "
             f"({resume[-1].result.criterion:.6g})", "")  # fmt: skip
    stopped_rung = (unfinished or {}).get("climb_unfinished") if resume else None
    in_progress = None if stopped_rung is None else restored_unfinished(stopped_rung, rungs, v)
    if in_progress is not None:
        case["climb_unfinished"] = stopped_rung
    common_kept = list((unfinished or {}).get("common_kept", [])) if resume else []
    common_done = [restored_rung(d, rungs, v) for d in common_kept]
    if common_done:
        case["common_kept"] = common_kept
        _log(f"{mode} {v:g}: the stored common phase has K = "
             f"{', '.join(str(r.knots) for r in common_done)}", "")  # fmt: skip
    common_stopped = (unfinished or {}).get("common_unfinished") if resume else None
    common_rung = None if common_stopped is None else restored_common(common_stopped, rungs, v)
    if common_rung is not None:
        case["common_unfinished"] = common_stopped
        _log(f"{mode} {v:g}: the stored common phase was stopped in K = {common_rung.knots} "
             f"after {len(common_rung.starts)} start(s)"
             + (f" and {common_rung.solved} solve(s) of its trust region"
                if common_rung.centre is not None else ""), "")  # fmt: skip

    def report(knots: int, result) -> None:
        _log(f"{mode} {v:g} climb K={knots}: {result.criterion:.6g} {result.success} "
             f"({result.solve_time_total_s:.1f} s)", "")  # fmt: skip
        if resume and knots <= resume[-1].knots:
            return  # (the quartic: the stored climb has it)
        case.setdefault("climb_so_far", []).append({
            "knots": knots, "criterion": result.criterion, "success": bool(result.success),
            "solve_time_s": result.solve_time_total_s,
        })  # fmt: skip
        if save is not None:
            save(case)

    def keep(step) -> None:
        case.setdefault("climb_kept", []).append(saved_rung(step))
        case.pop("climb_unfinished", None)
        if save is not None:
            save(case)

    def keep_unfinished(rung) -> None:
        case["climb_unfinished"] = saved_unfinished(rung)
        if save is not None:
            save(case)

    def keep_common(out) -> None:
        case["common_kept"] = [saved_rung(r) for r in out]
        case.pop("common_unfinished", None)
        if save is not None:
            save(case)

    def keep_common_unfinished(rung) -> None:
        case["common_unfinished"] = saved_common(rung)
        if save is not None:
            save(case)

    cfg = apply_overrides(base, {"speed": v})
    stop = CommonStop(CONVERGED_PCT)
    knots = ladder_knots(max_knots) if not steps else [k for k in steps if k <= max_knots]
    ladder = climb_ladder(cfg, knots, start=paper, log=_log, rung=report,
                          stop=stop, rungs=rungs, climbed=keep, resume=resume,
                          common_done=common_done, common_solved=keep_common,
                          unfinished=keep_unfinished, resume_rung=in_progress,
                          common_unfinished=keep_common_unfinished,
                          resume_common=common_rung)  # fmt: skip
    for key in ("climb_so_far", "climb_kept", "climb_unfinished", "common_kept",
                "common_unfinished"):  # fmt: skip
        case.pop(key, None)
    case["climb"] = [_rung_record(r.knots, r.result, r.problem, r.time_s, r.start, check=False)
                     for r in ladder.climb]  # fmt: skip
    case["rungs"] = [_rung_record(r.knots, r.result, r.problem, r.time_s, r.start)
                     for r in ladder.rungs]  # fmt: skip
    case["rises"] = [ladder.rungs[i].knots for i in ladder.rises]
    if ladder.failed is not None:
        f = ladder.failed
        case["failed"] = _rung_record(f.knots, f.result, f.problem, f.time_s, f.start, check=False)
    good = [r for r in ladder.rungs if r.result.success]
    if good:
        case["converged"] = _gait_record(good[-1].result, good[-1].problem)
    crit = [r.result.criterion for r in good]
    last = _drop(crit[-2], crit[-1]) if len(crit) >= 2 else None
    case["last_drop_pct"] = last
    if ladder.failed is not None:
        f = ladder.failed
        why = f.result.starts[f.result.best_start].reason if f.result.starts else f.result.status
        stopped = f"K = {f.knots} found no feasible optimum ({why})"
    elif last is not None and 0 <= last < CONVERGED_PCT:
        stopped = f"converged: {last:.2f} % < {CONVERGED_PCT} %"
    elif len(ladder.climb) - 1 == len(knots):
        stopped = f"K = {max_knots} reached before convergence (last drop {last:.2f} %)"
    else:
        stopped = (f"the climb's drop was below {CONVERGED_PCT} % but on the common "
                   f"problem the last drop is {last:.2f} %")  # fmt: skip
    if case["rises"]:
        stopped += "; rose at K = " + ", ".join(str(k) for k in case["rises"])
    low = _below_last([(r.knots, r.result.criterion) for r in good])
    if low is not None:  # not converged: a lower rung below the last
        stopped = (f"not converged: K = {low[0]} gave {low[1]:.6g}, "
                   f"below the last rung's {crit[-1]:.6g} ({stopped})")  # fmt: skip
    case.update(finished=True, stopped=stopped, wall_s=time.perf_counter() - clock)
    return case


def compute(args: argparse.Namespace) -> int:
    from armswing.cli_common import set_overrides
    from armswing.config import apply_overrides, load_config
    from armswing.gait.ladder.ladder import ResumeError, Rungs

    modes = args.modes.split(",")
    speeds = [float(v) for v in args.speeds.split(",")]
    path = Path(args.data)
    meta = {
        "commit": _commit(),
        "started": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
        "build": args.build,
        "converged_pct": CONVERGED_PCT,
        "max_knots": args.max_knots,
        "rungs": args.rungs,
        "max_wall_time": args.max_wall_time,
        "modes": modes,
        "speeds": speeds,
        "cpus": os.cpu_count(),
        "settings": set_overrides(args.sets),
    }
    data: dict[str, Any] = {"meta": meta, "cases": []}
    if path.is_file() and args.resume:
        data = json.loads(path.read_text(encoding="utf-8"))
    knots_of = _knots_per_mode(args, modes)
    reuse = json.loads(Path(args.reuse).read_text(encoding="utf-8"))["cases"] if args.reuse else []

    def settled(mode: str, v: float) -> bool:  # finished, and not to be extended
        return any(c["mode"] == mode and c["speed"] == v and c.get("finished")
                   and not (args.extend and _unconverged(c, knots_of[mode]))
                   for c in data["cases"])  # fmt: skip

    def copied(mode: str, v: float) -> list[dict]:
        return [c for c in reuse if c["mode"] == mode and c["speed"] == v and c.get("finished")]

    try:  # every quartic the run needs is there before the first solve
        stored = Path(args.quartic_from) if args.quartic_from else None
        origins = QuarticOrigins(Path(args.sweep), stored)
        for v in speeds:
            for mode in modes:
                if not settled(mode, v) and not copied(mode, v):
                    origins.check(mode, v)
    except QuarticMissingError as exc:
        print(f"make_parametrization: error: {exc}", file=sys.stderr)
        return 2
    ladders: dict[str, tuple[Any, Any]] = {}
    for v in speeds:  # speed by speed, so that an interrupted run has whole speeds
        for mode in modes:
            if settled(mode, v):
                continue
            if mode not in ladders:
                base = load_config(ROOT / "configs" / f"{mode}_0.8.yaml")
                settings = {"solver.build": args.build, "solver.max_wall_time": args.max_wall_time,
                            **set_overrides(args.sets)}  # fmt: skip
                base = apply_overrides(base, settings)
                ladders[mode] = (base, Rungs(base))
            base, rungs = ladders[mode]
            done = copied(mode, v)
            if done:
                case = {**done[0], "reused": args.reuse}
            else:
                steps = [int(k) for k in args.rungs.split(",")] if args.rungs else None
                stamp = {"commit": meta["commit"], "build": meta["build"]}
                unfinished = next((c for c in data["cases"] if (c["mode"], c["speed"]) == (mode, v)
                                   and not c.get("finished")), None)  # fmt: skip
                try:
                    case = solve_case(rungs, base, mode, v, knots_of[mode], origins, steps,
                                      save=_keep_unfinished(data, path, stamp),
                                      unfinished=unfinished)  # fmt: skip
                except ResumeError as exc:
                    print(f"make_parametrization: error: {path}: the unfinished case {mode} "
                          f"{v:g} cannot be gone on with: {exc}", file=sys.stderr)  # fmt: skip
                    return 2
                case.update(stamp)
                rungs.forget_instants()
            data["cases"] = [c for c in data["cases"] if (c["mode"], c["speed"]) != (mode, v)]
            data["cases"].append(case)
            _log(f"{mode} {v:g}: {case['stopped']} ({case.get('wall_s', 0):.0f} s)", "")
            _save(data, path)
    data["meta"]["finished"] = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    _save(data, path)
    return 0


def _keep_unfinished(data: dict, path: Path, stamp: dict) -> Callable[[dict], None]:
    """A ``save`` for :func:`solve_case`: ``data`` written to ``path`` with the
    unfinished case (and ``stamp``: its commit and build) in place of any earlier one
    of its mode and speed."""

    def save(case: dict) -> None:
        key = (case["mode"], case["speed"])
        others = [c for c in data["cases"] if (c["mode"], c["speed"]) != key]
        _save({**data, "cases": [*others, {**case, **stamp}]}, path)

    return save


def _sweep_end(meta: dict, cases: list[dict]) -> str:
    """When the sweep's runs ended: "(unfinished)" while a case is unfinished, since
    ``meta["finished"]`` is the end of the last run, which may have solved a few
    cases only."""
    last = meta.get("finished")
    if last is None:
        return "(unfinished)"
    if any(not c.get("finished") for c in cases):
        return f"(unfinished; the last run ended {last})"
    return last


def _so_far(case: dict) -> str:
    """What an unfinished case's climb had reached when its run stopped."""
    climb = [r for r in case.get("climb_so_far", []) if r["success"]]
    if not climb:
        return "not finished"
    top = climb[-1]
    return (f"not finished: the climb had reached K = {top['knots']} "
            f"({top['criterion']:.6g}; not re-checked)")  # fmt: skip


def _unconverged(case: dict, top: int) -> bool:
    """The case reached its top rung, below ``top``, before converging."""
    return "reached before convergence" in case.get("stopped", "") and (
        case["rungs"][-1]["knots"] < top
    )


def _knots_per_mode(args: argparse.Namespace, modes: list[str]) -> dict[str, int]:
    """The top rung per mode: ``--max-knots``, or with ``--knots-from`` the largest K
    at which that mode's study cases ended."""
    if not args.knots_from:
        return dict.fromkeys(modes, args.max_knots)
    study = json.loads(Path(args.knots_from).read_text(encoding="utf-8"))
    out = {}
    for mode in modes:
        ks = [
            c["rungs"][-1]["knots"] for c in study["cases"] if c["mode"] == mode and c.get("rungs")
        ]
        out[mode] = max(ks, default=args.max_knots)
    return out


# --------------------------------------------------------------------------- report


def _final(case: dict) -> dict | None:
    """The last feasible rung of a case's reported (common-problem) sequence."""
    good = [r for r in case.get("rungs", []) if r["success"]]
    return good[-1] if good else None


def _below_last(rungs: list[tuple[int, float]]) -> tuple[int, float] | None:
    """The lowest of the feasible ``(K, criterion)`` rungs when it lies below the last
    (whose family contains it: the last is then only an upper bound), else None."""
    low = min(rungs, key=lambda r: r[1], default=None)
    return low if low is not None and low[1] < rungs[-1][1] else None


def _quadrature(cases: list[dict]) -> list[str]:
    """Lines of the page: each case's last feasible rung's criterion by adaptive
    quadrature (``armswing-verify``) against the reported one (the sum over the
    instants): whether the richer paths hide torque between the instants."""
    finals = [f for f in map(_final, cases) if f is not None and f.get("criterion_quad")]
    quad = [100.0 * (f["criterion_quad"] / f["criterion"] - 1.0) for f in finals]
    if not quad:
        return []
    return ["", "Each case's last feasible rung's criterion by adaptive quadrature "
            "(`armswing-verify`) against the reported one (the sum over the instants), "
            f"over the {len(quad)} cases that record it: {min(quad):+.1e} % to "
            f"{max(quad):+.1e} %."]  # fmt: skip


def _standing(case: dict) -> str:
    """Empty for a case that converged without a rise, else why its last rung is only an
    upper bound on the optimum of the top family (which contains every rung below)."""
    good = [r for r in case.get("rungs", []) if r["success"]]
    low = _below_last([(r["knots"], r["criterion"]) for r in good])
    if low is not None:
        return f"rose: K = {low[0]} gave {_num(low[1])}"
    if not case.get("stopped", "").startswith("converged"):
        return "not converged"
    return ""


def _rows(cases: list[dict], which: str) -> list[dict]:
    """Summary-like rows (mode, speed, criterion …) for the claims of
    ``make_reproduction``: ``which`` is "quartic" (the paper's grid) or "converged"."""
    rows = []
    for c in cases:
        r = c.get("paper") if which == "quartic" else _final(c)
        if r is None or not r["success"]:
            continue
        share = 100.0 * r["criterion_arms"] / r["criterion"] if r["criterion"] else None
        rows.append({
            "case_id": f"{c['mode']}_v{c['speed']:.2f}", "mode": c["mode"],
            "speed": c["speed"], "criterion": r["criterion"],
            "criterion_arms": r["criterion_arms"], "arms_share_pct": share,
            "success": r["success"],
        })  # fmt: skip
    return rows


def _claims(rows: list[dict]) -> list:
    import make_reproduction as mr

    sweep = mr.Sweep("parametrization", Path("/nonexistent"), {"cases": rows})
    return mr.paper_claims(sweep)


def _claims_table(quart: list, conv: list) -> list[str]:
    out = ["| # | claim | quartic | converged | changes? |", "| --- | --- | --- | --- | --- |"]
    for i, (a, b) in enumerate(zip(quart, conv, strict=True), start=1):
        change = "no" if a.holds == b.holds else "**yes**"
        out.append(f"| {i} | {a.title} | {a.verdict()} | {b.verdict()} | {change} |")
    out.append("")
    for i, (a, b) in enumerate(zip(quart, conv, strict=True), start=1):
        out += [f"- ({i}) quartic: {a.facts}.", f"  converged: {b.facts}."]
    return out


def _figure(case: dict, folder: Path) -> str | None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if "converged" not in case or "quartic" not in case:
        return None
    q4, qc = case["quartic"], case["converged"]
    n = len(q4["q"][0])
    fig, axes = plt.subplots(2, 1, figsize=(8, 7), sharex=True)
    colors = plt.cm.tab10(np.arange(n))
    for label, g, style in (("quartic", q4, "--"), (f"K = {g_k(case)}", qc, "-")):
        t = np.asarray(g["t"]) / g["period"]
        q, tau = np.asarray(g["q"]), np.asarray(g["tau"])
        for j in range(n):
            axes[0].plot(t, q[:, j], style, color=colors[j], lw=1.2,
                         label=f"q{j + 1}" if style == "-" else None)  # fmt: skip
            axes[1].plot(t, tau[:, j], style, color=colors[j], lw=1.2)
        axes[1].plot([], [], style, color="k", label=label)
    axes[0].set_ylabel("absolute angle (rad)")
    axes[1].set_ylabel("torque (N·m)")
    axes[1].set_xlabel("t / T")
    axes[0].legend(ncol=4, fontsize=7)
    axes[1].legend(fontsize=8)
    fig.suptitle(f"{case['mode']} at {case['speed']:g} m/s: quartic, C = {q4['criterion']:.4g} "
                 f"(dashed); K = {g_k(case)}, C = {qc['criterion']:.4g} (solid)")  # fmt: skip
    fig.tight_layout()
    name = f"parametrization_{case['mode']}_{case['speed']:.1f}.png"
    folder.mkdir(parents=True, exist_ok=True)
    fig.savefig(folder / name, dpi=90)
    plt.close(fig)
    return name


def _sweep_figure(cases: list[dict], folder: Path, name: str) -> str | None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.5))
    drawn = False
    for mode, color in (("swing", "C0"), ("held", "C1"), ("bound", "C2")):
        cs = sorted((c for c in cases if c["mode"] == mode), key=lambda c: c["speed"])
        q = [(c["speed"], c["paper"]["criterion"]) for c in cs if c.get("paper", {}).get("success")]
        k = [(c["speed"], _final(c)["criterion"]) for c in cs if _final(c) is not None]
        if q:
            ax.plot(*zip(*q, strict=True), "--o", color=color, ms=3, label=f"{mode}, quartic")
            drawn = True
        if k:
            ax.plot(*zip(*k, strict=True), "-s", color=color, ms=3, label=f"{mode}, converged")
    if not drawn:
        plt.close(fig)
        return None
    ax.set_xlabel("V (m/s)")
    ax.set_ylabel("criterion (N²·m·s)")
    ax.set_yscale("log")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    folder.mkdir(parents=True, exist_ok=True)
    fig.savefig(folder / name, dpi=90)
    plt.close(fig)
    return name


def g_k(case: dict) -> int:
    """K of the stored converged gait (the figure's)."""
    paths = case.get("converged", {}).get("paths") or {}
    return int(paths.get("knots", 0))


def _num(v: Any, fmt: str = ".4g") -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    return format(v, fmt)


def _cell(r: dict | None) -> str:
    if r is None:
        return ""
    if not r["success"]:
        return f"({_num(r['criterion'])}, infeasible)"
    bad = r.get("verify_failures")
    return _num(r["criterion"]) + (f" (verify: {', '.join(bad)})" if bad else "")


#: how the study's text names each shipped family's knots and grid spacing
KNOT_TEXT = {
    "bspline": "evenly spaced interior knots",
    "graded": "interior knots at `s = (1 - cos πu) / 2` of evenly spaced `u` (clustered "
    "toward both ends of the step, where the optimal gaits bend hardest, just before "
    "the impact)",
}
INSTANT_TEXT = {
    "even": "",
    "graded": " The instants are graded the same way (`grid.spacing: graded`: the "
    "quadrature rule applied in `u`), so every knot is an instant and each knot span has "
    "as many instants as any other.",
}


def edition(meta: dict) -> tuple[str, str]:
    """The path family and grid spacing of a data file (``--set`` of its compute)."""
    settings = meta.get("settings") or {}
    return settings.get("paths.family", "bspline"), settings.get("grid.spacing", "even")


def edition_text(meta: dict) -> str:
    family, spacing = edition(meta)
    knots = "graded knots" if family == "graded" else "even knots"
    return f"`{family}` family ({knots}) on {spacing} instants"


def _intro(meta: dict, cases: list[dict]) -> list[str]:
    from armswing.gait.ladder.ladder import FIRST_RUNG_RISE, ladder_knots

    family, spacing = edition(meta)
    top = int(meta["max_knots"])
    samples = max((c["rungs"][-1]["samples"] for c in cases if c.get("rungs")), default=0)
    values = {
        "{pct:g}": f"{meta['converged_pct']:g}",
        "{first_rise:g}": f"{100.0 * FIRST_RUNG_RISE:g}",
        "{family}": family,
        "{knot_text}": KNOT_TEXT[family],
        "{instant_text}": INSTANT_TEXT[spacing],
        "{top_samples}": str(samples),
        "{top_k}": str(top),
        "{rung_list}": ", ".join(map(str, ladder_knots(top))),
    }
    out = []
    for line in INTRO:
        for key, value in values.items():
            line = line.replace(key, value)
        out.append(line)
    return out


def _top(case: dict) -> dict | None:
    return case["rungs"][-1] if case.get("rungs") else None


INTRO = [
    "The paper writes every joint angle as one 4th-order polynomial in time over "
    "the step, fixed by five boundary values: the start and end configurations and "
    "velocities (tied together by the impact and the relabelling) and the "
    "mid-step configuration. The single-support robot is fully actuated, so any "
    "smooth path is feasible dynamically; the restriction to 22 numbers (16 "
    "for bound) is a modelling choice. This page measures what it costs.",
    "",
    "## The richer family",
    "",
    "`paths: {family: {family}, knots: K}` keeps the quartic through the same five "
    "values and adds, per joint, `K` corrections (`K + degree - 4` in general): "
    "degree-4 B-splines on `K` {knot_text}, combined so that each "
    "vanishes with its first derivative at the start and end of the step and "
    "vanishes at mid-step. The boundary values, so the impact, relabelling and "
    "periodicity, are those of the quartic whatever the corrections; with `K = 0` "
    "the family is the quartic, and every family contains it. We chose this form "
    "(the quartic plus local corrections) over a free B-spline basis whose "
    "coefficients are tied by the five conditions because the decision vector "
    "then only grows: the quartic's optimum is a point of every richer family "
    "(corrections zero), and old result files keep their meaning. Local support "
    "keeps each instant depending on at most `degree + 2` corrections per joint "
    "(the NLP's Jacobian sparsity is in docs/performance.md).{instant_text}",
    "",
    "## The ladder, on one problem",
    "",
    "Criteria of different problems are not comparable: an optimum on a finer grid "
    "may be higher (its quadrature and its constraints differ). Every rung of a "
    "case is therefore solved on the same problem: the grid the top rung needs "
    "(`paths.span_intervals` = 8 intervals per knot span; {top_samples} instants for "
    "K = {top_k}) "
    "and the same constraint-only instants (below). The quartic optimum of the "
    "thorough paper sweep (docs/reproduction.md) is polished on the paper's own "
    'grid (51 instants; the column "quartic" below, what the rest of the toolkit '
    "reports), then solved again on the ladder's grid (K = 0; when it comes out "
    "there infeasible or more than {first_rise:g} % above the quartic optimum, also "
    "from its point alone and in a trust region around it, the lowest feasible "
    "kept); each next rung "
    "(K = {rung_list}) starts from the one below, laid in exactly (the knot sets "
    "nest, K → 2K + 1, so the previous optimum is a point of the richer family). "
    "So the criterion cannot rise from one rung to the next unless IPOPT leaves "
    'its start\'s basin; when that happens the page says so ("rose at").',
    "",
    "Rules broken between the instants: after each solve the path constraints are "
    "re-checked on the verification grid (20 times denser); where one is broken, "
    "the dense instants where the violation is above half the tolerance "
    "become constraint-only instants (every path rule, no quadrature "
    "weight: `GaitProblem(constraint_instants=…)`, armswing/gait/search/between.py), the "
    "worst first and each at least an eighth of its interval of the grid from the "
    "others and from the grid's instants, since neighbouring ones give nearly "
    "dependent rows (before commit `67fac91`, every such instant), and "
    "the rung is solved again from its optimum, until the re-check passes. A "
    "rung that needed instants the rungs below lacked makes those rungs be "
    "solved again with them (from the rung below and from their own optimum, the "
    "lower feasible kept; the quartic, which has no rung below, from more starts "
    "around its own optimum when it comes out more than {first_rise:g} % above it), so the "
    "reported sequence is on one problem. A case has "
    "converged when one refinement lowers the criterion by less than "
    "{pct:g} %.",
    "",
]


def report(args: argparse.Namespace) -> int:
    from armswing.gait.ladder.ladder import ladder_knots

    data = json.loads(Path(args.data).read_text(encoding="utf-8"))
    cases = sorted(data["cases"], key=lambda c: (c["mode"], c["speed"]))
    meta = data["meta"]
    figs = Path(args.figures)
    seen = {r["knots"] for c in cases for r in c.get("rungs", [])}
    ks = sorted({0, *ladder_knots(meta["max_knots"]), *seen})
    out = [
        "# Beyond the paper's quartic paths: what the parametrization costs",
        "",
        "<!-- generated by scripts/make_parametrization.py report from "
        "docs/data/parametrization.json; do not edit by hand -->",
        "",
        *_intro(meta, cases),
        f"Computed at commit `{meta['commit']}`, {meta['started']} to "
        f"{meta.get('finished', '(unfinished)')}{_recomputed(meta, cases)}, "
        f"`solver.build: {meta['build']}`, "
        f"IPOPT's wall-time limit {meta.get('max_wall_time', 120):g} s per solve, on a "
        f"machine with {meta['cpus']} cores shared with other jobs. Every gait "
        "passed the validity rules of the search (`success`) and `armswing-verify`'s "
        "checks without simulation (dense re-check, cyclicity, record, criterion) "
        "unless the table says otherwise.",
        "",
        *[f"{note}\n" for note in meta.get("notes", [])],
        "## Criterion against K",
        "",
    ]
    header = ("| mode | V (m/s) | quartic (51 instants) | "
              + " | ".join(f"K = {k}" for k in ks)
              + " | instants | constraint-only instants | stopped because |")  # fmt: skip
    out += [header, "|" + " --- |" * (len(ks) + 6)]
    for c in cases:
        by_k = {r["knots"]: r for r in c.get("rungs", [])}
        if c.get("failed"):
            by_k.setdefault(c["failed"]["knots"], c["failed"])
        top = _top(c)
        cells = [_cell(by_k.get(k)) for k in ks]
        stopped = c.get("stopped") or _so_far(c)
        if "reached before convergence" in stopped and top is not None:
            stopped += f"; K = {2 * top['knots'] + 1} not computed (out of time)"
        out.append(
            f"| {c['mode']} | {c['speed']:g} | {_cell(c.get('paper'))} | " + " | ".join(cells)
            + f" | {top['samples'] if top else '-'} | "
            f"{top['constraint_instants'] if top else '-'} | {stopped} |"
        )  # fmt: skip
    out += [
        "",
        "Criterion in N²·m·s. The K columns are all on the case's ladder grid "
        "(instants) with its constraint-only instants; empty: not computed (converged "
        "earlier). A rung in parentheses found no feasible optimum (the climb "
        "stopped there; it is not part of the sequence).",
        "",
        "## What the quartic costs",
        "",
        "| mode | V (m/s) | quartic | converged (K) | quartic above converged | "
        "arms' share quartic → converged | step length (m) quartic → converged |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    costs: dict[str, list[float]] = {}
    for c in cases:
        r0, rf = c.get("paper"), _final(c)
        if rf is None or r0 is None or not r0["success"]:
            out.append(f"| {c['mode']} | {c['speed']:g} | {_cell(r0)} | - | - | - | - |")
            continue
        cost = 100.0 * (r0["criterion"] / rf["criterion"] - 1.0)
        standing = _standing(c)
        if not standing:
            costs.setdefault(c["mode"], []).append(100.0 * (1 - rf["criterion"] / r0["criterion"]))
        s0 = 100.0 * r0["criterion_arms"] / r0["criterion"]
        sf = 100.0 * rf["criterion_arms"] / rf["criterion"]
        d0 = c["quartic"]["step_length"]
        df = c.get("converged", c["quartic"])["step_length"]
        out.append(
            f"| {c['mode']} | {c['speed']:g} | {_num(r0['criterion'])} | "
            f"{_num(rf['criterion'])} ({rf['knots']}{'; ' + standing if standing else ''}) | "
            f"{cost:+.1f} % | {s0:.1f} % → {sf:.1f} % | {d0:.3f} → {df:.3f} |"
        )
    out += ["", "The last feasible rung of each case; where it says \"rose\" or \"not "
            "converged\", that rung is only an upper bound on the optimum of its family "
            "(which contains every rung below it, so \"rose\" names a lower gait of the "
            "same family that IPOPT did not keep). Share of each mode's quartic criterion "
            "that the restriction costs (1 - converged / quartic, the quartic on the "
            "paper's grid), over the cases that converged without a rise:", ""]  # fmt: skip
    for mode in sorted({c["mode"] for c in cases}):
        vals = costs.get(mode, [])
        if vals:
            out.append(f"- {mode}: {min(vals):.1f} % to {max(vals):.1f} % over "
                       f"{len(vals)} speed(s)")  # fmt: skip
        else:
            out.append(f"- {mode}: no case converged without a rise")
    grid_effect = [
        100.0 * (c["rungs"][0]["criterion"] / c["paper"]["criterion"] - 1.0)
        for c in cases if c.get("rungs") and c["rungs"][0]["success"] and c.get("paper")
    ]  # fmt: skip
    if grid_effect:
        out += ["", "The quartic on the ladder's grid against the paper's grid (the finer "
                "grid's quadrature and constraints): "
                f"{min(grid_effect):+.2f} % to {max(grid_effect):+.2f} %."]  # fmt: skip
    out += _quadrature(cases)
    rose = [c for c in cases if c.get("rises")]
    out += ["", "Rungs whose criterion rose above the rung below (IPOPT left its "
            "start's basin from every start): "
            + (", ".join(f"{c['mode']} {c['speed']:g} at K = {c['rises']}" for c in rose)
               or "none") + "."]  # fmt: skip
    out += [
        "",
        "## The paper's claims, quartic against converged",
        "",
        "The five claims of docs/reproduction.md, decided by the same rules "
        "(scripts/make_reproduction.py) on the speeds computed here only "
        f"({', '.join(f'{v:g}' for v in meta['speeds'])} m/s), once on the quartic "
        "optima and once on the converged ones (each case's last feasible rung: an "
        "upper bound where the table above says rose or not converged). Claim 5's "
        "shoulder-torque peaks are not part of the rule and are left out.",
        "",
    ]
    out += _claims_table(_claims(_rows(cases, "quartic")), _claims(_rows(cases, "converged")))
    out += ["", "## The gaits, quartic and converged", ""]
    for c in cases:
        name = _figure(c, figs)
        if name:
            out += [f"![{c['mode']} {c['speed']:g} m/s](figures/{name})", ""]
    out += _previous_section(args, meta, cases)
    out += _sweep_sections(args.sweep_data, figs, meta)
    out += [
        "## Solve time per K",
        "",
        "| mode | V (m/s) | K | instants | constraint-only instants | corrections per joint "
        "| start | IPOPT iterations | solve time (s) |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for c in cases:
        for r in c.get("climb", [])[1:]:
            out.append(f"| {c['mode']} | {c['speed']:g} | {r['knots']} | {r['samples']} | "
                       f"{r['constraint_instants']} | {r['extra']} | previous rung (climb) | "
                       f"{r['iterations']} | {r['solve_time_s']:.2f} |")  # fmt: skip
    out += [
        "",
        "The climb's solves (each rung from the one below, on the ladder's grid; with "
        "constraint generation, the iterations and time are those of the last solve, "
        "the time of all its starts). Times exclude building the NLP's graph (once "
        "per mode, K and set of constraint-only instants).",
        "",
    ]
    missing = [f"{m} {v:g}" for m in meta["modes"] for v in meta["speeds"]
               if not any(c["mode"] == m and c["speed"] == v and c.get("finished")
                          for c in cases)]  # fmt: skip
    if missing:
        out += ["## Not computed", "", "These cases did not finish in the time we had: "
                + ", ".join(missing) + ".", ""]  # fmt: skip
    text = "\n".join(out)
    Path(args.md).write_text(text, encoding="utf-8")
    print(f"wrote {args.md}")
    return 0


def _recomputed(meta: dict, cases: list[dict]) -> str:
    """Which cases were computed again at a later commit (their own ``commit``), and
    with which build where it is not the run's: `` (…)``, or "" when none was."""
    parts = _later_commits(meta, cases, "computed again")
    return f" ({'; '.join(parts)})" if parts else ""


def _later_commits(meta: dict, cases: list[dict], verb: str) -> list[str]:
    """One phrase per later commit (and build, where it is not the run's) that
    computed some of ``cases``: "held 1.1 ``verb`` at commit `…`"."""
    later: dict[tuple[str, str], list[str]] = {}
    for c in cases:
        commit, build = c.get("commit", meta["commit"]), c.get("build", meta["build"])
        if commit != meta["commit"]:
            later.setdefault((commit, build), []).append(f"{c['mode']} {c['speed']:g}")
    return [
        f"{', '.join(names)} {verb} at commit `{commit}`"
        + (f" with `solver.build: {build}`" if build != meta["build"] else "")
        for (commit, build), names in later.items()
    ]  # fmt: skip


def _rungs_note(meta: dict, cases: list[dict]) -> str:
    """How the sweep's own cases climbed, when ``--rungs`` chose the rungs."""
    if not meta.get("rungs"):
        return ""
    steps = [int(k) for k in str(meta["rungs"]).split(",")]
    reused = sorted({tuple(r["knots"] for r in c["rungs"]) for c in cases
                     if c.get("reused") and c.get("rungs")})  # fmt: skip
    text = f", with the rungs K = {', '.join(map(str, steps))} only above the quartic"
    if len(steps) >= 2:
        text += f", so the last refinement is K = {steps[-2]} → {steps[-1]}"
    if reused:
        text += (" (the study's cases, copied here, climbed K = "
                 + "; ".join(", ".join(map(str, k[1:])) for k in reused) + ")")  # fmt: skip
    return text


def _copied_note(meta: dict, cases: list[dict]) -> str:
    """Which of a sweep's cases are the study's, copied (``--reuse``), when the
    rungs were not chosen (:func:`_rungs_note` says it then)."""
    copied = [f"{c['mode']} {c['speed']:g}" for c in cases if c.get("reused")]
    if not copied or meta.get("rungs"):
        return ""
    names = ", ".join(copied)
    return f"; {len(copied)} of its {len(cases)} cases are the study's, copied ({names})"


def _previous_section(args: argparse.Namespace, meta: dict, cases: list[dict]) -> list[str]:
    """This edition's ladders beside an earlier edition's (another family or spacing)
    on the same cases, when ``--previous-data`` names one."""
    path = Path(args.previous_data) if args.previous_data else None
    if path is None or not path.is_file():
        return []
    old = json.loads(path.read_text(encoding="utf-8"))
    if edition(old["meta"]) == edition(meta):
        return []
    before = {(c["mode"], c["speed"]): c for c in old["cases"]}
    out = [
        f"## Against the previous edition ({edition_text(old['meta'])})",
        "",
        f"The same cases with the {edition_text(old['meta'])} (commit "
        f"`{old['meta']['commit']}`, top rung K = {old['meta']['max_knots']}) against this "
        f"page's {edition_text(meta)}: the last rung, its criterion and the drop of the "
        "last refinement.",
        "",
        "| mode | V (m/s) | previous: K | criterion | last drop | this edition: K | "
        "criterion | last drop |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for c in cases:
        b = before.get((c["mode"], c["speed"]))
        if b is None:
            continue
        cells = []
        for case in (b, c):
            f, drop = _final(case), case.get("last_drop_pct")
            cells += [str(f["knots"]) if f else "-", _num(f["criterion"]) if f else "-",
                      f"{drop:.2f} %" if drop is not None else "-"]  # fmt: skip
        out.append(f"| {c['mode']} | {c['speed']:g} | " + " | ".join(cells) + " |")
    return [*out, ""]


def _sweep_sections(paths: list[str], figs: Path, study: dict) -> list[str]:
    """A section per sweep data file of ``paths`` that exists, this page's edition
    first (:func:`_sweep_section`)."""
    found = [json.loads(Path(p).read_text(encoding="utf-8")) for p in paths if Path(p).is_file()]
    if not found:
        return ["## The sweep over the paper's speeds", "",
                "Not computed: there was no time for it in this session.", ""]  # fmt: skip
    found.sort(key=lambda d: edition(d["meta"]) != edition(study))
    current = edition(found[0]["meta"]) == edition(study)
    out: list[str] = []
    for i, data in enumerate(found):
        name = "parametrization_sweep.png" if i == 0 else f"parametrization_sweep_{i}.png"
        out += _sweep_section(data, figs, study, current, name)
    return out


def _sweep_section(data: dict, figs: Path, study: dict, current: bool, figure: str) -> list[str]:
    """The sweep over the paper's speeds with the converged family of ``data``;
    ``current``: a sweep of the study's own edition is on the page too."""
    cases = sorted(data["cases"], key=lambda c: (c["mode"], c["speed"]))
    meta = data["meta"]
    top_k: dict[str, int] = {}
    for c in cases:
        for r in c.get("rungs", []):
            top_k[c["mode"]] = max(top_k.get(c["mode"], 0), r["knots"])
    tops = ", ".join(f"{m}: K = {k}" for m, k in sorted(top_k.items()))
    ended = "the K at which its study cases ended"
    caveat, title = [], "## The sweep over the paper's speeds"
    if edition(meta) != edition(study):
        ended = "the K at which the previous edition's study cases ended"
        title += ", previous edition"
        rest = (
            "the sweep with this page's family is the one above, so far as it was computed"
            if current
            else "the sweep with this page's family was not computed in the time we had"
        )
        caveat = ["", f"This sweep is of the previous edition: the {edition_text(meta)}, "
                  f"not this page's {edition_text(study)}; {rest}."]  # fmt: skip
    own = [c for c in cases if not c.get("reused")]  # (a copied case keeps its study's commit)
    later = "".join(f"; {p}" for p in _later_commits(meta, own, "finished by a later run"))
    out = [
        title,
        "",
        f"Each mode climbs the ladder of the {edition_text(meta)}, from the thorough "
        f"sweep's quartic optimum, up to {ended} ({tops}), on one problem per case as above"
        + _rungs_note(meta, cases)
        + _copied_note(meta, cases)
        + f" (computed at commit `{meta['commit']}`, {meta['started']} to "
        f"{_sweep_end(meta, cases)}, `solver.build: {meta['build']}`{later}).",
        *caveat,
        "",
        "| mode | V (m/s) | quartic | converged (K) | quartic above converged | stopped because |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for c in cases:
        r0, rf = c.get("paper"), _final(c)
        if rf is None or r0 is None or not r0["success"]:
            out.append(f"| {c['mode']} | {c['speed']:g} | {_cell(r0)} | - | - | "
                       f"{c.get('stopped') or _so_far(c)} |")  # fmt: skip
            continue
        cost = 100.0 * (r0["criterion"] / rf["criterion"] - 1.0)
        flag = _standing(c)
        bound = "" if not flag else " (upper bound" + (f"; {flag})" if "rose" in flag else ")")
        out.append(f"| {c['mode']} | {c['speed']:g} | {_num(r0['criterion'])} | "
                   f"{_cell(rf)} ({rf['knots']}){bound} | {cost:+.1f} % | "
                   f"{c.get('stopped', '')} |")  # fmt: skip
    for c in cases:
        if not c.get("rises"):
            continue
        seq = ", ".join(f"K = {r['knots']}: {_num(r['criterion'])}" for r in c["rungs"])
        climb = ", ".join(f"K = {r['knots']}: {_num(r['criterion'])} "
                          f"({r['constraint_instants']} instants)" for r in c["climb"])  # fmt: skip
        good = [(r["knots"], r["criterion"]) for r in c["rungs"] if r["success"]]
        low = _below_last(good)
        value = ("The top rung is the lowest of them, so the value in the table stands."
                 if low is None else
                 f"The value in the table is the top rung's, above K = {low[0]}'s "
                 f"{_num(low[1])}: an upper bound, not a converged value.")  # fmt: skip
        out += ["", f"{c['mode']} at {c['speed']:g} m/s rose at K = "
                f"{', '.join(map(str, c['rises']))}: on the common problem "
                f"({c['rungs'][-1]['constraint_instants']} constraint-only instants) {seq}; "
                f"the climb, before the instants that later rungs needed: {climb}. "
                + value]  # fmt: skip
    out += _quadrature(cases)
    name = _sweep_figure(cases, figs, figure)
    if name:
        out += ["", f"![criterion against speed, quartic and converged](figures/{name})"]
    speeds = sorted({c["speed"] for c in cases})
    out += ["", "The five claims decided on every speed of this sweep "
            f"({', '.join(f'{v:g}' for v in speeds)} m/s):", ""]  # fmt: skip
    out += _claims_table(_claims(_rows(cases, "quartic")), _claims(_rows(cases, "converged")))
    missing = [f"{m} {v:g}" for m in meta["modes"] for v in meta["speeds"]
               if not any(c["mode"] == m and c["speed"] == v and c.get("finished")
                          for c in cases)]  # fmt: skip
    if missing:
        out += ["", "Not computed in the time we had: " + ", ".join(missing) + "."]
    return [*out, ""]


def main(argv: list[str] | None = None) -> int:
    from armswing.cli_common import add_set_option
    from armswing.config import BUILDS

    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = ap.add_subparsers(dest="command", required=True)
    c = sub.add_parser("compute", help="solve the study's cases")
    c.add_argument("--modes", default="swing,bound,held")
    c.add_argument("--speeds", default="0.4,0.8,1.2")
    c.add_argument("--max-knots", type=int, default=15)
    c.add_argument("--build", default="sx", choices=BUILDS)
    c.add_argument("--data", default=str(DATA))
    c.add_argument("--resume", action="store_true",
                   help="keep the finished cases of --data, and go on with an unfinished "
                        "one from the last rung its climb kept (and the trust region of "
                        "the rung after it) and the rungs and starts its common phase "
                        "kept")  # fmt: skip
    c.add_argument("--max-wall-time", type=float, default=300.0,
                   help="IPOPT's max_wall_time per solve (s)")  # fmt: skip
    c.add_argument("--sweep", default=str(ROOT / "results" / "sweep_paper"),
                   help="thorough paper sweep whose quartic optima start the ladders")  # fmt: skip
    c.add_argument("--quartic-from", default=None,
                   help="start from the quartic optima a study's data stored instead")  # fmt: skip
    c.add_argument("--knots-from", default=None,
                   help="a study's data: climb each mode to the K its cases ended at")  # fmt: skip
    c.add_argument("--reuse", default=None, help="copy the finished cases of this data file")
    c.add_argument("--rungs", default=None,
                   help="the rungs above the quartic, e.g. 7,15 (default 1, 3, 7, …)")  # fmt: skip
    c.add_argument("--extend", action="store_true",
                   help="with --resume: solve again, up to --max-knots, the cases that "
                        "reached a lower top rung before converging")  # fmt: skip
    add_set_option(c, "every case's configuration")
    r = sub.add_parser("report", help="write docs/parametrization.md from the data")
    r.add_argument("--data", default=str(DATA))
    r.add_argument("--md", default=str(MD))
    r.add_argument("--figures", default=str(FIGURES))
    r.add_argument("--sweep-data", nargs="+", default=[str(SWEEP_DATA), str(SWEEP_EVEN)],
                   help="the sweeps' data files (this edition's first)")  # fmt: skip
    r.add_argument("--previous-data", default=str(PREVIOUS_DATA),
                   help="an earlier edition's study data, shown beside this one's")  # fmt: skip
    args = ap.parse_args(argv)
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    return compute(args) if args.command == "compute" else report(args)


if __name__ == "__main__":
    sys.exit(main())
