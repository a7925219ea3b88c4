"""Cold-start benchmark: the first ``armswing-opt`` on an empty library cache.

Measured in one run, in this order:

1. **plain**: the plain SX build of the same NLP plus the same 8 starts, as CasADi's
   own examples write it (one SX graph, ``nlpsol`` with IPOPT's defaults and the
   config's tolerance, exact Hessian, no screening), in a fresh Python process: wall
   time of the process, imports included;
2. **cold**: ``armswing-opt CONFIG`` with an empty ``ARMSWING_CACHE_DIR`` (a temporary
   folder): wall time, and the longest silence on its output (process start to first
   line, between lines, last line to exit);
3. the time until the C libraries compiled in the background are in the cache;
4. **warm**: ``armswing-opt CONFIG`` again, on the filled cache.

The target: cold ≤ 2 × plain, and no silence over 15 s.

Usage::

    python benchmarks/bench_cold.py [--config configs/swing_0.8.yaml]
        [--json benchmarks/results_cold.json]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def run_timed(cmd: list[str], env: dict) -> dict:
    """Run ``cmd``; its wall time, output lines with their times, longest silence."""
    tic = time.perf_counter()
    proc = subprocess.Popen(
        cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env, cwd=ROOT
    )
    lines, last, silence = [], 0.0, 0.0
    assert proc.stdout is not None
    for line in proc.stdout:
        now = time.perf_counter() - tic
        silence = max(silence, now - last)
        last = now
        lines.append((round(now, 2), line.rstrip()))
        print(f"  {now:7.2f} s | {line.rstrip()}", flush=True)
    code = proc.wait()
    wall = time.perf_counter() - tic
    silence = max(silence, wall - last)
    return {"wall_s": wall, "longest_silence_s": silence, "exit": code, "lines": lines}


def plain_sx(config: str) -> int:
    """The baseline, in this process: plain SX graph, exact Hessian, 8 starts in full."""
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    import casadi as ca

    from armswing import GaitProblem, load_config
    from armswing.gait.search.starts import starting_points

    cfg = load_config(config, {"solver.build": "sx"})
    problem = GaitProblem(cfg)
    tr = problem.transcription("sx")
    nlp = {"x": tr.x, "p": tr.p, "f": tr.f, "g": tr.g}
    opts = {"ipopt.tol": cfg.solver.tol, "ipopt.max_iter": cfg.solver.max_iter,
            "ipopt.print_level": 0, "print_time": False}  # fmt: skip
    solver = ca.nlpsol("solver", "ipopt", nlp, opts)
    V = cfg.speed
    points = starting_points(problem, V, cfg.solver.starts, cfg.solver.seed, cfg.solver.spread)
    best = None
    for i, (x0, _origin) in enumerate(points):
        tic = time.perf_counter()
        sol = solver(x0=x0, p=tr.parameters(V), lbx=tr.lbx, ubx=tr.ubx, lbg=tr.lbg, ubg=tr.ubg)
        status = solver.stats()["return_status"]
        f = float(sol["f"])
        if status == "Solve_Succeeded" and (best is None or f < best):
            best = f
        print(f"start {i}: {status}, criterion {f:.6g}, {solver.stats()['iter_count']} it, "
              f"{time.perf_counter() - tic:.2f} s", flush=True)  # fmt: skip
    print(f"best criterion {best}", flush=True)
    return 0


def wait_for_libraries(cache: Path, count: int, limit_s: float) -> float | None:
    """Seconds until ``count`` verified libraries are in ``cache`` and no compile job is
    left, or None after ``limit_s``."""
    tic = time.perf_counter()
    while time.perf_counter() - tic < limit_s:
        libraries = list(cache.glob("nlp_*.so"))
        jobs = list(cache.glob(".nlp_*.casadi"))
        if len(libraries) >= count and not jobs:
            return time.perf_counter() - tic
        if list(cache.glob("nlp_*.failed")):
            return None
        time.sleep(2.0)
    return None


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", default="configs/swing_0.8.yaml")
    ap.add_argument("--json", default="benchmarks/results_cold.json")
    ap.add_argument("--limit", type=float, default=3600.0, help="s to wait for the libraries")
    ap.add_argument("--plain", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.plain:
        return plain_sx(args.config)

    load_before = os.getloadavg()
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    env.pop("ARMSWING_BACKGROUND_COMPILE", None)  # the default: compile in the background
    opt = str(Path(sys.executable).with_name("armswing-opt"))
    with tempfile.TemporaryDirectory(prefix="armswing-cold-") as tmp:
        cache, out = Path(tmp) / "cache", Path(tmp) / "out"
        env["ARMSWING_CACHE_DIR"] = str(cache)
        print("plain SX build + 8 starts:", flush=True)
        plain = run_timed([sys.executable, __file__, "--plain", "--config", args.config], env)
        print("armswing-opt, empty cache:", flush=True)
        cmd = [opt, args.config, "--out", str(out), "--force", "--no-plots"]
        t_cold = time.perf_counter()
        cold = run_timed(cmd, env)
        ready = wait_for_libraries(cache, 2, args.limit)
        ready_s = None if ready is None else time.perf_counter() - t_cold
        print(f"libraries ready {ready_s} s after the cold run started", flush=True)
        print("armswing-opt, warm cache:", flush=True)
        warm = run_timed(cmd, env)
    ratio = cold["wall_s"] / plain["wall_s"]
    result = {
        "config": args.config,
        "plain_sx": plain,
        "cold": cold,
        "libraries_ready_s": ready_s,
        "warm": warm,
        "cold_over_plain": ratio,
        "machine": {
            "platform": platform.platform(),
            "cpus": os.cpu_count(),
            "load_before": load_before,
            "load_after": os.getloadavg(),
        },
    }
    print(
        f"plain {plain['wall_s']:.1f} s; cold {cold['wall_s']:.1f} s "
        f"(ratio {ratio:.2f}, target <= 2; longest silence {cold['longest_silence_s']:.1f} s); "
        f"libraries ready after {ready_s} s; warm {warm['wall_s']:.1f} s "
        f"(longest silence {warm['longest_silence_s']:.1f} s)",
        flush=True,
    )
    with open(args.json, "w", encoding="utf-8") as fh:
        json.dump(result, fh, indent=1)
    print(f"written {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
