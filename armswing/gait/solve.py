"""IPOPT driver: one solver per problem, deterministic multi-start, warm starts.

Every start is judged by the model, not by IPOPT's word alone
(:func:`armswing.gait.validity.assess`): a start succeeds when IPOPT converged,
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

import casadi as ca
import numpy as np

from armswing import interrupts
from armswing.gait import arrowhead, search
from armswing.gait.compiled import library_solver, lookup, ready_library
from armswing.gait.duals import WARM_OPTIONS, Duals, WarmStart
from armswing.gait.guess import starting_points
from armswing.gait.hessian import lagrangian_hessian
from armswing.gait.jacobian import constraint_jacobian
from armswing.gait.records import Candidate, Evaluation, IpoptRun, ScreenRecord, Violation
from armswing.gait.result import GaitResult, StartOutcome
from armswing.gait.trajectory import TrajectoryLayout
from armswing.gait.validity import CONVERGED, assess
from armswing.heartbeat import heartbeat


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
    raw = dict(solver_cfg.ipopt)
    opts.update(arrowhead.ipopt_options(solver_cfg.linear_solver, raw))
    for key, value in raw.items():
        opts[f"ipopt.{key}"] = value
    return opts


#: IPOPT options of a refinement: it starts at a screened optimum, close to the
#: full-grid one, so the barrier starts small (1e-4 took the fewest iterations of
#: 1e-3, 1e-4 and 1e-6 with warm-started multipliers; docs/performance.md)
REFINE_OPTIONS = {"ipopt.mu_init": 1e-4}

#: IPOPT options of a screening solve (a generated start on the coarse grid), under
#: the user's raw IPOPT options. A small initial barrier as well: with IPOPT's default
#: (0.1) the first iterations push every start away from its active bounds (a
#: straight knee, a sole skimming the ground), and the low-speed optima whose legs
#: stay straight (bound at 0.2 m/s: 8.62 against 11.57 N²·m·s) and the lower held
#: basins (0.7-0.8 m/s) were never reached by a generated start (docs/performance.md)
SCREEN_OPTIONS: dict = {"ipopt.mu_init": 1e-4}

#: start a refinement from the screening's multipliers, and a warm start that carries
#: multipliers (:class:`~armswing.gait.duals.WarmStart`) from them
#: (:data:`~armswing.gait.duals.WARM_OPTIONS`); False: from the point alone, with
#: :data:`REFINE_OPTIONS` (benchmarks/bench_solve.py compares both)
CARRY_MULTIPLIERS = True

#: iterations of a solve confined to a box (:mod:`armswing.gait.trust`) at most: a
#: box solve that does not converge is not kept and the box is halved, so one that
#: ran on to IPOPT's wall-time limit only delayed that (on the study's 257-instant
#: problems, widened boxes that failed ran into the 600 s limit; the box solves the
#: climbs of held 0.8, held 1.2 and bound 1.2 m/s kept took 39 to 492 iterations)
BOX_MAX_ITER = 500

#: seconds between two looks for a library compiling in the background
RECHECK_S = 5.0

#: a solver build (graph and derivatives, no library) longer than this is logged
BUILD_NOTICE_S = 1.0

#: two screened optima are the same when their decision vectors agree to this
#: (largest entry difference, in m, rad or rad/s) and their criteria to SAME_CRITERION
SAME_POINT = 1e-2
SAME_CRITERION = 1e-5


def nlp_solver(problem, log=None, stage: str = "cold", boxed: bool = False) -> ca.Function:
    """The IPOPT solver of ``problem`` (created once and cached on the problem).

    ``solver.build``: ``sx`` and ``map`` hand CasADi's graph to IPOPT; ``compiled``
    hands it the compiled C library of the mapped graph (:mod:`armswing.gait.compiled`)
    when it is cached, and otherwise uses ``sx`` while the library compiles in the
    background for the next run (or in the foreground, with
    ``ARMSWING_BACKGROUND_COMPILE=0``); ``sx`` with a warning when no C compiler is
    found or the cache cannot be used. ``stage``
    picks the options: ``"cold"`` (a generated start solved on the full grid),
    ``"screen"`` (a generated start on the screening grid, :data:`SCREEN_OPTIONS`; a
    looser tolerance there saved under 2 % of their iterations), ``"refine"`` (a
    start at an optimum, :data:`REFINE_OPTIONS`) or ``"warm"`` (a start at an
    optimum with its multipliers, :data:`armswing.gait.duals.WARM_OPTIONS`), each
    under the user's raw IPOPT options, and with ``boxed`` (a solve in a trust
    region's box) at most :data:`BOX_MAX_ITER` iterations; all share the compiled
    library. A process
    that started with ``sx`` while the library compiled switches to the library once
    it is ready (checked at most every :data:`RECHECK_S` s), e.g. a sweep's worker.
    """
    cache = problem.solvers
    kind = f"ipopt_{stage}_boxed{BOX_MAX_ITER}" if boxed else f"ipopt_{stage}"
    _switch_when_ready(problem, log)
    if kind not in cache:
        tic = time.perf_counter()
        extra = {"cold": {}, "screen": SCREEN_OPTIONS, "refine": REFINE_OPTIONS,
                 "warm": WARM_OPTIONS}[stage]  # fmt: skip
        opts = {**extra, **ipopt_options(problem.config.solver)}
        if boxed:
            opts["ipopt.max_iter"] = min(int(opts["ipopt.max_iter"]), BOX_MAX_ITER)
        if "library" not in cache:
            build, library = problem.config.solver.build, None
            if build == "compiled":
                tr = problem.transcription("compiled")
                nlp = {"x": tr.x, "p": tr.p, "f": tr.f, "g": tr.g}
                unpaid = None if compile_pays(problem) else (
                    "its C library is compiled in the background only for the quartic "
                    "without constraint-only instants (docs/performance.md)")  # fmt: skip
                library, pending = lookup(nlp, log, f"the {problem.samples}-instant NLP",
                                          unpaid, _derivatives_of(problem, tr))  # fmt: skip
                build = "compiled" if library is not None else "sx"
                if pending is not None:
                    cache["pending"] = (pending, time.monotonic() + RECHECK_S)
            cache["library"] = library
            cache["transcription"] = problem.transcription(build)
        library, tr = cache["library"], cache["transcription"]
        sizes = (tr.x.size1(), tr.p.size1(), tr.g.size1())
        if library is not None and (solver := library_solver(library, sizes, opts)) is not None:
            cache[kind] = solver
        else:
            if library is not None:  # unusable: the sx build from now on
                cache["library"], tr = None, problem.transcription("sx")
                cache["transcription"] = tr
            nlp = {"x": tr.x, "p": tr.p, "f": tr.f, "g": tr.g}
            if (derivatives := _derivatives_of(problem, tr)) is not None:
                opts = {**opts, **derivatives()}
            what = f"building the {problem.samples}-instant NLP's graph and its derivatives"
            if problem.config.solver.build == "jit":
                what += " (compiling the per-instant kernel's derivatives it needs)"
            with heartbeat(log, what):
                cache[kind] = ca.nlpsol("gait", "ipopt", nlp, opts)
            elapsed = time.perf_counter() - tic
            if log is not None and elapsed > BUILD_NOTICE_S:
                log(f"  built the {problem.samples}-instant NLP's graph and its derivatives "
                    f"({elapsed:.1f} s)")  # fmt: skip
    return cache[kind]


#: use the structured Lagrangian Hessian and constraint Jacobian where they apply
#: (benchmarks/bench_solve.py compares them with CasADi's own by turning this off)
STRUCTURED_DERIVATIVES = True


def _derivatives_of(problem, tr):
    """A builder of the NLP's structured derivatives, by nlpsol option: the Lagrangian
    Hessian (:mod:`armswing.gait.hessian`) and the constraint Jacobian
    (:mod:`armswing.gait.jacobian`), built once per problem; or None where CasADi's
    own are used (path families)."""
    if tr.row_layout is None or not STRUCTURED_DERIVATIVES:
        return None

    def build() -> dict:
        if "derivatives" not in problem.solvers:
            problem.solvers["derivatives"] = {
                "hess_lag": lagrangian_hessian(problem, tr.row_layout),
                "jac_g": constraint_jacobian(problem, tr.row_layout),
            }
        return problem.solvers["derivatives"]

    return build


def compile_pays(problem) -> bool:
    """Whether a background compile of ``problem``'s library pays for itself: the
    quartic without constraint-only instants. A family with corrections has 2–5× the
    quartic's C code (K = 4: 51 MB, 945 s of one core and 6.2 GB to compile) for
    15–20 % less time per iteration, and constraint-only instants are one speed's;
    their library is used when it is in the cache, and compiled in the foreground with
    ``ARMSWING_BACKGROUND_COMPILE=0`` (docs/performance.md)."""
    return problem.family.extra == 0 and problem.constraint_instants.size == 0


def _switch_when_ready(problem, log) -> None:
    """Use the compiled library of ``problem`` once its background compile is done."""
    cache = problem.solvers
    pending = cache.get("pending")
    if pending is None or time.monotonic() < pending[1]:
        return
    library = ready_library(pending[0])
    if library is None:
        cache["pending"] = (pending[0], time.monotonic() + RECHECK_S)
        return
    for kind in [k for k in cache if k.startswith("ipopt_")]:
        del cache[kind]
    cache.update(library=library, transcription=problem.transcription("compiled"), pending=None)
    if log is not None:
        log(f"the C library of the {problem.samples}-instant NLP is ready; using it from now on")


def _ipopt(solver, tr, x0: np.ndarray, V: float, duals: Duals | None = None,
           radius: float | None = None) -> IpoptRun:  # fmt: skip
    """One IPOPT run from ``x0`` at speed ``V`` (and from the multipliers ``duals``,
    for a solver of the ``"warm"`` stage), within ``radius`` of ``x0`` if given (the
    box is a bound of the call, not of the NLP: nothing is rebuilt)."""
    # a recorded signal is raised before IPOPT starts as well as after it returns, so
    # that one swallowed while CasADi built the solver cannot start another IPOPT run
    interrupts.check()
    tic = time.perf_counter()
    x0 = np.clip(x0, tr.lbx, tr.ubx)
    lbx, ubx = tr.lbx, tr.ubx
    if radius is not None:
        lbx, ubx = np.maximum(lbx, x0 - radius), np.minimum(ubx, x0 + radius)
    start = {}
    if duals is not None:
        start["lam_g0"], start["lam_x0"] = duals.onto(tr.rows, tr.lbx.size)
    sol = solver(x0=x0, p=tr.parameters(V), lbx=lbx, ubx=ubx, lbg=tr.lbg, ubg=tr.ubg, **start)
    interrupts.check()  # IPOPT swallows Ctrl-C: raise it again here
    elapsed = time.perf_counter() - tic
    stats = solver.stats()
    x = np.array(sol["x"], dtype=float).ravel()
    status = str(stats.get("return_status", "unknown"))
    ended = Duals(
        np.array(sol["lam_g"], dtype=float).ravel(),
        np.array(sol["lam_x"], dtype=float).ravel(),
        tr.rows,
    )
    its = int(stats.get("iter_count", 0))
    return IpoptRun(x, status, its, float(sol["f"]), elapsed, ended if tr.rows else None)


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
) -> GaitResult:
    """Optimize the gait of ``problem`` from several starts and keep the best.

    With screening (``solver.screen_samples``), every generated start is first
    solved on the coarse screening grid; the ``solver.refine`` best distinct
    optima found there are then solved on the full grid from where they ended.
    Should none of those succeed, every generated start is solved on the full grid
    from its own starting point, as without screening. Warm starts always go to the
    full grid directly, with the refinement's options (:data:`REFINE_OPTIONS`), as
    they are optima of a neighbouring problem. Every reported gait is a full-grid
    optimum, judged on the ten times denser grid. A search whose best optimum
    converged but breaks a rule between the instants is mended by constraint
    generation (:func:`mended_between`): in a path family with corrections rather
    than solved again from every start, for the quartic (on a coarse or graded grid)
    when solving every start again found no gait either.

    Parameters
    ----------
    problem : GaitProblem
        The problem (its NLP is built on first use).
    speed : float, optional
        Walking speed (m/s); the config's by default.
    starts, seed : int, optional
        Number of generated starts and their seed; by default the config's seed
        and the number ``solver.search`` gives (:mod:`armswing.gait.search`).
        ``starts = 0`` uses only ``initial_guesses`` and ``seeds``.
    initial_guesses : sequence of arrays or WarmStart
        Extra starting points (warm starts), e.g. the decision vector of an
        earlier result (``GaitResult.params``); they are tried first. A
        :class:`~armswing.gait.duals.WarmStart` also carries the multipliers of the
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
        (:func:`armswing.gait.search.cross_mode_seeds`); by default as
        ``solver.search`` says (``thorough``: yes).
    """
    cfg = problem.config
    V = float(cfg.speed if speed is None else speed)
    k = int(search.generated_starts(cfg.solver) if starts is None else starts)
    rng_seed = int(cfg.solver.seed if seed is None else seed)
    if cross_mode is None:
        cross_mode = search.preset(cfg.solver).cross_mode and starts is None
    if cross_mode:
        seeds = [*seeds, *search.cross_mode_seeds(problem, V, log)]

    warm = [g if isinstance(g, WarmStart) else WarmStart(g) for g in initial_guesses]
    duals = {i: w.duals for i, w in enumerate(warm) if w.duals is not None}
    radii = {i: w.radius for i, w in enumerate(warm) if w.radius is not None}
    points = [(np.asarray(w.params, dtype=float), "warm") for w in warm]
    points += [(np.asarray(g, dtype=float), origin) for g, origin in seeds]
    if k > 0:
        points += starting_points(problem, V, k, rng_seed, cfg.solver.spread)
    if not points:
        raise ValueError("no starting point: starts = 0 and no initial guess given")
    for i, (x0, _) in enumerate(points):
        if x0.shape != (problem.layout.size,):
            raise ValueError(
                f"initial guess {i} has {x0.size} entries, expected {problem.layout.size}"
            )

    run = _Runner(problem, V, log, progress)
    corrections = problem.family.extra > 0  # (a search there is mended between the instants)
    cold = [i for i, (_, origin) in enumerate(points) if not _is_optimum(origin)]
    for i, (x0, origin) in enumerate(points):
        if _is_optimum(origin):  # an optimum of a neighbouring problem: start as a refinement
            plain = problem.plain_problem() if origin.startswith("seed:") else None
            before = None if plain is None else run.pre_solve(plain, x0)
            start = x0 if before is None or not np.all(np.isfinite(before.x)) else before.x
            box = radii.get(i)
            if i in duals and CARRY_MULTIPLIERS:
                run.full(i, origin, start, before, options="warm", duals=duals[i], radius=box)
            else:
                run.full(i, origin, start, before, options="refine", radius=box)
    screen = problem.screening_problem() if cold else None
    if screen is None:
        for i in cold:
            run.full(i, points[i][1], points[i][0])
    else:
        screened = {i: run.screen(screen, points[i][0]) for i in cold}
        chosen, reasons = refine_choice(screened, search.refinements(cfg.solver))
        for i in chosen:
            run.refine(i, points[i][1], screened[i])
        for i in cold:
            if i not in chosen:
                run.screened_only(i, points[i][1], screened[i], reasons[i])
        mendable = corrections and any(run.outcomes[i].status in CONVERGED for i in chosen)
        if not any(run.outcomes[i].success for i in chosen) and not mendable:
            for i in cold:  # the screening found nothing good: solve every start in full
                run.full(i, points[i][1], points[i][0], screened[i])

    outcomes = [run.outcomes[i] for i in range(len(points))]
    result = _best_result(problem, V, outcomes, list(run.candidates.values()))
    steps = {i: float(c.grid.d) for i, c in run.candidates.items()}
    result.optima = search.distinct_optima(outcomes, steps)
    result.search = {
        "preset": cfg.solver.search, "generated": k, "seeds": [o for _, o in seeds],
        "warm": len(initial_guesses), "distinct_optima": len(result.optima),
        "best_share": search.best_share(result.optima, outcomes),
    }  # fmt: skip
    if k > 0 and not result.success:
        result = mended_between(problem, V, result, progress, log)
    return result


def mended_between(problem, V: float, result: GaitResult, progress=None, log=None) -> GaitResult:
    """A search's reported optimum (none being a gait: the least violating) that breaks
    a rule between the instants (a converged optimum the dense check fails), mended by
    constraint generation (:func:`armswing.gait.between.enforce_between`: the dense
    instants where it breaks one are added as constraint-only instants and it is
    solved again from its point and multipliers), as the ladder mends each rung.

    Between the instants a family with corrections can bend where the quartic
    cannot: swing at 0.8 m/s with K = 4 on 51 instants, every start's optimum
    (158.174) had its sole 1.2e-5 m below the ground at t = 0.656 T. The quartic
    breaks rules between the instants on grids sparser than the paper's: swing at
    0.8 m/s on 31 graded instants, every start's optimum (193.234) broke the
    arm-swing rule by 1.9 times its tolerance at t = 0.15 T (mended with 5
    constraint-only instants: 193.289). Returns the mended result (its starts
    after the search's; ``search["constraint_instants"]`` the instants added; in
    ``optima`` it stands for the optimum it was mended from, with that optimum's
    starts), or ``result`` when it cannot be mended.
    """
    from armswing.gait.between import enforce_between, repairable

    if not repairable(result):
        return result
    mended, on = enforce_between(problem, result, V, progress=progress, log=log)
    if not mended.success:
        return result
    first = len(result.starts)
    mended.starts = result.starts + [
        dataclasses.replace(o, index=first + o.index) for o in mended.starts]  # fmt: skip
    mended.best_start = first + mended.best_start
    mended.solve_time_total_s += result.solve_time_total_s
    mended.message = (f"start {result.best_start}'s optimum, mended between the instants "
                      f"({on.constraint_instants.size} constraint-only instant(s))")  # fmt: skip
    # the optimum it was mended from, now a gait: the same starts reached it
    source = next((o for o in result.optima if result.best_start in o["starts"]), None)
    reached = [*(source["starts"] if source else [result.best_start]), mended.best_start]
    origins = [*(source["origins"] if source else []), "warm"]
    mended.optima = [{"criterion": float(mended.criterion), "step_length": mended.step_length,
                      "success": True, "reason": None, "starts": reached, "origins": origins,
                      "constraint_instants": int(on.constraint_instants.size)},
                     *(o for o in result.optima if o is not source)]  # fmt: skip
    mended.search = {**result.search, "constraint_instants": on.constraint_instants.tolist(),
                     "best_share": search.best_share(mended.optima, mended.starts)}  # fmt: skip
    return mended


def _is_optimum(origin: str) -> bool:
    """Whether a start of this origin is an optimum of a neighbouring problem (a warm
    start or a cross-mode seed), solved on the full grid at once."""
    return origin == "warm" or origin.startswith("seed:")


def refine_choice(
    screened: dict[int, ScreenRecord], count: int
) -> tuple[list[int], dict[int, str]]:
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
    reasons : dict
        Start index -> why a start is not refined.
    """
    converged = [
        i for i, r in screened.items()
        if r.status in CONVERGED and math.isfinite(r.criterion)
    ]  # fmt: skip
    converged.sort(key=lambda i: (screened[i].criterion, i))
    reasons = {
        i: f"not refined: screening ended with {r.status}"
        for i, r in screened.items()
        if i not in converged
    }
    chosen: list[int] = []
    for i in converged:
        same = next((j for j in chosen if _same_optimum(screened[i], screened[j])), None)
        if same is not None:
            reasons[i] = f"{search.SAME_SCREENED} {same}"
        elif len(chosen) < count:
            chosen.append(i)
        else:
            reasons[i] = f"not refined: screened criterion above the best {count}"
    return chosen, reasons


def _same_optimum(a: ScreenRecord, b: ScreenRecord) -> bool:
    close = np.max(np.abs(a.x - b.x)) <= SAME_POINT
    scale = max(1.0, abs(a.criterion), abs(b.criterion))
    return bool(close and abs(a.criterion - b.criterion) <= SAME_CRITERION * scale)


class _Runner:
    """The IPOPT runs of one :func:`solve` call and their outcomes."""

    def __init__(self, problem, V: float, log, progress) -> None:
        self.problem, self.V, self.log, self.progress = problem, V, log, progress
        self.outcomes: dict[int, StartOutcome] = {}
        self.candidates: dict[int, Candidate] = {}
        self.dense = 10 * (problem.samples - 1) + 1
        self.screened = 0

    def screen(self, screen, x0: np.ndarray) -> ScreenRecord:
        """Solve on the screening grid from ``x0`` (and say so to ``log``)."""
        solver = nlp_solver(screen, self.log, "screen")
        run = _ipopt(solver, screen.solvers["transcription"], x0, self.V)
        record = ScreenRecord.of(run, screen.samples)
        if self.log is not None:
            # the generated starts are screened in order, after the warm ones are settled
            index, self.screened = len(self.outcomes) + self.screened, self.screened + 1
            crit = "-" if math.isnan(record.criterion) else f"{record.criterion:.6g}"
            self.log(f"  screened start {index} ({screen.samples} instants): {run.status}, "
                     f"criterion {crit}, {run.iterations} it, {run.time_s:.2f} s")  # fmt: skip
        return record

    def pre_solve(self, plain, x0: np.ndarray) -> ScreenRecord:
        """Solve a seed on :meth:`GaitProblem.plain_problem` first (a record like a
        screening's, so its iterations and time count with the start's)."""
        solver = nlp_solver(plain, self.log, "refine")
        run = _ipopt(solver, plain.solvers["transcription"], x0, self.V)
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
        """Solve on the full grid from the start's own point (``options``: the
        :func:`nlp_solver` stage; ``"refine"`` for a point that is an earlier optimum,
        ``"warm"`` for one with its multipliers ``duals``), within ``radius`` of it if
        given."""
        self._settle(i, origin, x0, "full", screened, options, duals, radius)

    def refine(self, i: int, origin: str, screened: ScreenRecord) -> None:
        """Solve on the full grid from the start's screened optimum (and from its
        multipliers, carried onto the full grid's rows at the same instants)."""
        duals = screened.duals if CARRY_MULTIPLIERS else None
        options = "refine" if duals is None else "warm"
        self._settle(i, origin, screened.x, "refined", screened, options, duals)

    def screened_only(self, i: int, origin: str, screened: ScreenRecord, reason: str) -> None:
        """Record a start that stays on the screening grid."""
        self._record(StartOutcome(
            index=i, origin=origin, status=reason, criterion=None,
            iterations=screened.iterations, time_s=screened.time_s,
            max_violation=None, success=False, stage="screened", screen=screened.public(),
        ))  # fmt: skip

    def _settle(self, i, origin, x0, stage, screened, options: str, duals=None,
                radius=None) -> None:  # fmt: skip
        problem, V = self.problem, self.V
        solver = nlp_solver(problem, self.log, options, boxed=radius is not None)
        with heartbeat(self.log, f"solving start {i} ({origin})"):  # a long start speaks
            run = _ipopt(solver, problem.solvers["transcription"], x0, V, duals, radius)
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
            index=i, origin=origin, status=status,
            criterion=criterion if math.isfinite(criterion) else None,
            iterations=its + before_its, time_s=elapsed + before_s,
            max_violation=worst if math.isfinite(worst) else None, success=ok,
            stage=stage, screen=None if screened is None else screened.public(),
            reason=None if ok else reason,
        )  # fmt: skip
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
        return _failed_result(problem, V, outcomes, total)
    result = assemble_result(
        problem, pick.x, V, pick.outcome, outcomes, total, message, pick.grid, pick.dense
    )
    result.duals = pick.duals
    return result


def assemble_result(
    problem,
    x,
    V,
    best: StartOutcome,
    outcomes,
    total,
    message,
    grid: Evaluation,
    dense: Evaluation,
) -> GaitResult:
    """A :class:`GaitResult` for decision vector ``x`` (best start ``best``), from its
    evaluations on the optimized grid and on the ten times denser one."""
    b = grid.boundary
    parts = problem.layout.unpack(np.asarray(x))
    worst_grid, worst = grid.worst(), dense.worst()

    def flat(key: str) -> list[float]:
        return np.asarray(getattr(b, key), dtype=float).ravel().tolist()

    return GaitResult(
        mode=problem.mode, n=problem.n, speed=V, step_length=grid.d, period=grid.T,
        criterion=grid.criterion, criterion_arms=grid.criterion_arms,
        success=best.success, status=best.status, message=message,
        solve_time_s=best.time_s, iterations=best.iterations, solve_time_total_s=total,
        starts=outcomes, best_start=best.index, max_violation=worst,
        max_violation_grid=worst_grid, violations=dense.violations_dict(),
        params=np.asarray(x, dtype=float).tolist(),
        q_minus=flat("q_minus"), dq_minus=flat("dq_minus"),
        q_int=np.asarray(parts.q_mid, dtype=float).tolist(),
        q_ini=flat("q_ini"), dq_ini=flat("dq_ini"), dX_plus=flat("dX_plus"),
        impulse=flat("impulse"), config=_config_at(problem, V),
        paths={**problem.family.to_dict(),
               "coefficients": np.asarray(b.coeffs, dtype=float).tolist()},
        api_constraints=problem.api_constraints(),
        trajectory=grid.rows, trajectory_t=grid.t,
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
        trajectory=np.empty((0, TrajectoryLayout(n).width)), trajectory_t=np.empty(0),
    )  # fmt: skip


def _config_at(problem, V: float) -> dict:
    """The problem's configuration as used: with the speed actually solved for."""
    data = problem.config.to_dict()
    data["speed"] = float(V)
    return data
