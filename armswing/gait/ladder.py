"""Warm starts up the ladder of path families: quartic, then K = 1, 3, 7, … knots.

Each rung starts from the previous rung's optimum, laid into the richer family
exactly (:meth:`armswing.gait.paths.PathFamily.fit`: the five boundary values are
shared and the knot sets nest, ``K → 2 K + 1``), so its first iterate is the
previous optimum and IPOPT can only go down from there.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from armswing.gait.paths import PathFamily, sampled_config


def ladder_knots(knots: int) -> list[int]:
    """The rungs above the quartic: ``1, 3, 7, …`` below ``knots``, then ``knots``.

    >>> ladder_knots(4)
    [1, 3, 4]
    """
    rungs, k = [], 1
    while k < knots:
        rungs.append(k)
        k = 2 * k + 1
    return [*rungs, knots] if knots > 0 else []


def rung_config(config, knots: int):
    """``config`` with the path family of rung ``knots`` (0: the quartic)."""
    from armswing.config import apply_overrides

    if knots == 0 and config.paths.degree == 4:
        values = {"paths.family": "quartic", "paths.knots": 0}
    else:
        values = {"paths.family": "bspline", "paths.knots": int(knots)}
    return apply_overrides(config, {**values, "paths.ladder": False})


def warm_start(params, source: PathFamily, coeffs, target_problem) -> np.ndarray:
    """The decision vector ``params`` of family ``source`` (path ``coeffs``) laid out
    for ``target_problem``'s family: same boundary values, corrections fitted."""
    layout = target_problem.layout
    source_layout = type(layout)(layout.n, source.extra)
    values = target_problem.family.fit(source, np.asarray(coeffs, dtype=float))
    return source_layout.with_extra(params, target_problem.family.extra, values)


#: a rung whose optimum fails the validity rules between the instants (a violation
#: on the denser grid, the swing sole below the ground) is solved again from there
#: on a grid twice as fine, at most this many times
REFINEMENTS = 2


class Rungs:
    """The problems of one configuration's ladder, built once per (K, instants) and
    reused for every speed (their NLPs do not depend on the speed)."""

    def __init__(self, config) -> None:
        self.config = config
        self._problems: dict[tuple[int, int | None], object] = {}

    def problem(self, knots: int, samples: int | None = None):
        """The problem of rung ``knots`` (on at least ``samples`` instants)."""
        from armswing.config import apply_overrides
        from armswing.gait.problem import GaitProblem

        cfg = rung_config(self.config, knots)
        if samples is not None and samples > cfg.grid.samples:
            cfg = apply_overrides(cfg, {"grid.samples": int(samples)})
        cfg = sampled_config(cfg)
        key = (knots, cfg.grid.samples)
        if key not in self._problems:
            self._problems[key] = GaitProblem(cfg)
        return self._problems[key]

    def climb(self, knots: int, V: float, prev_result, prev_problem, progress=None, log=None):
        """Solve rung ``knots`` at speed ``V`` from ``prev_result`` (of ``prev_problem``).

        Returns ``(result, problem)``; when the optimum fails the validity rules only
        between the instants, the rung is solved again from it on a grid twice as
        fine (:data:`REFINEMENTS` times at most).
        """
        from armswing.gait.solve import solve

        problem = self.problem(knots, prev_problem.samples)
        x_prev = np.asarray(prev_result.params, dtype=float)
        coeffs = prev_problem.boundary_function()(x=x_prev, V=V)["coeffs"]
        x0 = warm_start(x_prev, prev_problem.family, coeffs, problem)
        result = solve(problem, speed=V, starts=0, initial_guesses=[x0], progress=progress,
                       log=log)  # fmt: skip
        for _ in range(REFINEMENTS):
            if result.success or not _refinable(result):
                break
            finer = 2 * (problem.samples - 1) + 1
            if log is not None:
                log(f"ladder: K = {knots} at {V:g} m/s: {result.starts[-1].reason}; "
                    f"solving again on {finer} instants")  # fmt: skip
            problem = self.problem(knots, finer)
            result = solve(problem, speed=V, starts=0, initial_guesses=[result.params],
                           progress=progress, log=log)  # fmt: skip
        return result, problem


def _refinable(result) -> bool:
    """An IPOPT optimum judged infeasible only on the denser grid or by the sole."""
    x = np.asarray(result.params, dtype=float)
    ok_status = result.status in ("Solve_Succeeded", "Solved_To_Acceptable_Level")
    return bool(x.size) and bool(np.all(np.isfinite(x))) and ok_status


def solve_ladder(
    config,
    progress: Callable | None = None,
    log: Callable[[str], None] | None = None,
    rung: Callable[[int, object], None] | None = None,
    start=None,
) -> list:
    """Solve the quartic (the configured search), then each rung of
    :func:`ladder_knots` from the previous optimum (that one start only, with
    :meth:`Rungs.climb`'s refinement).

    Parameters
    ----------
    config : Config
        Its ``paths.knots`` is the top rung (``paths.degree`` is kept).
    progress, log : callable, optional
        Passed to :func:`armswing.gait.solve.solve`.
    rung : callable, optional
        Called with ``(knots, result)`` after each rung.
    start : GaitResult, optional
        A quartic optimum to start from instead of solving the quartic.

    Returns
    -------
    list of GaitResult
        One per rung, the quartic first; each result's ``search["ladder"]`` lists
        the rungs so far (``knots``, ``criterion``, ``success``, ``time_s``). The
        climb stops at the first rung without a feasible optimum.
    """
    from armswing.gait.solve import solve

    rungs = Rungs(config)
    top = int(config.paths.knots)
    V = float(config.speed)
    results: list = []
    history: list[dict] = []
    prev_result, prev_problem = start, None
    for knots in [0, *ladder_knots(top)]:
        if knots == 0:
            problem = rungs.problem(0)
            result = prev_result or solve(problem, progress=progress, log=log)
        else:
            result, problem = rungs.climb(knots, V, prev_result, prev_problem, progress, log)
        history.append(_entry(knots, result))
        result.search = {**result.search, "ladder": list(history)}
        results.append(result)
        if rung is not None:
            rung(knots, result)
        if not result.success:
            if knots and log is not None:
                log(f"ladder: K = {knots} found no feasible optimum; stopping there")
            break
        prev_result, prev_problem = result, problem
    return results


def _entry(knots: int, result) -> dict:
    return {
        "knots": knots,
        "criterion": float(result.criterion),
        "success": bool(result.success),
        "time_s": float(result.solve_time_total_s),
    }
