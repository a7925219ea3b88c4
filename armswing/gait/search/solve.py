"""The multi-start search: one IPOPT solve per start, the best gait kept.

Every start is judged by the model, not by IPOPT's word alone
(:func:`armswing.gait.search.validity.assess`): a start succeeds when IPOPT converged,
the largest constraint violation, re-evaluated on a grid ten times denser than
the optimized one, is within ``solver.feasibility_tol``, and the swing foot stays
clear of the ground inside the step. The best successful start (lowest criterion)
is returned; when none succeeded, the start with the smallest violation, marked
``success: false``.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable, Sequence

import numpy as np

from armswing import presets
from armswing.gait.nlp.duals import Duals, WarmStart
from armswing.gait.nlp.evaluation import Evaluation, Violation
from armswing.gait.nlp.problem import GaitProblem
from armswing.gait.results.assemble import assemble_result, failed_result
from armswing.gait.results.result import GaitResult, Optimum, SearchRecord, StartOutcome
from armswing.gait.results.runs import Candidate, ScreenRecord
from armswing.gait.search import branches, optima
from armswing.gait.search.between import enforce_between, repairable
from armswing.gait.search.starts import generated_points
from armswing.gait.search.validity import CONVERGED, assess
from armswing.gait.solver.ipopt import solver_of
from armswing.modes import BUILTIN_MODES
from armswing.util.heartbeat import heartbeat

#: how the ``log`` line of a screened start begins (a console may fold these lines)
SCREENED_LINE = "  screened start"


def solve(
    problem,
    speed: float | None = None,
    starts: int | None = None,
    seed: int | None = None,
    initial_guesses: Sequence[Sequence[float]] = (),
    progress: Callable[[StartOutcome], None] | None = None,
    log: Callable[[str], None] | None = None,
    seeds: Sequence[tuple[Sequence[float], str]] = (),
    cross_mode: bool | None = None,
    carry_multipliers: bool = True,
    structured_derivatives: bool = True,
) -> GaitResult:
    """Optimize the gait of ``problem`` from several starts and keep the best.

    Generated starts are screened on the coarse grid (``solver.screen_samples``) and
    the ``solver.refine`` best distinct optima refined on the full grid (every start
    in full, should none succeed); warm starts and seeds go to the full grid at once.
    An optimum that breaks a rule between the instants is mended
    (:func:`mended_between`). Every reported gait is a full-grid optimum, judged on
    the ten times denser grid.

    Parameters
    ----------
    problem : GaitProblem
        The problem (its NLP is built on first use).
    speed : float, optional
        Walking speed (m/s); the config's by default.
    starts, seed : int, optional
        Number of generated starts and their seed; by default the config's seed
        and the number ``solver.search`` gives (:mod:`armswing.presets`).
        ``starts = 0`` uses only ``initial_guesses`` and ``seeds``.
    initial_guesses : sequence of arrays or WarmStart
        Extra starting points (warm starts), e.g. the decision vector of an
        earlier result (``GaitResult.params``); they are tried first. A
        :class:`~armswing.gait.nlp.duals.WarmStart` also carries the multipliers of the
        solve it came from (e.g. ``GaitResult.duals``), which IPOPT starts from, and may confine
        the solve to a box around its point (``radius``, a trust region).
    progress : callable, optional
        Called with each :class:`StartOutcome` as it is settled.
    log : callable, optional
        Called with a line of text for slow one-off work (compiling the NLP) and as
        each start's screening ends.
    seeds : sequence of (array, str)
        Extra starting points with their origin (e.g. ``"seed:held"``), treated
        like warm starts.
    cross_mode : bool, optional
        Also start from the other arm modes' optima at this speed
        (:func:`cross_mode_seeds`); by default as ``solver.search`` says
        (``thorough``: yes).
    carry_multipliers, structured_derivatives : bool
        Start a refinement from the screening's multipliers and a warm start from
        its own; use the structured Hessian and Jacobian. Both on by default
        (benchmarks/bench_solve.py compares them with off).
    """
    cfg = problem.config
    V = float(cfg.speed if speed is None else speed)
    rng_seed = int(cfg.solver.seed if seed is None else seed)
    if cross_mode is None:
        cross_mode = presets.preset(cfg.solver).cross_mode and starts is None
    if cross_mode:
        seeds = [*seeds, *cross_mode_seeds(problem, V, log)]

    warm = [g if isinstance(g, WarmStart) else WarmStart(g) for g in initial_guesses]
    duals = {i: w.duals for i, w in enumerate(warm) if w.duals is not None}
    radii = {i: w.radius for i, w in enumerate(warm) if w.radius is not None}
    points = [(np.asarray(w.params, dtype=float), "warm") for w in warm]
    points += [(np.asarray(g, dtype=float), origin) for g, origin in seeds]
    atlas = branches.atlas_of(cfg.solver.atlas) if starts is None else None
    from_atlas = [] if atlas is None else branches.atlas_starts(problem, V, atlas)
    # the atlas's own optima of this problem and mode are solved on the full grid at once
    direct = (
        sum(s.branch.mode == problem.mode for s in from_atlas)
        if (atlas is not None and atlas.matches(cfg))
        else 0
    )
    labels = {len(points) + j: s.branch.id for j, s in enumerate(from_atlas)}
    for j, s in enumerate(from_atlas[:direct]):  # the mode's own, at a speed of theirs: boxed
        if np.any(np.isclose(s.branch.speeds, V, atol=1e-9)):
            radii[len(points) + j] = branches.POINT_BOX
    points += [(s.x, "atlas") for s in from_atlas]
    quick, k = (
        (starts, starts)
        if starts is not None
        else (presets.generated_starts(cfg.solver, len(from_atlas)))
    )
    first_generated, quick_end = len(points), len(points) + quick  # the quick search's
    if k > 0:
        points += generated_points(problem, V, k, rng_seed, cfg.solver.spread, quick)
    if not points:
        raise ValueError("no starting point: starts = 0 and no initial guess given")
    for i, (x0, _) in enumerate(points):
        if x0.shape != (problem.layout.size,):
            raise ValueError(
                f"initial guess {i} has {x0.size} entries, expected {problem.layout.size}"
            )

    run = _Runner(problem, V, log, progress, carry_multipliers, structured_derivatives)
    corrections = problem.family.extra > 0  # (a search there is mended between the instants)
    neighbours = len(warm) + len(seeds) + direct  # optima, or nearly: refined at once
    cold = list(range(neighbours, len(points)))
    for i, (x0, origin) in enumerate(points[:neighbours]):
        seed = len(warm) <= i < len(warm) + len(seeds)
        plain = problem.plain_problem() if seed else None  # a seed: plain grid first
        before = None if plain is None else run.pre_solve(plain, x0)
        start = x0 if before is None or not np.all(np.isfinite(before.x)) else before.x
        box = radii.get(i)
        if i in duals and carry_multipliers:
            run.full(i, origin, start, before, options="warm", duals=duals[i], radius=box)
        else:
            run.full(i, origin, start, before, options="refine", radius=box)
    screen = problem.screening_problem() if cold else None
    if screen is None:
        for i in cold:
            run.full(i, points[i][1], points[i][0])
    else:
        screened = {i: run.screen(screen, points[i][0]) for i in cold}
        chosen, reasons = refine_choice(screened, presets.refinements(cfg.solver))
        searches = [(chosen, cold)]
        count = presets.refinements(dataclasses.replace(cfg.solver, search="quick"))
        if quick_end < len(points):  # more starts than a quick search: do what it does too
            quick_cold = [i for i in cold if i < quick_end]
            searches.append(
                (_also_refined(screened, quick_cold, count, chosen, reasons), quick_cold)
            )
        if first_generated > neighbours:  # beside the atlas's: the generated ones alone too
            own = [i for i in cold if first_generated <= i < quick_end]
            searches.append((_also_refined(screened, own, count, chosen, reasons), own))
        for i in chosen:
            run.refine(i, points[i][1], screened[i])
        for i in cold:
            if i not in chosen:
                run.screened_only(i, points[i][1], screened[i], reasons[i])
        in_full: set[int] = set()
        for refined, among in reversed(searches):  # the quick search's first, as alone
            mendable = corrections and any(run.outcomes[i].status in CONVERGED for i in refined)
            if not any(run.outcomes[i].success for i in refined) and not mendable:
                for i in (i for i in among if i not in in_full):  # solve every start in full
                    run.full(i, points[i][1], points[i][0], screened[i])
                    in_full.add(i)

    outcomes = [
        dataclasses.replace(run.outcomes[i], branch=labels.get(i)) for i in range(len(points))
    ]
    result = _best_result(problem, V, outcomes, list(run.candidates.values()))
    steps = {i: float(c.grid.d) for i, c in run.candidates.items()}
    result.optima = optima.distinct_optima(outcomes, steps)
    for optimum in result.optima:  # each with its decision vector (a start for later)
        optimum.params = run.candidates[optimum.starts[0]].x.tolist()
    result.search = SearchRecord(
        preset=cfg.solver.search,
        generated=k,
        seeds=[o for _, o in seeds],
        warm=len(initial_guesses),
        distinct_optima=len(result.optima),
        best_share=optima.best_share(result.optima, outcomes),
    )
    if k > 0 and not result.success:
        result = mended_between(problem, V, result, progress, log)
    if atlas is not None:
        report = branches.atlas_report(problem, V, atlas, result, labels)
        result.search = dataclasses.replace(result.search, atlas=report)
    return result


def cross_mode_seeds(
    problem, V: float, log: Callable[[str], None] | None = None
) -> list[tuple[np.ndarray, str]]:
    """Optima of the other arm modes at speed ``V`` (quick search, same config
    otherwise), mapped to ``problem``'s mode, with origin ``"seed:<mode>"``.

    Modes whose search found no finite optimum give no seed.
    """
    cfg = problem.config
    seeds = []
    last: float | None = None  # seconds the previous seed took: the next one's estimate
    for mode in BUILTIN_MODES:  # the paper's modes seed each other
        if mode == problem.mode:
            continue
        if log is not None:
            guess = "" if last is None else f", about {last:.0f} s like the last"
            log(f"cross-mode seed: solving {mode} at {V:g} m/s (quick search{guess})")
        solver = dataclasses.replace(cfg.solver, search="quick")
        other = GaitProblem(dataclasses.replace(cfg, mode=mode, solver=solver))
        tic = time.perf_counter()
        with heartbeat(log, f"solving the {mode} seed"):
            result = solve(other, speed=V, cross_mode=False)
        last = time.perf_counter() - tic
        if result.params and math.isfinite(result.criterion):
            seeds.append((optima.convert_params(result.params, mode, problem.mode), f"seed:{mode}"))
    return seeds


def warm_resolve(V: float, progress=None, log=None) -> Callable:
    """A re-solve for :func:`~armswing.gait.search.between.enforce_between`: one warm
    start of the problem from the result's point and multipliers."""

    def resolve(problem, result) -> GaitResult:
        start = WarmStart(result.params, result.duals)  # added instants: no multiplier yet
        return solve(
            problem, speed=V, starts=0, initial_guesses=[start], progress=progress, log=log
        )

    return resolve


def mended_between(problem, V: float, result: GaitResult, progress=None, log=None) -> GaitResult:
    """A search's reported optimum (none being a gait: the least violating) that breaks
    a rule between the instants, mended by constraint generation
    (:func:`armswing.gait.search.between.enforce_between`), as the ladder mends each
    rung. Returns the mended result (its starts after the search's;
    ``search.constraint_instants`` the instants added; in ``optima`` it stands for
    the optimum it was mended from), or ``result`` when it cannot be mended.
    """
    if not repairable(result):
        return result
    resolve = warm_resolve(V, progress, log)
    mended, on = enforce_between(problem, result, V, resolve, log=log)
    if not mended.success:
        return result
    first = len(result.starts)
    mended.starts = result.starts + [
        dataclasses.replace(o, index=first + o.index) for o in mended.starts
    ]
    mended.best_start = first + mended.best_start
    mended.solve_time_total_s += result.solve_time_total_s
    mended.message = (
        f"start {result.best_start}'s optimum, mended between the instants "
        f"({on.constraint_instants.size} constraint-only instant(s))"
    )
    # the optimum it was mended from, now a gait: the same starts reached it
    source = next((o for o in result.optima if result.best_start in o.starts), None)
    reached = [*(source.starts if source else [result.best_start]), mended.best_start]
    origins = [*(source.origins if source else []), "warm"]
    mended.optima = [
        Optimum(
            float(mended.criterion),
            mended.step_length,
            True,
            None,
            reached,
            origins,
            int(on.constraint_instants.size),
        ),
        *(o for o in result.optima if o is not source),
    ]
    mended.search = dataclasses.replace(
        result.search,
        constraint_instants=on.constraint_instants.tolist(),
        best_share=optima.best_share(mended.optima, mended.starts),
    )
    return mended


@dataclasses.dataclass(frozen=True)
class NotRefined:
    """Why a screened start is not refined: the status it gets, and the start whose
    screened optimum it duplicates, if that is why."""

    text: str
    same_as: int | None = None


def refine_choice(
    screened: dict[int, ScreenRecord], count: int
) -> tuple[list[int], dict[int, NotRefined]]:
    """Which screened starts to refine: the ``count`` lowest criteria among the
    converged ones, one per distinct optimum.

    Parameters
    ----------
    screened : dict of int to ScreenRecord
        Start index -> screening record.
    count : int
        How many distinct optima to refine.

    Returns
    -------
    chosen : list of int
        Start indices to refine, best first.
    reasons : dict of int to NotRefined
        Start index -> why a start is not refined.
    """
    converged = [
        i for i, r in screened.items() if r.status in CONVERGED and math.isfinite(r.criterion)
    ]
    converged.sort(key=lambda i: (screened[i].criterion, i))
    reasons = {
        i: NotRefined(f"not refined: screening ended with {r.status}")
        for i, r in screened.items()
        if i not in converged
    }
    chosen: list[int] = []
    for i in converged:
        same = next((j for j in chosen if _same_optimum(screened[i], screened[j])), None)
        if same is not None:
            reasons[i] = NotRefined(f"{optima.SAME_SCREENED} {same}", same)
        elif len(chosen) < count:
            chosen.append(i)
        else:
            reasons[i] = NotRefined(f"not refined: screened criterion above the best {count}")
    return chosen, reasons


def _also_refined(
    screened: dict[int, ScreenRecord],
    among: list[int],
    count: int,
    chosen: list[int],
    reasons: dict[int, NotRefined],
) -> list[int]:
    """The refinements a quick search of the starts ``among`` would choose, added to
    ``chosen`` where no chosen start has the same screened optimum; the chosen start
    standing for each, in the quick search's order."""
    standing = []
    for i in refine_choice({i: screened[i] for i in among}, count)[0]:
        j = next((j for j in chosen if _same_optimum(screened[i], screened[j])), None)
        if j is None:
            chosen.append(i)
            reasons.pop(i, None)
        standing.append(i if j is None else j)
    return standing


def _same_optimum(a: ScreenRecord, b: ScreenRecord) -> bool:
    return optima.SCREENED(a.criterion, b.criterion, a.x, b.x)


class _Runner:
    """The IPOPT runs of one :func:`solve` call and their outcomes."""

    def __init__(self, problem, V: float, log, progress, carry: bool, structured: bool) -> None:
        self.problem, self.V, self.log, self.progress = problem, V, log, progress
        self.carry, self.structured = carry, structured
        self.outcomes: dict[int, StartOutcome] = {}
        self.candidates: dict[int, Candidate] = {}
        self.dense = 10 * (problem.samples - 1) + 1
        self.screened = 0

    def screen(self, screen, x0: np.ndarray) -> ScreenRecord:
        """Solve on the screening grid from ``x0`` (and say so to ``log``)."""
        run = solver_of(screen, self.structured).run("screen", x0, self.V, log=self.log)
        record = ScreenRecord.of(run, screen.samples)
        if self.log is not None:
            # the generated starts are screened in order, after the warm ones are settled
            index, self.screened = len(self.outcomes) + self.screened, self.screened + 1
            crit = "-" if math.isnan(record.criterion) else f"{record.criterion:.6g}"
            self.log(
                f"{SCREENED_LINE} {index} ({screen.samples} instants): {run.status}, "
                f"criterion {crit}, {run.iterations} it, {run.time_s:.2f} s"
            )
        return record

    def pre_solve(self, plain, x0: np.ndarray) -> ScreenRecord:
        """Solve a seed on :meth:`GaitProblem.plain_problem` first (a record like a
        screening's, so its iterations and time count with the start's)."""
        run = solver_of(plain, self.structured).run("refine", x0, self.V, log=self.log)
        return ScreenRecord.of(run, plain.samples)

    def full(
        self,
        i: int,
        origin: str,
        x0: np.ndarray,
        screened: ScreenRecord | None = None,
        options: str = "cold",
        duals: Duals | None = None,
        radius: float | None = None,
    ) -> None:
        """Solve on the full grid from the start's own point (``options``: the stage
        of :meth:`~armswing.gait.solver.ipopt.ProblemSolver.nlp`; ``"refine"`` for a
        point that is an earlier optimum, ``"warm"`` for one with its multipliers
        ``duals``), within ``radius`` of it if given."""
        self._settle(i, origin, x0, "full", screened, options, duals, radius)

    def refine(self, i: int, origin: str, screened: ScreenRecord) -> None:
        """Solve on the full grid from the start's screened optimum (and from its
        multipliers, carried onto the full grid's rows at the same instants)."""
        duals = screened.duals if self.carry else None
        options = "refine" if duals is None else "warm"
        self._settle(i, origin, screened.x, "refined", screened, options, duals)

    def screened_only(
        self, i: int, origin: str, screened: ScreenRecord, reason: NotRefined
    ) -> None:
        """Record a start that stays on the screening grid."""
        self._record(
            StartOutcome(
                index=i,
                origin=origin,
                status=reason.text,
                criterion=None,
                iterations=screened.iterations,
                time_s=screened.time_s,
                max_violation=None,
                success=False,
                stage="screened",
                screen=screened.public(),
                same_as=reason.same_as,
            )
        )

    def _settle(
        self, i, origin, x0, stage, screened, options: str, duals=None, radius=None
    ) -> None:
        problem, V = self.problem, self.V
        solver = solver_of(problem, self.structured)
        solver.nlp(options, radius is not None, self.log)  # built before the heartbeat
        with heartbeat(self.log, f"solving start {i} ({origin})"):  # a long start speaks
            run = solver.run(options, x0, V, duals, radius, self.log)
        x, status, its, elapsed = run.x, run.status, run.iterations, run.time_s
        criterion, worst = math.nan, math.inf
        grid_eval: Evaluation | None = None
        dense_eval: Evaluation | None = None
        ok, reason = False, "non-finite values"
        if np.all(np.isfinite(x)):
            grid_eval, dense_eval = problem.evaluate(x, V), problem.evaluate(x, V, self.dense)
            worst, criterion = dense_eval.worst(), grid_eval.criterion
            verdict = assess(problem, x, V, status, dense_eval)
            ok, reason = verdict.success, verdict.reason
            if not ok and -verdict.lowest_sole > dense_eval.worst():  # the sole's depth
                dense_eval.violations["clearance"] = Violation(-verdict.lowest_sole, None, "m")
                worst = -verdict.lowest_sole  # counts: the least violating is chosen by it
        finite = math.isfinite(criterion) and math.isfinite(worst)
        ok = ok and finite
        before_its, before_s = 0, 0.0
        if screened is not None:
            before_its, before_s = screened.iterations, screened.time_s
        previous = self.outcomes.get(i)
        if previous is not None:  # a start solved again in full after its refinement
            before_its, before_s = previous.iterations, previous.time_s
        outcome = StartOutcome(
            index=i,
            origin=origin,
            status=status,
            criterion=criterion if math.isfinite(criterion) else None,
            iterations=its + before_its,
            time_s=elapsed + before_s,
            max_violation=worst if math.isfinite(worst) else None,
            success=ok,
            stage=stage,
            screen=None if screened is None else screened.public(),
            reason=None if ok else reason,
        )
        self._record(outcome)
        if finite and grid_eval is not None and dense_eval is not None:
            self.candidates[i] = Candidate(x, outcome, grid_eval, dense_eval, run.duals)
        else:
            self.candidates.pop(i, None)

    def _record(self, outcome: StartOutcome) -> None:
        self.outcomes[outcome.index] = outcome
        if self.progress is not None:
            self.progress(outcome)


def _best_result(problem, V: float, outcomes, candidates) -> GaitResult:
    total = sum(o.time_s for o in outcomes)
    good = [c for c in candidates if c.outcome.success]
    if good:
        pick = min(good, key=lambda c: c.outcome.criterion)
        message = f"best of {len(good)} feasible starts (of {len(outcomes)})"
    elif candidates:
        pick = min(candidates, key=lambda c: c.outcome.max_violation)
        message = (
            f"no start reached a feasible optimum (of {len(outcomes)}); "
            f"the least violating one is reported"
        )
    else:
        return failed_result(problem, V, outcomes, total)
    result = assemble_result(
        problem, pick.x, V, pick.outcome, outcomes, total, message, pick.grid, pick.dense
    )
    result.duals = pick.duals
    return result
