"""Where an IPOPT iteration of the ladder's problems goes: Hessian, Jacobian, the rest.

For one mode, speed and K on the study's grid (``paths.family: graded``,
``grid.spacing: graded``, 257 instants by default): a fixed number of IPOPT
iterations from the nominal guess, with IPOPT's own timers per NLP function, for the
``map`` build, ``jit`` (the per-instant kernel compiled just in time,
:mod:`armswing.gait.jit`; its build time is mostly that compile) or ``sx``.

Usage::

    python benchmarks/bench_iteration.py [--mode held] [--speed 0.8] [--knots 3]
        [--samples 257] [--iterations 40] [--build map] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import os
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("ARMSWING_BACKGROUND_COMPILE", "0")

from armswing import load_config
from armswing.config import apply_overrides
from armswing.gait.guess import nominal_guess
from armswing.gait.ladder import Rungs
from armswing.gait.solve import _ipopt, nlp_solver

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mode", default="held")
    ap.add_argument("--speed", type=float, default=0.8)
    ap.add_argument("--knots", type=int, default=3)
    ap.add_argument("--samples", type=int, default=257)
    ap.add_argument("--iterations", type=int, default=40)
    ap.add_argument("--build", default="map", choices=["map", "jit", "sx"])
    ap.add_argument("--json", default=None)
    args = ap.parse_args()

    cfg = load_config(os.path.join(ROOT, "configs", f"{args.mode}_0.8.yaml"))
    cfg = apply_overrides(cfg, {
        "paths.family": "graded", "grid.spacing": "graded", "solver.build": args.build,
        "solver.max_iter": args.iterations, "solver.screen_samples": None,
    })  # fmt: skip
    tic = time.perf_counter()
    problem = Rungs(cfg).problem(args.knots, args.samples)
    solver = nlp_solver(problem, None, "refine")
    build_s = time.perf_counter() - tic
    tr = problem.solvers["transcription"]
    run = _ipopt(solver, tr, nominal_guess(problem, args.speed), args.speed)
    stats = solver.stats()
    timers = {k.removeprefix("t_wall_nlp_"): v for k, v in stats.items() if "t_wall_nlp_" in k}
    per = {k: v / run.iterations for k, v in timers.items()}
    out = {
        "mode": args.mode, "speed": args.speed, "knots": args.knots,
        "samples": problem.samples, "variables": problem.layout.size, "rows": int(tr.lbg.size),
        "build": args.build, "build_s": build_s,
        "iterations": run.iterations, "s_per_iteration": run.time_s / run.iterations,
        "function_s_per_iteration": per,
    }  # fmt: skip
    print(f"{out['build']}: K = {args.knots}, {out['variables']} variables, {out['rows']} rows; "
          f"build {build_s:.1f} s; {run.iterations} iterations, "
          f"{out['s_per_iteration']:.3f} s each, of which Hessian {per.get('hess_l', 0):.3f} s, "
          f"Jacobian {per.get('jac_g', 0):.3f} s")  # fmt: skip
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump(out, fh, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
