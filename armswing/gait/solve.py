"""IPOPT driver: one solver per problem, deterministic multi-start, warm starts.

Every start is judged by the model, not by IPOPT's word alone: a start succeeds
when IPOPT converged *and* the largest constraint violation, re-evaluated on a
grid ten times denser than the optimized one, is within ``solver.feasibility_tol``.
The best successful start (lowest criterion) is returned; when none succeeded,
the start with the smallest violation, marked ``success: false``.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence

import casadi as ca
import numpy as np

from armswing.gait.compiled import compiled_or_none
from armswing.gait.guess import starting_points
from armswing.gait.result import GaitResult, StartOutcome

#: IPOPT return statuses that mean "converged" (to tol or to the acceptable level)
CONVERGED = ("Solve_Succeeded", "Solved_To_Acceptable_Level")


def ipopt_options(solver_cfg) -> dict:
    """CasADi ``nlpsol`` options from the ``solver`` section (raw IPOPT ones last)."""
    opts = {
        "print_time": False,
        "error_on_fail": False,
        "ipopt.print_level": 0,
        "ipopt.sb": "yes",
        "ipopt.tol": float(solver_cfg.tol),
        "ipopt.max_iter": int(solver_cfg.max_iter),
        "ipopt.max_wall_time": float(solver_cfg.max_wall_time),
    }
    for key, value in dict(solver_cfg.ipopt).items():
        opts[f"ipopt.{key}"] = value
    return opts


def nlp_solver(problem, log=None) -> ca.Function:
    """The IPOPT solver of ``problem`` (created once and cached on the problem).

    ``solver.build``: ``sx`` and ``map`` hand CasADi's graph to IPOPT; ``compiled``
    hands it the compiled C library of the mapped graph (:mod:`armswing.gait.compiled`),
    or falls back to ``sx`` with a warning when no C compiler is found.
    """
    cache = problem.solvers
    if "ipopt" not in cache:
        opts = ipopt_options(problem.config.solver)
        build = problem.config.solver.build
        library = None
        if build == "compiled":
            tr = problem.transcription("compiled")
            nlp = {"x": tr.x, "p": tr.p, "f": tr.f, "g": tr.g}
            library = compiled_or_none(nlp, log)
            if library is None:
                build = "sx"
        if library is not None:
            cache["ipopt"] = ca.nlpsol("gait", "ipopt", str(library), opts)
        else:
            tr = problem.transcription(build)
            nlp = {"x": tr.x, "p": tr.p, "f": tr.f, "g": tr.g}
            cache["ipopt"] = ca.nlpsol("gait", "ipopt", nlp, opts)
    return cache["ipopt"]


def solve(
    problem,
    speed: float | None = None,
    starts: int | None = None,
    seed: int | None = None,
    initial_guesses: Sequence[Sequence[float]] = (),
    progress: Callable[[StartOutcome], None] | None = None,
    log: Callable[[str], None] | None = None,
) -> GaitResult:
    """Optimize the gait of ``problem`` from several starts and keep the best.

    Parameters
    ----------
    problem : GaitProblem
        The problem (its NLP is built on first use).
    speed : float, optional
        Walking speed (m/s); the config's by default.
    starts, seed : int, optional
        Number of generated starts and their seed; the config's by default.
        ``starts = 0`` uses only ``initial_guesses``.
    initial_guesses : sequence of arrays
        Extra starting points (warm starts), e.g. the decision vector of an
        earlier result (``GaitResult.params``); they are tried first.
    progress : callable, optional
        Called with each :class:`StartOutcome` as it finishes.
    log : callable, optional
        Called with a line of text for slow one-off work (compiling the NLP).
    """
    cfg = problem.config
    V = float(cfg.speed if speed is None else speed)
    k = int(cfg.solver.starts if starts is None else starts)
    rng_seed = int(cfg.solver.seed if seed is None else seed)
    solver = nlp_solver(problem, log)
    tr = problem.transcription()

    points = [(np.asarray(g, dtype=float), "warm") for g in initial_guesses]
    if k > 0:
        generated = starting_points(problem, V, k, rng_seed, cfg.solver.spread)
        points += [(x, "nominal" if i == 0 else "random") for i, x in enumerate(generated)]
    if not points:
        raise ValueError("no starting point: starts = 0 and no initial guess given")

    dense = 10 * (problem.samples - 1) + 1
    outcomes: list[StartOutcome] = []
    candidates: list[tuple[np.ndarray, StartOutcome, dict, dict]] = []
    for i, (x0, origin) in enumerate(points):
        if x0.shape != (problem.layout.size,):
            raise ValueError(
                f"initial guess {i} has {x0.size} entries, expected {problem.layout.size}"
            )
        tic = time.perf_counter()
        sol = solver(
            x0=np.clip(x0, tr.lbx, tr.ubx), p=V, lbx=tr.lbx, ubx=tr.ubx, lbg=tr.lbg, ubg=tr.ubg
        )
        elapsed = time.perf_counter() - tic
        stats = solver.stats()
        status = str(stats.get("return_status", "unknown"))
        x = np.array(sol["x"], dtype=float).ravel()
        criterion, worst, grid_eval, dense_eval = math.nan, math.inf, {}, {}
        if np.all(np.isfinite(x)):
            grid_eval, dense_eval = problem.evaluate(x, V), problem.evaluate(x, V, dense)
            worst, criterion = _worst(dense_eval), grid_eval["criterion"]
        finite = math.isfinite(criterion) and math.isfinite(worst)
        ok = status in CONVERGED and finite and worst <= cfg.solver.feasibility_tol
        outcome = StartOutcome(
            index=i, origin=origin, status=status,
            criterion=criterion if math.isfinite(criterion) else None,
            iterations=int(stats.get("iter_count", 0)), time_s=elapsed,
            max_violation=worst if math.isfinite(worst) else None, success=ok,
        )  # fmt: skip
        outcomes.append(outcome)
        if progress is not None:
            progress(outcome)
        if finite:
            candidates.append((x, outcome, grid_eval, dense_eval))

    return _best_result(problem, V, outcomes, candidates)


def _best_result(problem, V: float, outcomes, candidates) -> GaitResult:
    total = sum(o.time_s for o in outcomes)
    good = [c for c in candidates if c[1].success]
    if good:
        x, best, grid, dense = min(good, key=lambda c: c[1].criterion)
        message = f"best of {len(good)} feasible starts (of {len(outcomes)})"
    elif candidates:
        x, best, grid, dense = min(candidates, key=lambda c: c[1].max_violation)
        message = (
            f"no start reached a feasible optimum (of {len(outcomes)}); "
            f"the least violating one is reported"
        )
    else:
        return _failed_result(problem, V, outcomes, total)
    return assemble_result(problem, x, V, best, outcomes, total, message, grid, dense)


def _worst(evaluation: dict) -> float:
    """Largest violation of any constraint family in a :meth:`GaitProblem.evaluate` result."""
    return max((v["violation"] for v in evaluation["violations"].values()), default=0.0)


def assemble_result(
    problem, x, V, best: StartOutcome, outcomes, total, message, grid: dict, dense: dict
) -> GaitResult:
    """A :class:`GaitResult` for decision vector ``x`` (best start ``best``), from its
    evaluations on the optimized grid and on the ten times denser one."""
    b = grid["boundary"]
    parts = problem.layout.unpack(np.asarray(x))
    worst_grid, worst = _worst(grid), _worst(dense)

    def flat(key: str) -> list[float]:
        return np.asarray(b[key], dtype=float).ravel().tolist()

    return GaitResult(
        mode=problem.mode, n=problem.n, speed=V, step_length=grid["d"], period=grid["T"],
        criterion=grid["criterion"], criterion_arms=grid["criterion_arms"],
        success=best.success, status=best.status, message=message,
        solve_time_s=best.time_s, iterations=best.iterations, solve_time_total_s=total,
        starts=outcomes, best_start=best.index, max_violation=worst,
        max_violation_grid=worst_grid, violations=dense["violations"],
        params=np.asarray(x, dtype=float).tolist(),
        q_minus=flat("q_minus"), dq_minus=flat("dq_minus"),
        q_int=np.asarray(parts.q_mid, dtype=float).tolist(),
        q_ini=flat("q_ini"), dq_ini=flat("dq_ini"), dX_plus=flat("dX_plus"),
        impulse=flat("impulse"), config=_config_at(problem, V),
        trajectory=grid["rows"], trajectory_t=grid["t"],
    )  # fmt: skip


def _failed_result(problem, V, outcomes, total) -> GaitResult:
    """Every start ended in non-finite numbers: a result with no gait in it."""
    n, nan = problem.n, math.nan
    return GaitResult(
        mode=problem.mode, n=n, speed=V, step_length=nan, period=nan, criterion=nan,
        criterion_arms=nan, success=False, status=outcomes[-1].status if outcomes else "none",
        message="every start ended with non-finite values (NaN or infinity)",
        solve_time_s=0.0, iterations=0, solve_time_total_s=total, starts=outcomes,
        best_start=-1, max_violation=math.inf, max_violation_grid=math.inf, violations={},
        params=[], q_minus=[], dq_minus=[], q_int=[], q_ini=[], dq_ini=[], dX_plus=[],
        impulse=[], config=_config_at(problem, V),
        trajectory=np.empty((0, 4 * n + 3)), trajectory_t=np.empty(0),
    )  # fmt: skip


def _config_at(problem, V: float) -> dict:
    """The problem's configuration as used: with the speed actually solved for."""
    data = problem.config.to_dict()
    data["speed"] = float(V)
    return data
