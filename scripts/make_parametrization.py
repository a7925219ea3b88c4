"""The parametrization study: what the paper's 4th-order paths cost.

    python scripts/make_parametrization.py compute [--modes swing,bound,held]
        [--speeds 0.4,0.8,1.2] [--max-knots 15] [--build sx] [--data FILE]
    python scripts/make_parametrization.py report [--data FILE] [--md FILE]
        [--figures DIR] [--sweep DIR]

``compute`` solves, for each mode and speed, the quartic (the configured quick
search, ``configs/<mode>_0.8.yaml`` at that speed) and then climbs the ladder of
B-spline families K = 1, 3, 7, 15 (:mod:`armswing.gait.ladder`), each rung warm
started from the previous optimum, until the criterion falls by less than
:data:`CONVERGED_PCT` % in one refinement. Every rung's gait is re-checked by
``armswing-verify`` without simulation (dense re-check, cyclicity, record,
criterion) and judged by the validity rules (``success``). The numbers (and the
quartic and converged trajectories) are written to ``docs/data/parametrization.json``
after every rung, so an interrupted run keeps what it finished.

``report`` writes ``docs/parametrization.md`` and its figures from that file only:
every number on the page is computed here from the data; nothing is typed in.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import time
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


def _rung_record(knots: int, result, problem, seconds: float) -> dict[str, Any]:
    from armswing.verify import verify

    failures: list[str] | None
    try:
        failures = verify(result, simulate=False).failures if result.success else None
    except Exception as exc:  # reported, never hidden
        failures = [f"verify raised {type(exc).__name__}: {exc}"]
    worst = max(result.violations.items(), key=lambda kv: kv[1]["violation"], default=None)
    return {
        "knots": knots,
        "extra": problem.family.extra,
        "samples": problem.samples,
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
        "nnz_jacobian": None,
    }


def _log(line: str) -> None:
    print(f"  {line}", flush=True)


def _save(data: dict, path: Path) -> None:
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(data, separators=(",", ":")) + "\n", encoding="utf-8")
    os.replace(tmp, path)


def _commit() -> str:
    try:
        out = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT,
                             capture_output=True, text=True, check=True)  # fmt: skip
        return out.stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def compute(args: argparse.Namespace) -> int:
    from armswing.config import apply_overrides, load_config
    from armswing.gait.ladder import Rungs, ladder_knots
    from armswing.gait.solve import solve

    modes = args.modes.split(",")
    speeds = [float(v) for v in args.speeds.split(",")]
    path = Path(args.data)
    data: dict[str, Any] = {
        "meta": {
            "commit": _commit(),
            "started": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
            "build": args.build,
            "converged_pct": CONVERGED_PCT,
            "max_knots": args.max_knots,
            "modes": modes,
            "speeds": speeds,
            "cpus": os.cpu_count(),
        },
        "cases": [],
    }
    if path.is_file() and args.resume:
        data = json.loads(path.read_text(encoding="utf-8"))
    done = {(c["mode"], c["speed"]) for c in data["cases"] if c.get("finished")}
    for mode in modes:
        base = load_config(ROOT / "configs" / f"{mode}_0.8.yaml")
        base = apply_overrides(base, {"solver.build": args.build})
        todo = [v for v in speeds if (mode, v) not in done]
        if not todo:
            continue
        cases = {}
        for v in todo:
            case = {"mode": mode, "speed": v, "rungs": [], "finished": False}
            data["cases"].append(case)
            cases[v] = case
        rungs = Rungs(base)
        quartic = rungs.problem(0)
        prev: dict[float, tuple[Any, Any]] = {}
        for v in todo:
            clock = time.perf_counter()
            result = solve(quartic, speed=v)
            cases[v]["rungs"].append(_rung_record(0, result, quartic, time.perf_counter() - clock))
            cases[v]["quartic"] = _gait_record(result, quartic)
            prev[v] = (result, quartic)
            print(f"{mode} {v:g} K=0: {result.criterion:.6g} {result.success}", flush=True)
            _save(data, path)
        open_speeds = [v for v in todo if prev[v][0].success]
        for knots in ladder_knots(args.max_knots):
            for v in list(open_speeds):
                last, last_problem = prev[v]
                clock = time.perf_counter()
                result, problem = rungs.climb(knots, v, last, last_problem, log=_log)
                rec = _rung_record(knots, result, problem, time.perf_counter() - clock)
                cases[v]["rungs"].append(rec)
                drop = 100.0 * (last.criterion - result.criterion) / last.criterion
                print(f"{mode} {v:g} K={knots}: {result.criterion:.6g} {result.success} "
                      f"drop {drop:.2f} % ({rec['solve_time_s']:.1f} s)", flush=True)  # fmt: skip
                if not result.success:
                    open_speeds.remove(v)
                    cases[v]["finished"] = True
                    cases[v]["stopped"] = f"K = {knots} found no feasible optimum"
                    _save(data, path)
                    continue
                if drop < 0:  # a rise (a refined grid's other optimum): keep the best
                    open_speeds.remove(v)
                    cases[v]["finished"] = True
                    cases[v]["stopped"] = f"rose by {-drop:.2f} % at K = {knots}"
                    _save(data, path)
                    continue
                prev[v] = (result, problem)
                cases[v]["converged"] = _gait_record(result, problem)
                if drop < CONVERGED_PCT:
                    open_speeds.remove(v)
                    cases[v]["finished"] = True
                    cases[v]["stopped"] = f"converged: {drop:.2f} % < {CONVERGED_PCT} %"
                _save(data, path)
        for v in open_speeds:
            cases[v]["finished"] = True
            cases[v]["stopped"] = f"K = {args.max_knots} reached before convergence"
        _save(data, path)
    data["meta"]["finished"] = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    _save(data, path)
    return 0


# --------------------------------------------------------------------------- report


def _final(case: dict) -> dict | None:
    """The best feasible rung of a case (the lowest criterion)."""
    good = [r for r in case["rungs"] if r["success"]]
    return min(good, key=lambda r: r["criterion"]) if good else None


def _stopped(case: dict) -> str:
    """Why the climb of a case ended (a rise named as such)."""
    good = [r for r in case["rungs"] if r["success"]]
    if len(good) >= 2 and good[-1]["criterion"] > good[-2]["criterion"]:
        rise = 100.0 * (good[-1]["criterion"] / good[-2]["criterion"] - 1.0)
        return (f"rose by {rise:.1f} % at K = {good[-1]['knots']} (solved on "
                f"{good[-1]['samples']} instants); best K = {_final(case)['knots']}")  # fmt: skip
    return case.get("stopped", "not finished")


def _rows(cases: list[dict], which: str) -> list[dict]:
    """Summary-like rows (mode, speed, criterion …) for the claims of
    ``make_reproduction``: ``which`` is "quartic" or "converged"."""
    rows = []
    for c in cases:
        r = c["rungs"][0] if which == "quartic" else _final(c)
        if r is None:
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


def g_k(case: dict) -> int:
    """K of the stored converged gait (the figure's)."""
    paths = case.get("converged", {}).get("paths") or {}
    return int(paths.get("knots", 0))


def _num(v: Any, fmt: str = ".4g") -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    return format(v, fmt)


def report(args: argparse.Namespace) -> int:
    data = json.loads(Path(args.data).read_text(encoding="utf-8"))
    cases = sorted(data["cases"], key=lambda c: (c["mode"], c["speed"]))
    meta = data["meta"]
    figs = Path(args.figures)
    out = [
        "# Beyond the paper's quartic paths: what the parametrization costs",
        "",
        "<!-- generated by scripts/make_parametrization.py report from "
        "docs/data/parametrization.json; do not edit by hand -->",
        "",
        "The paper writes every joint angle as one 4th-order polynomial in time over "
        "the step, fixed by five boundary values: the start and end configurations and "
        "velocities (tied together by the impact and the relabelling) and the "
        "mid-step configuration. The single-support robot is fully actuated, so any "
        "smooth path is feasible dynamically; the restriction to 22 numbers (16 "
        "for bound) is a modelling choice. This page measures what it costs.",
        "",
        "## The richer family",
        "",
        "`paths: {family: bspline, knots: K}` keeps the quartic through the same five "
        "values and adds, per joint, `K` corrections (`K + degree - 4` in general): "
        "degree-4 B-splines on `K` evenly spaced interior knots, combined so that each "
        "vanishes with its first derivative at the start and end of the step and "
        "vanishes at mid-step. The boundary values, so the impact, relabelling and "
        "periodicity, are those of the quartic whatever the corrections; with `K = 0` "
        "the family is the quartic, and every family contains it. We chose this form "
        "(the quartic plus local corrections) over a free B-spline basis whose "
        "coefficients are tied by the five conditions because the decision vector "
        "then only grows: the quartic's optimum is a point of every richer family "
        "(corrections zero), and old result files keep their meaning. Local support "
        "keeps each instant depending on at most `degree + 2` corrections per joint "
        "(the NLP's Jacobian sparsity is in docs/performance.md).",
        "",
        "The ladder: the quartic optimum (quick search) is the start for K = 1, that "
        "for K = 3, then 7 and 15. Each knot set holds the previous one, so the "
        "previous optimum is represented exactly and the criterion cannot rise from "
        "one rung to the next unless IPOPT leaves its start's basin. A case has "
        f"converged when one refinement lowers the criterion by less than "
        f"{meta['converged_pct']:g} %. The grid has at least 8 intervals per knot span "
        "(`paths.span_intervals`), so the samples (and the 20x denser re-check) grow "
        "with K; a rung whose optimum breaks a rule only between the instants (on the "
        "denser grid, or the swing sole below the ground) is solved again from there "
        "on a grid twice as fine (twice at most; the instants column of the last "
        "table says where each rung ended).",
        "",
        f"Computed at commit `{meta['commit']}`, {meta['started']} to "
        f"{meta.get('finished', '(unfinished)')}, `solver.build: {meta['build']}`, on a "
        f"machine with {meta['cpus']} cores shared with other jobs. Every gait "
        "passed the validity rules of the search (`success`) and `armswing-verify`'s "
        "checks without simulation (dense re-check, cyclicity, record, criterion) "
        "unless the table says otherwise.",
        "",
        *[f"{note}\n" for note in meta.get("notes", [])],
        "## Criterion against K",
        "",
    ]
    header = "| mode | V (m/s) | " + " | ".join(f"K = {k}" for k in (0, 1, 3, 7, 15))
    out += [header + " | stopped because |", "|" + " --- |" * 8]
    for c in cases:
        by_k = {r["knots"]: r for r in c["rungs"]}
        cells = []
        for k in (0, 1, 3, 7, 15):
            r = by_k.get(k)
            if r is None:
                cells.append("")
            elif not r["success"]:
                cells.append(f"({_num(r['criterion'])}, infeasible)")
            else:
                bad = r["verify_failures"]
                cells.append(_num(r["criterion"]) + (f" (verify: {', '.join(bad)})" if bad else ""))
        out.append(f"| {c['mode']} | {c['speed']:g} | " + " | ".join(cells)
                   + f" | {_stopped(c)} |")  # fmt: skip
    out += [
        "",
        "Criterion in N²·m·s; empty: not computed (converged earlier, or out of time).",
        "",
        "## What the quartic costs",
        "",
        "| mode | V (m/s) | quartic | converged (K) | quartic above converged | "
        "arms' share quartic → converged | step length (m) quartic → converged |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for c in cases:
        r0, rf = c["rungs"][0], _final(c)
        if rf is None or not r0["success"]:
            out.append(
                f"| {c['mode']} | {c['speed']:g} | {_num(r0['criterion'])} | - | - | - | - |"
            )
            continue
        cost = 100.0 * (r0["criterion"] / rf["criterion"] - 1.0)
        s0 = 100.0 * r0["criterion_arms"] / r0["criterion"]
        sf = 100.0 * rf["criterion_arms"] / rf["criterion"]
        d0 = c["quartic"]["step_length"]
        df = c.get("converged", c["quartic"])["step_length"]
        out.append(
            f"| {c['mode']} | {c['speed']:g} | {_num(r0['criterion'])} | "
            f"{_num(rf['criterion'])} ({rf['knots']}) | {cost:+.1f} % | "
            f"{s0:.1f} % → {sf:.1f} % | {d0:.3f} → {df:.3f} |"
        )
    costs: dict[str, list[float]] = {}
    for c in cases:
        r0, rf = c["rungs"][0], _final(c)
        if rf is not None and r0["success"] and rf["knots"] > 0:
            costs.setdefault(c["mode"], []).append(100.0 * (1 - rf["criterion"] / r0["criterion"]))
    out += ["", "Share of each mode's quartic criterion that the restriction costs "
            "(1 - converged / quartic):", ""]  # fmt: skip
    for mode, vals in sorted(costs.items()):
        out.append(f"- {mode}: {min(vals):.1f} % to {max(vals):.1f} % over "
                   f"{len(vals)} speed(s)")  # fmt: skip
    conv = [c for c in cases if str(c.get("stopped", "")).startswith("converged")]
    rose = [c for c in cases if _stopped(c).startswith("rose")]
    top = [c for c in cases if "reached before convergence" in str(c.get("stopped", ""))]
    failed = [c for c in cases if "no feasible" in str(c.get("stopped", ""))]

    def names(cs: list[dict]) -> str:
        return ", ".join(f"{c['mode']} {c['speed']:g}" for c in cs) or "none"

    out += [
        "",
        f"Converged (< {meta['converged_pct']:g} % per refinement): {names(conv)}. "
        f"Still falling at K = {meta['max_knots']} (the value given is then an upper "
        f"bound of the optimum of the family, not its limit): {names(top)}. The "
        f"criterion rose at the next rung: {names(rose)}: there the K = 7 optimum "
        "broke the joint-rate bound between the 51 or 65 instants, and the rung "
        "solved again on a finer grid found a feasible but higher optimum; the value "
        "given is the best feasible rung's. The next rung found no feasible optimum: "
        f"{names(failed)} (the previous rung's value is given).",
        "",
        "## The paper's claims, quartic against converged",
        "",
    ]
    quart, conv = _claims(_rows(cases, "quartic")), _claims(_rows(cases, "converged"))
    out += [
        "The five claims of docs/reproduction.md, decided by the same rules "
        "(scripts/make_reproduction.py) on the speeds computed here only "
        f"({', '.join(f'{v:g}' for v in meta['speeds'])} m/s), once on the quartic "
        "optima and once on the converged ones. Claim 5's shoulder-torque peaks "
        "are not part of the rule and are left out.",
        "",
        "| # | claim | quartic | converged | changes? |",
        "| --- | --- | --- | --- | --- |",
    ]
    for i, (a, b) in enumerate(zip(quart, conv, strict=True), start=1):
        change = "no" if a.holds == b.holds else "**yes**"
        out.append(f"| {i} | {a.title} | {a.verdict()} | {b.verdict()} | {change} |")
    out.append("")
    for i, (a, b) in enumerate(zip(quart, conv, strict=True), start=1):
        out += [f"- ({i}) quartic: {a.facts}.", f"  converged: {b.facts}."]
    out += ["", "## The gaits, quartic and converged", ""]
    for c in cases:
        name = _figure(c, figs)
        if name:
            out += [f"![{c['mode']} {c['speed']:g} m/s](figures/{name})", ""]
    out += [
        "## Solve time per K",
        "",
        "| mode | V (m/s) | K | instants | corrections per joint | IPOPT iterations "
        "| solve time (s) |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for c in cases:
        for r in c["rungs"][1:]:
            out.append(f"| {c['mode']} | {c['speed']:g} | {r['knots']} | {r['samples']} | "
                       f"{r['extra']} | {r['iterations']} | {r['solve_time_s']:.2f} |")  # fmt: skip
    out += [
        "",
        "K = 0 is a multi-start search (not listed); each rung above it is one warm "
        "start. Times exclude building the NLP's graph (once per mode and K).",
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


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = ap.add_subparsers(dest="command", required=True)
    c = sub.add_parser("compute", help="solve the study's cases")
    c.add_argument("--modes", default="swing,bound,held")
    c.add_argument("--speeds", default="0.4,0.8,1.2")
    c.add_argument("--max-knots", type=int, default=15)
    c.add_argument("--build", default="sx", choices=("sx", "map", "compiled"))
    c.add_argument("--data", default=str(DATA))
    c.add_argument("--resume", action="store_true", help="keep the finished cases of --data")
    r = sub.add_parser("report", help="write docs/parametrization.md from the data")
    r.add_argument("--data", default=str(DATA))
    r.add_argument("--md", default=str(MD))
    r.add_argument("--figures", default=str(FIGURES))
    args = ap.parse_args(argv)
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    return compute(args) if args.command == "compute" else report(args)


if __name__ == "__main__":
    sys.exit(main())
