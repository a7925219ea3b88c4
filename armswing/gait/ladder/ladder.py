"""Warm starts up the ladder of path families: quartic, then K = 1, 3, 7, … knots.

Each rung starts from the previous rung's optimum, laid into the richer family
exactly (:meth:`armswing.gait.paths.families.PathFamily.fit`: the five boundary values are
shared and the knot sets nest, ``K → 2 K + 1``), so its first iterate is the
previous optimum and IPOPT can only go down from there, *on the same constraints*.

The climb does not keep them the same: the grid grows with K
(``paths.span_intervals``) and a rung whose optimum breaks a rule between the
instants gets constraint-only instants there (:mod:`armswing.gait.search.between`), or
as a last resort a grid twice as fine. Criteria of different grids are not
comparable (a finer grid's optimum may be higher), so :func:`solve_ladder` then
solves every rung again on the climb's last problem (its grid ``N*`` and its
constraint-only instants ``S*``): rung K from rung K - 1's optimum there (laid in
exactly) and from its own climb optimum, keeping the lower feasible one. The
reported sequence is then non-increasing unless IPOPT leaves the basin of a
feasible start, which :class:`Ladder` records (:attr:`Ladder.rises`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from armswing.gait.nlp.duals import WarmStart
from armswing.gait.paths.families import PathFamily, sampled_config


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
    """``config`` with the path family of rung ``knots`` (0: the quartic): the
    configuration's own family (``bspline`` when it names none or the quartic)."""
    from armswing.config import apply_overrides

    family = config.paths.family
    if knots == 0 and config.paths.degree == 4:
        values = {"paths.family": "quartic", "paths.knots": 0}
    else:
        richer = "bspline" if family in (None, "quartic") else family
        values = {"paths.family": richer, "paths.knots": int(knots)}
    return apply_overrides(config, {**values, "paths.ladder": False})


def warm_start(params, source: PathFamily, coeffs, target_problem) -> np.ndarray:
    """The decision vector ``params`` of family ``source`` (path ``coeffs``) laid out
    for ``target_problem``'s family: same boundary values, corrections fitted."""
    layout = target_problem.layout
    source_layout = type(layout)(layout.n, source.extra)
    values = target_problem.family.fit(source, np.asarray(coeffs, dtype=float))
    return source_layout.with_extra(params, target_problem.family.extra, values)


def laid_in(result, source, target, V: float) -> np.ndarray:
    """``result``'s decision vector (an optimum of problem ``source`` at speed ``V``)
    laid out for problem ``target``'s family (:func:`warm_start`)."""
    x = np.asarray(result.params, dtype=float)
    coeffs = source.boundary_function()(x=x, V=V)["coeffs"]
    return warm_start(x, source.family, coeffs, target)


#: a rung whose optimum fails the validity rules between the instants even with
#: constraint-only instants there is solved again on a grid twice as fine, at most
#: this many times
REFINEMENTS = 2
#: passes of the common phase at most (a pass that needs constraint-only instants
#: the others lack starts the phase again with them)
COMMON_PASSES = 3
#: how far (relative) the common phase's first rung, which has no rung below to be
#: judged by, may come out above its own climb optimum (the same family on a problem
#: with fewer constraint-only instants) before it is taken to have left that optimum's
#: basin and gets :func:`rescue_tries`. Measured on held 0.8 m/s: with 22 such
#: instants the quartic came back at 642.846 from its climb optimum (4e-8 above it);
#: with 2 more, from the same start, at 1054.21. The climb's first rung, the quartic
#: moved onto the ladder's grid, is judged by the same bound against the quartic
#: optimum (:func:`quartic_on`).
FIRST_RUNG_RISE = 1e-3
#: raw IPOPT options of every problem of the ladder but the configured quartic (the
#: user's own ``solver.ipopt`` entries win): on the ladder's fine grids a rule active
#: where the gait touches its limit (the sole skimming the ground, a knee at its
#: range) is sampled at many neighbouring instants whose rows are nearly dependent,
#: and IPOPT's iteration matrix then nearly singular without IPOPT noticing. Measured
#: on held 0.8 m/s, the quartic on 257 graded instants from the paper grid's optimum:
#: first steps of length 6e3, restoration, and 1054.2 after 879 iterations; with a
#: permanent perturbation of the constraint block 642.846 after 102. Swing and bound
#: at 0.8 m/s, K = 0 to 7: the same optima, iterations within 8 %.
LADDER_IPOPT = {"perturb_always_cd": "yes"}


def _key(knots: int, samples: int, instants: np.ndarray) -> tuple:
    """The key of a rung's problem: K, instants and constraint-only instants (rounded)."""
    return (knots, samples, tuple(np.round(instants, 12)))


class Rungs:
    """The problems of one configuration's ladder, built once per (K, instants,
    constraint-only instants) and reused for every speed (their NLPs do not depend on
    the speed)."""

    def __init__(self, config) -> None:
        self.config = config
        self._problems: dict[tuple, object] = {}

    def problem(self, knots: int, samples: int | None = None, instants=()):
        """The problem of rung ``knots`` (on at least ``samples`` instants, with the
        constraint-only ``instants``)."""
        from armswing.config import apply_overrides
        from armswing.gait.nlp.problem import GaitProblem

        cfg = rung_config(self.config, knots)
        if samples is not None and samples > cfg.grid.samples:
            cfg = apply_overrides(cfg, {"grid.samples": int(samples)})
        cfg = sampled_config(cfg)
        instants = np.unique(np.asarray(instants, dtype=float))
        key = _key(knots, cfg.grid.samples, instants)
        if key not in self._problems:
            if knots > 0 or cfg.grid.samples > self.config.grid.samples or instants.size:
                own = dict(cfg.solver.ipopt)  # (checking IPOPT options runs IPOPT: once)
                extra = {f"solver.ipopt.{k}": v for k, v in LADDER_IPOPT.items() if k not in own}
                cfg = apply_overrides(cfg, extra) if extra else cfg
            self._problems[key] = GaitProblem(cfg, constraint_instants=instants)
        return self._problems[key]

    def like(self, knots: int, other):
        """The problem of rung ``knots`` on ``other``'s grid and constraint-only instants."""
        return self.problem(knots, other.samples, other.constraint_instants)

    def forget_instants(self) -> None:
        """Drop the problems with constraint-only instants (they are one speed's)."""
        self._problems = {k: v for k, v in self._problems.items() if not k[2]}

    def adopt(self, problem) -> None:
        """Cache a problem made elsewhere (constraint generation) under its key."""
        key = _key(problem.family.knots, problem.samples, problem.constraint_instants)
        self._problems.setdefault(key, problem)

    def settle(self, problem, V: float, result, progress=None, log=None, resolve=None):
        """``result`` of ``problem`` made feasible between the instants: constraint
        generation (each re-solve by ``resolve``, see
        :func:`armswing.gait.search.between.enforce_between`), then (as a last resort) a grid
        twice as fine, :data:`REFINEMENTS` times at most. Returns ``(result, problem)``."""
        from armswing.gait.search.between import enforce_between, repairable
        from armswing.gait.search.solve import solve

        for attempt in range(REFINEMENTS + 1):
            result, problem = enforce_between(problem, result, V, progress=progress, log=log,
                                              resolve=resolve)  # fmt: skip
            self.adopt(problem)
            if result.success or not repairable(result) or attempt == REFINEMENTS:
                break
            finer = 2 * (problem.samples - 1) + 1
            if log is not None:
                log(f"ladder: K = {problem.family.knots} at {V:g} m/s: "
                    f"{result.starts[-1].reason}; solving again on {finer} instants")  # fmt: skip
            problem = self.problem(problem.family.knots, finer, problem.constraint_instants)
            start = WarmStart(result.params, result.duals)
            result = solve(problem, speed=V, starts=0, initial_guesses=[start],
                           progress=progress, log=log)  # fmt: skip
        return result, problem

    def climb(self, knots: int, V: float, prev_result, prev_problem, progress=None, log=None,
              stopped: Callable | None = None, resumed=None):  # fmt: skip
        """Solve rung ``knots`` at speed ``V`` from ``prev_result`` (of ``prev_problem``),
        on at least the previous grid and with its constraint-only instants.

        Returns ``(result, problem)`` after :meth:`settle`. An optimum above the
        previous one, or none feasible, gets one more solve in a trust region around the
        previous point (:meth:`boxed`); the lower feasible one is kept.

        ``stopped``, when given, is called with an
        :class:`armswing.gait.ladder.unfinished.UnfinishedRung` after the warm start that needs
        the trust region and after each of its box solves once one is kept;
        ``resumed``, such a rung, goes on from there (the warm start is not solved
        again).
        """
        if resumed is None:
            problem = self.like(knots, prev_problem)
            result = self.from_rung(problem, V, prev_result, prev_problem, progress, log)
            result, problem = self.settle(problem, V, result, progress, log)
            if result.success and result.criterion <= prev_result.criterion:
                return result, problem
            # above the rung below (whose point this family contains: IPOPT left its
            # basin), or lost: once more in a trust region around the rung below's point
            if log is not None:
                cost = f"{result.iterations} it, {result.solve_time_total_s:.0f} s"
                what = (f"came out above the rung below ({result.criterion:.6g} > "
                        f"{prev_result.criterion:.6g}; {cost})" if result.success
                        else f"found no feasible optimum from the rung below ({cost})")  # fmt: skip
                log(f"ladder: K = {knots} {what}; once more in a trust region around its point")
        else:
            result, problem = resumed.warm.result, resumed.warm.problem
            if log is not None:
                where = ("from its start" if resumed.centre is None else
                         f"from {resumed.centre.result.criterion:.6g} after "
                         f"{resumed.solved} solve(s)")  # fmt: skip
                log(f"ladder: K = {knots} goes on in its trust region {where} (its warm "
                    f"start: {result.criterion:.6g})")  # fmt: skip
        warm = Rung(knots, result, problem)
        made = None if stopped is None else _handing(stopped, knots, prev_result.criterion, warm)
        if made is not None and resumed is None:
            made(None, problem, None, 0)  # the warm start is done
        boxed, settled = self.boxed(problem, V, prev_result, prev_problem, progress, log,
                                    made=made, resumed=resumed)  # fmt: skip
        if boxed.success and (not result.success or boxed.criterion < result.criterion):
            return boxed, settled
        return result, problem

    def from_rung(self, problem, V: float, prev_result, prev_problem, progress=None, log=None):
        """One warm start of ``problem`` from ``prev_result`` of ``prev_problem`` (its
        path laid into ``problem``'s family, :func:`warm_start`, and its multipliers:
        the rungs of a ladder share their constraint rows)."""
        from armswing.gait.search.solve import solve

        start = WarmStart(laid_in(prev_result, prev_problem, problem, V), prev_result.duals)
        return solve(problem, speed=V, starts=0, initial_guesses=[start], progress=progress,
                     log=log)  # fmt: skip

    def from_point(self, problem, V: float, prev_result, prev_problem, progress=None, log=None):
        """One start of ``problem`` from ``prev_result``'s point laid in (as
        :meth:`from_rung`) without its multipliers: IPOPT's own barrier path from there."""
        from armswing.gait.search.solve import solve

        x0 = laid_in(prev_result, prev_problem, problem, V)
        return solve(problem, speed=V, starts=0, initial_guesses=[x0], progress=progress,
                     log=log)  # fmt: skip

    def trusted(self, problem, V: float, prev_result, prev_problem, progress=None, log=None,
                made: Callable | None = None):  # fmt: skip
        """``problem`` solved from ``prev_result``'s point laid in (as :meth:`from_point`)
        in boxes around it, moved and widened while the optimum lies on them
        (:func:`armswing.gait.ladder.trust.trust_region`). ``made``: see :meth:`boxed`."""
        from armswing.gait.ladder.trust import trust_region

        x0 = laid_in(prev_result, prev_problem, problem, V)
        return trust_region(problem, V, x0, progress, log, solve_made=_on(made, problem))

    def boxed(self, problem, V: float, prev_result, prev_problem, progress=None, log=None,
              made: Callable | None = None, resumed=None):  # fmt: skip
        """:meth:`trusted`, then :meth:`settle` with every re-solve a trust region around
        the optimum it mends (an unboxed re-solve can leave the basin the box found),
        each box around that optimum started from its multipliers too. Returns
        ``(result, problem)``.

        Without them, held 0.7 m/s at K = 31 (257 graded instants, 6 constraint-only
        instants just added) ran 13 iterations in 382 s and left the optimum (451.8
        against 376.275): at its 13th IPOPT raised the Hessian's regularization to 1e8,
        a MUMPS factorization at each try. With them: 39 iterations, 33 s, back at
        376.275.

        ``made``, when given, is called after each box solve that has a kept solve with
        ``(kept solve, its problem, next half-width or None, solves made)``;
        ``resumed`` (:class:`armswing.gait.ladder.unfinished.UnfinishedRung`) goes on from the
        last such call of a run stopped on the way: its trust region from its kept
        solve, then the constraint generation.
        """
        from armswing.gait.ladder.trust import trust_region

        def resolve(p, r):
            return trust_region(p, V, r.params, progress, log, duals=getattr(r, "duals", None),
                                solve_made=_on(made, p))  # fmt: skip

        if resumed is None or resumed.centre is None:
            result = self.trusted(problem, V, prev_result, prev_problem, progress, log, made)
        else:
            problem, result = resumed.centre.problem, resumed.centre.result
            if resumed.radius is not None:
                result = trust_region(problem, V, result.params, progress, log,
                                      radius=resumed.radius, best=result, solved=resumed.solved,
                                      solve_made=_on(made, problem))  # fmt: skip
        return self.settle(problem, V, result, progress, log, resolve=resolve)


def _handing(stopped: Callable, knots: int, below: float, warm: Rung) -> Callable:
    """:meth:`Rungs.boxed`'s ``made`` for rung ``knots`` of a climb (from a rung below of
    criterion ``below``, its warm start's optimum ``warm``): each call handed to
    ``stopped`` as an :class:`armswing.gait.ladder.unfinished.UnfinishedRung`."""
    from armswing.gait.ladder.unfinished import UnfinishedRung

    def made(box, problem, radius, solved) -> None:
        centre = None if box is None else Rung(knots, box, problem)
        stopped(UnfinishedRung(knots, below, warm, centre, radius, solved))

    return made


def _on(made: Callable | None, problem) -> Callable | None:
    """A trust region's ``solve_made`` that hands its kept solves (with ``problem``) to
    ``made`` (:meth:`Rungs.boxed`)."""
    if made is None:
        return None

    def solve_made(kept, radius, solved) -> None:
        if kept is not None:
            made(kept, problem, radius, solved)

    return solve_made


@dataclass(frozen=True)
class CommonStop:
    """A ``stop`` for :func:`climb_ladder`: once one refinement lowers the criterion
    by less than ``pct`` % (and does not raise it)."""

    pct: float

    def __call__(self, climb: list[Rung]) -> bool:
        if len(climb) < 2 or not climb[-2].result.success:
            return False
        a, b = climb[-2].result.criterion, climb[-1].result.criterion
        return 0.0 <= 100.0 * (a - b) / a < self.pct


@dataclass
class Rung:
    """One rung of a ladder: its result and the problem it solves.

    ``start`` says where the reported optimum came from: ``"climb"`` (the climb's
    own solve), ``"previous rung"`` (the common phase, from the rung below laid in)
    or ``"own optimum"`` (the common phase, from the climb's optimum); for a rung that
    came out above the one below, also ``"previous rung, point alone"`` or ``"next
    rung fitted down"`` or ``"previous rung, trust region"`` (:func:`rescue_tries`;
    the first rung: ``"own optimum, point alone"`` or ``"own optimum, trust region"``);
    the climb's quartic on the ladder's grid may also be ``"quartic, point alone"`` or
    ``"quartic, trust region"`` (:func:`quartic_on`).
    """

    knots: int
    result: object
    problem: object
    start: str = "climb"
    time_s: float = 0.0


#: how closely a restored rung's criterion, evaluated again, must equal the stored one
RESTORE_RTOL = 1e-9


#: sections of a result's configuration that do not change the problem it solved
NOT_THE_PROBLEM = ("name", "output", "solver")


class ResumeError(ValueError):
    """A stored climb that is not one of this ladder (:func:`restored_rung`)."""


def _problem_settings(config: dict) -> dict:
    """The entries of a configuration (as a result stores it) that define the problem,
    as JSON has them."""
    import json

    return json.loads(json.dumps({k: v for k, v in config.items() if k not in NOT_THE_PROBLEM}))


def saved_rung(step: Rung) -> dict:
    """``step`` as JSON-able data (:func:`restored_rung`): its problem's key (K, grid
    instants, constraint-only instants), its result and the multipliers it ended with,
    so that a climb stopped on the way can go on from it."""
    duals = getattr(step.result, "duals", None)
    return {
        "knots": step.knots,
        "samples": int(step.problem.samples),
        "constraint_instants": np.asarray(step.problem.constraint_instants).tolist(),
        "start": step.start,
        "time_s": step.time_s,
        "result": step.result.to_dict(),
        "duals": None if duals is None else duals.to_dict(),
    }


def restored_rung(data: dict, rungs: Rungs, V: float) -> Rung:
    """Inverse of :func:`saved_rung` on ``rungs``'s problems at speed ``V``: the rung's
    problem made again, its result with its multipliers and its trajectory (evaluated
    again on that problem).

    Raises
    ------
    ResumeError
        When the stored rung's configuration differs from the problem's (other than
        in :data:`NOT_THE_PROBLEM`), or its point does not give its criterion there
        again (another version of the problem).
    """
    from armswing.gait.nlp.duals import Duals
    from armswing.gait.results.result import GaitResult

    knots = int(data["knots"])
    problem = rungs.problem(knots, int(data["samples"]), data["constraint_instants"])
    result = GaitResult.from_dict(data["result"], f"the stored rung K = {knots}")
    x = np.asarray(result.params, dtype=float)
    if problem.samples != int(data["samples"]) or x.size != problem.layout.size:
        raise ResumeError(f"the stored rung K = {knots} ({x.size} decision values on "
                         f"{data['samples']} instants) is not a point of this ladder's "
                         f"problem ({problem.layout.size} on {problem.samples})")  # fmt: skip
    now = _problem_settings({**problem.config.to_dict(), "speed": float(V)})
    stored = _problem_settings(result.config)
    changed = sorted(k for k in {*now, *stored} if now.get(k) != stored.get(k))
    if changed:
        raise ResumeError(f"the stored rung K = {knots} solved another problem: these "
                          f"entries are not this ladder's: {', '.join(changed)}")  # fmt: skip
    again = problem.evaluate(x, V)
    if not np.isclose(again.criterion, result.criterion, rtol=RESTORE_RTOL, atol=0.0):
        raise ResumeError(f"the stored rung K = {knots} gives {again.criterion:.10g} on this "
                         f"ladder's problem at {V:g} m/s, not its stored "
                         f"{result.criterion:.10g}: another version of the problem")  # fmt: skip
    result.trajectory, result.trajectory_t = again.rows, again.t
    if data.get("duals") is not None:
        result.duals = Duals.from_dict(data["duals"])
    return Rung(knots, result, problem, str(data.get("start", "climb")),
                float(data.get("time_s", 0.0)))  # fmt: skip


@dataclass
class Ladder:
    """A solved ladder.

    Attributes
    ----------
    paper : GaitResult
        The quartic on the configuration's own grid (what the rest of the toolkit
        reports for the quartic).
    climb : list of Rung
        The climb on the ladder's grid: the quartic there, then each rung from the
        one below (with the constraint-only instants found so far).
    rungs : list of Rung
        The reported sequence, every rung on the same problem (grid ``samples`` and
        constraint-only instants) as the others; empty when no rung above the
        quartic was solved.
    rises : list of int
        Rungs whose reported criterion is above the one below (IPOPT left its
        start's basin from both starts): reported, never hidden.
    failed : Rung or None
        The climb's rung that found no feasible optimum (the climb stopped there).
    """

    paper: object
    climb: list[Rung] = field(default_factory=list)
    rungs: list[Rung] = field(default_factory=list)
    rises: list[int] = field(default_factory=list)
    failed: Rung | None = None

    @property
    def samples(self) -> int:
        """Instants of the common grid ``N*``."""
        return self.rungs[-1].problem.samples if self.rungs else self.climb[0].problem.samples

    @property
    def results(self) -> list:
        """The reported results, quartic first (the climb's when no common phase)."""
        return [r.result for r in (self.rungs or self.climb)]


def common_phase(rungs: Rungs, climb: list[Rung], V: float, progress=None, log=None,
                 done: list[Rung] | None = None,
                 solved: Callable[[list[Rung]], None] | None = None,
                 unfinished: Callable | None = None, resumed=None) -> list[Rung]:  # fmt: skip
    """Every rung of ``climb`` on its last rung's problem (grid and constraint-only
    instants). A rung climbed on that very problem from the rung below as reported is
    kept; any other is solved there from the reported rung below (laid in) and from
    its own climb optimum, the lower feasible one kept; one still above the rung below
    gets the starts of :func:`rescue_tries`, and so does the first rung, which has no
    rung below, when it comes out infeasible or more than :data:`FIRST_RUNG_RISE` above
    its own climb optimum.

    A solve that needs constraint-only instants the others lack (:meth:`Rungs.settle`),
    or a rescue whose lowest feasible optimum does (the trust region's, mended between
    the instants), starts the phase again with them (:data:`COMMON_PASSES` passes at
    most); that optimum, which lies on the new problem, is one more start of its rung
    there. Feasible optima are preferred to infeasible ones, the lower of each kept.

    ``solved`` is called with the phase's rungs so far after each one (:func:`saved_rung`
    stores them); ``done``, such rungs of a phase stopped on the way, are taken as they
    are where they lie on this phase's problem (the phase starts on theirs), but for a
    first rung these rules would have rescued, which is solved again (:func:`_kept`).
    ``unfinished`` is called, while a rung is being solved, with its starts so far
    (:class:`armswing.gait.ladder.unfinished.UnfinishedCommonRung`, after each start and each
    kept box solve of its rescue's trust region); ``resumed``, such a rung of a phase
    stopped on the way, is gone on with when it is the first rung this phase solves, on
    its problem and from the same rung below (the phase starts on its problem when the
    stored rungs lie on another: it is of a pass started again since).
    """
    from armswing.gait.ladder.unfinished import CommonStarts

    done = list(done or [])
    top = rungs.like(climb[-1].knots, done[0].problem) if done else climb[-1].problem
    if resumed is not None:  # the pass a stopped rung was solved in
        on = rungs.problem(climb[-1].knots, resumed.samples, resumed.instants)
        if on is not top and log is not None:
            log(f"ladder: common phase goes on on {on.samples} instants with "
                f"{on.constraint_instants.size} constraint-only instant(s), where its "
                f"K = {resumed.knots} was stopped")  # fmt: skip
        top = on
    out: list[Rung] = []
    carried: dict[int, tuple[str, object, object]] = {}  # what a restart was found with
    for _ in range(COMMON_PASSES):
        out, restart, same = [], None, True
        for i, own in enumerate(climb):
            problem = rungs.like(own.knots, top)
            stored = done[i] if i < len(done) else None
            if _kept(stored, own, problem, first=not out):
                out.append(stored)  # solved here before the phase was stopped
                same = same and stored.start == own.start
                if not stored.result.success:
                    break
                continue
            rose = bool(out) and own.result.criterion > out[-1].result.criterion
            climbed_here = same and own.problem is problem  # from the reported rung below
            if climbed_here and not rose:
                out.append(own)
                if solved is not None:
                    solved(out)
                continue
            same = False
            anchor = out[-1].result.criterion if out else own.result.criterion
            starts = CommonStarts(own.knots, anchor, problem, unfinished, resumed)
            if resumed is not None and log is not None:
                log(f"ladder: common phase K = {own.knots} goes on from its "
                    f"{len(resumed.starts)} stored start(s)" if starts.resumed else
                    f"ladder: the stored unfinished common rung K = {resumed.knots} is not "
                    f"this phase's K = {own.knots} from the same rung below; solving it "
                    f"afresh")  # fmt: skip
            resumed = None  # (the first rung solved is the stopped one, or none is)
            tries: list[tuple[str, object]] = []
            if out and not climbed_here:  # (else the climb made that very solve)
                below = out[-1]
                tries.append(("previous rung", starts.made(
                    "previous rung", rungs.from_rung, problem, V, below.result, below.problem,
                    progress, log)))  # fmt: skip
            if own.problem is problem:
                tries.append(("climb", own.result))
            else:
                tries.append(("own optimum", starts.made(
                    "own optimum", rungs.from_rung, problem, V, own.result, own.problem,
                    progress, log)))  # fmt: skip
            if own.knots in carried and carried[own.knots][2] is problem:
                tries.append(carried[own.knots][:2])  # found here by the pass before
            good = [t for t in tries if t[1].success]
            if not good:  # between-instant violations: constraint generation from the best
                name, res = min(tries, key=lambda t: t[1].max_violation)
                res, settled = rungs.settle(problem, V, res, progress, log)
                if settled is not problem and res.success:
                    restart, carried[own.knots] = settled, (name, res, settled)
                    break
                good = [(name, res)]
            name, res = min(good, key=_feasible_first)
            if _left_basin(res, out[-1] if out else None, own):  # more starts
                more = rescue_tries(rungs, problem, V, out[-1] if out else own, climb, own,
                                    progress, log, starts=starts)  # fmt: skip
                tries += [(n, r) for n, r, _ in more]
                good += [(n, r) for n, r, p in more if r.success and p is problem]
                name, res = min(good, key=_feasible_first)
                # a feasible optimum lower still, with constraint-only instants this
                # problem lacks (the trust region's mended between the instants)
                moved = [t for t in more if t[1].success and t[2] is not problem]
                low = min(moved, key=_feasible_first, default=None)
                if low is not None and _feasible_first(low) < _feasible_first((name, res)):
                    restart, carried[own.knots] = low[2], low
                    break
            out.append(Rung(own.knots, res, problem, name, starts.time_s))
            if solved is not None:
                solved(out)
            if log is not None:
                log(f"ladder: common phase K = {own.knots}: {res.criterion:.6g} "
                    f"{'feasible' if res.success else 'not feasible'} (from {name}, "
                    f"{len(tries)} start(s), {out[-1].time_s:.0f} s)")  # fmt: skip
            if not res.success:
                break
        if restart is None:
            return out
        top = rungs.like(climb[-1].knots, restart)
        if log is not None:
            log(f"ladder: common phase again on {top.samples} instants with "
                f"{top.constraint_instants.size} constraint-only instant(s)")  # fmt: skip
    return out


def rescue_tries(rungs: Rungs, problem, V: float, below: Rung, climb: list[Rung], own: Rung,
                 progress=None, log=None, *,
                 starts) -> list[tuple[str, object, object]]:  # fmt: skip
    """More starts for a rung whose optimum came out above the rung below's (whose
    point its family contains, so IPOPT left that basin): the rung below's point
    without its multipliers (IPOPT's own barrier path from there), the same point in a
    trust region made feasible between the instants (:meth:`Rungs.boxed`, which keeps
    IPOPT in that basin; its constraint generation may add constraint-only
    instants), and the climb's next richer rung fitted down to this family (least
    squares), when there is one. For the common phase's first rung ``below`` is ``own``
    (its own climb optimum stands in for the rung below). Returns ``(name, result,
    problem it solves)``. Each start goes through ``starts``, the rung's
    :class:`armswing.gait.ladder.unfinished.CommonStarts` (which keeps it and goes on with a
    stopped one)."""
    anchor = "own optimum" if below is own else "previous rung"
    if log is not None:
        what = "its own optimum" if below is own else f"K = {below.knots}"
        log(f"ladder: K = {own.knots} came out above {what}; more starts")
    from_below = (V, below.result, below.problem, progress, log)
    name = f"{anchor}, point alone"
    tries = [(name, starts.made(name, rungs.from_point, problem, *from_below), problem)]
    name = f"{anchor}, trust region"
    tries.append((name, *starts.boxed(name, rungs.boxed, problem, *from_below)))
    above = [r for r in climb if r.knots > own.knots]
    if above:
        name = "next rung fitted down"
        tries.append((name, starts.made(name, rungs.from_point, problem, V, above[0].result,
                                        above[0].problem, progress, log), problem))  # fmt: skip
    return tries


def quartic_on(rungs: Rungs, common, V: float, paper, problem, progress=None,
               log=None) -> tuple[str, object, object]:  # fmt: skip
    """The quartic optimum ``paper`` (of ``problem``, the configuration's grid) solved on
    the ladder's grid ``common``, the climb's first rung: from its point and
    multipliers (:meth:`Rungs.from_rung`), made feasible between the instants. One that
    comes out infeasible or more than :data:`FIRST_RUNG_RISE` above ``paper`` has left
    the quartic's basin and gets two more starts: the point alone, and a trust region
    around it (:meth:`Rungs.boxed`); the lowest feasible is kept. Returns ``(start,
    result, problem it solves)``, ``start`` ``"climb"`` or the rescue's name.

    Measured on the sweep's 30 other cases that had climbed: the quartic on 257
    graded instants comes out within -0.006 % to +0.073 % of the 51 even instants'
    optimum; held 0.9 m/s came out at 1373.99 against 850.724 (+61.5 %, 591
    iterations), and the climb then stayed in that basin (K = 1 1176.32, K = 3
    905.745, K = 7 867.859).
    """
    result = rungs.from_rung(common, V, paper, problem, progress, log)
    result, settled = rungs.settle(common, V, result, progress, log)
    tries = [("climb", result, settled)]
    if _risen(result, paper):
        if log is not None:
            log(f"ladder: the quartic on {common.samples} instants came out at "
                f"{result.criterion:.6g} ({'feasible' if result.success else 'not feasible'}; "
                f"{paper.criterion:.6g} on the configuration's grid); more starts")  # fmt: skip
        alone = rungs.from_point(common, V, paper, problem, progress, log)
        tries.append(("quartic, point alone", *rungs.settle(common, V, alone, progress, log)))
        tries.append(("quartic, trust region",
                      *rungs.boxed(common, V, paper, problem, progress, log)))  # fmt: skip
    return min(tries, key=_feasible_first)


def stale_climb(climb: list[Rung], paper) -> bool:
    """Whether a stored ``climb`` starts from a quartic that :func:`quartic_on` would
    have solved again (outside the basin of the quartic optimum ``paper``): such a
    climb, and any common phase above it, is to be climbed again."""
    return bool(climb) and _transfer_left(climb[0], paper)


def _transfer_left(first: Rung, paper) -> bool:
    """Whether the climb's first rung, the quartic on the ladder's grid, left the basin
    of the quartic optimum ``paper``: infeasible, or more than :data:`FIRST_RUNG_RISE`
    above it, and not already one of :func:`quartic_on`'s rescue starts."""
    return ", " not in first.start and _risen(first.result, paper)


def _risen(res, reference) -> bool:
    """Whether ``res`` is infeasible or more than :data:`FIRST_RUNG_RISE` above the
    feasible ``reference`` (never, when ``reference`` is infeasible)."""
    if not reference.success:
        return False
    return not res.success or res.criterion > reference.criterion * (1.0 + FIRST_RUNG_RISE)


def _left_basin(res, below: Rung | None, own: Rung) -> bool:
    """Whether the common phase's optimum ``res`` of rung ``own`` left its start's basin:
    above the rung below's (whose point its family contains), or, for the first rung,
    infeasible or more than :data:`FIRST_RUNG_RISE` above its own feasible climb optimum."""
    if below is not None:
        return res.criterion > below.result.criterion
    return _risen(res, own.result)


def _kept(stored: Rung | None, own: Rung, problem, first: bool) -> bool:
    """Whether a rung ``stored`` by a common phase stopped on the way stands for rung
    ``own`` on ``problem``: the same rung on the same problem, and, when it is the first
    rung and was not rescued, one this phase would not rescue (:func:`_left_basin`)."""
    if stored is None or stored.knots != own.knots or stored.problem is not problem:
        return False
    rescued = ", " in stored.start  # (the names of rescue_tries's starts)
    return not (first and not rescued and _left_basin(stored.result, None, own))


def _feasible_first(t: tuple) -> tuple[bool, float]:
    """Sort key of ``(name, result, …)``: feasible before infeasible, then lower."""
    return (not t[1].success, t[1].criterion)


def rises(sequence: list[Rung]) -> list[int]:
    """Indices of rungs whose criterion is above the one below (both feasible)."""
    return [
        i for i in range(1, len(sequence))
        if sequence[i].result.success and sequence[i - 1].result.success
        and sequence[i].result.criterion > sequence[i - 1].result.criterion
    ]  # fmt: skip


def common_samples(config, knots: list[int]) -> int:
    """Instants of the ladder's grid: those the top rung's family needs
    (:func:`armswing.gait.paths.families.sampled_config`), at least the configuration's."""
    top = max(knots, default=0)
    return int(sampled_config(rung_config(config, top)).grid.samples)


def climb_ladder(
    config,
    knots: list[int],
    start=None,
    progress: Callable | None = None,
    log: Callable[[str], None] | None = None,
    rung: Callable[[int, object], None] | None = None,
    stop: Callable[[list[Rung]], bool] | None = None,
    rungs: Rungs | None = None,
    climbed: Callable[[Rung], None] | None = None,
    resume: list[Rung] | None = None,
    common_done: list[Rung] | None = None,
    common_solved: Callable[[list[Rung]], None] | None = None,
    unfinished: Callable | None = None,
    resume_rung=None,
    common_unfinished: Callable | None = None,
    resume_common=None,
) -> Ladder:
    """The quartic (the configured search, or ``start``) on the configuration's grid;
    the quartic again on the grid of the top rung (:func:`common_samples`,
    :func:`quartic_on`); each of ``knots`` from the one below on that grid
    (:meth:`Rungs.climb`); then :func:`common_phase`, which solves again only the rungs
    whose problem the climb changed since (constraint-only instants added above them,
    or a grid refined).

    The climb stops at the first rung without a feasible optimum (it is not part of
    the reported sequence), or when ``stop(climb)`` says so after a rung.
    ``climbed`` is called with each rung the climb keeps (the quartic on the common
    grid first; :func:`saved_rung` stores one). ``resume``, a climb kept so far
    (:func:`restored_rung`), goes on from its last rung: the rungs of ``knots`` up to
    that one are not solved again, unless its first rung is one :func:`quartic_on`
    would have solved again (then the climb starts afresh). ``common_solved`` and
    ``common_done`` are :func:`common_phase`'s ``solved`` and ``done``: its rungs as it
    solves them, and those of a phase stopped on the way. ``unfinished`` is called with
    the climb's rung in its trust region after each solve there
    (:meth:`Rungs.climb`'s ``stopped``, its ``time_s`` the rung's time so far), and
    ``resume_rung``, such a rung, is gone on with when it is the next rung from the
    same rung below (else that rung is climbed afresh). ``common_unfinished`` and
    ``resume_common`` are :func:`common_phase`'s ``unfinished`` and ``resumed``.

    Raises
    ------
    ResumeError
        When ``resume`` is on fewer instants than the rungs of ``knots`` need.
    """
    import time

    from armswing.gait.search.solve import solve

    rungs = Rungs(config) if rungs is None else rungs
    V = float(config.speed)
    problem = rungs.problem(0)
    paper = start or solve(problem, speed=V, progress=progress, log=log)
    ladder = Ladder(paper, [Rung(0, paper, problem)])
    if rung is not None:
        rung(0, paper)
    if not paper.success or not knots:
        return ladder
    samples = common_samples(config, knots)
    if resume and resume[0].problem.samples < samples:
        raise ResumeError(f"the stored climb is on {resume[0].problem.samples} instants; "
                          f"this ladder's rungs need {samples}")  # fmt: skip
    if resume and stale_climb(resume, paper):
        if log is not None:
            log(f"ladder: the stored climb starts from a quartic at "
                f"{resume[0].result.criterion:.6g}, outside the basin of the quartic's "
                f"{paper.criterion:.6g}; climbing again")  # fmt: skip
        resume, common_done = None, None
    if resume:
        ladder.climb = list(resume)
        knots = [k for k in knots if k > resume[-1].knots]
        if stop is not None and stop(ladder.climb):
            knots = []
    else:
        tic = time.perf_counter()
        common = rungs.problem(0, samples)
        if common is not problem:
            name, result, common = quartic_on(rungs, common, V, paper, problem, progress, log)
            ladder.climb = [Rung(0, result, common, name, time.perf_counter() - tic)]
            if not result.success:
                ladder.failed = ladder.climb[0]
                return ladder
        if climbed is not None:
            climbed(ladder.climb[0])
    if resume_rung is not None and not _goes_on(resume_rung, knots, ladder.climb[-1]):
        if log is not None:
            log(f"ladder: the stored unfinished rung K = {resume_rung.knots} is not the "
                f"next rung from K = {ladder.climb[-1].knots}; climbing it afresh")  # fmt: skip
        resume_rung = None
    for k in knots:
        below = ladder.climb[-1]
        tic = time.perf_counter()
        spent = resume_rung.time_s if resume_rung is not None else 0.0

        def stopped(u, tic=tic, spent=spent) -> None:
            u.time_s = spent + time.perf_counter() - tic
            unfinished(u)

        result, problem = rungs.climb(k, V, below.result, below.problem, progress, log,
                                      stopped if unfinished is not None else None,
                                      resume_rung)  # fmt: skip
        resume_rung = None
        step = Rung(k, result, problem, "climb", spent + time.perf_counter() - tic)
        if rung is not None:
            rung(k, result)
        if not result.success:
            if log is not None:
                why = next((s.reason for s in result.starts if s.reason), result.message)
                log(f"ladder: K = {k} found no feasible optimum ({why}); stopping there")
            ladder.failed = step
            break
        ladder.climb.append(step)
        if climbed is not None:
            climbed(step)
        if stop is not None and stop(ladder.climb):
            break
    if len(ladder.climb) > 1:
        ladder.rungs = common_phase(rungs, ladder.climb, V, progress, log, common_done,
                                    common_solved, common_unfinished, resume_common)  # fmt: skip
        ladder.rises = rises(ladder.rungs)
    return ladder


def _goes_on(unfinished, knots: list[int], below: Rung) -> bool:
    """Whether the stored ``unfinished`` rung is the first of ``knots`` climbed from
    ``below`` (its criterion)."""
    first = knots[0] if knots else None
    return unfinished.knots == first and unfinished.below == below.result.criterion


def solve_ladder(
    config,
    progress: Callable | None = None,
    log: Callable[[str], None] | None = None,
    rung: Callable[[int, object], None] | None = None,
    start=None,
) -> list:
    """Solve the quartic (the configured search), then each rung of
    :func:`ladder_knots` from the previous optimum, then every rung again on the
    same problem (:func:`climb_ladder`).

    Parameters
    ----------
    config : Config
        Its ``paths.knots`` is the top rung (``paths.degree`` is kept).
    progress, log : callable, optional
        Passed to :func:`armswing.gait.search.solve.solve`.
    rung : callable, optional
        Called with ``(knots, result)`` after each rung of the climb.
    start : GaitResult, optional
        A quartic optimum to start from instead of solving the quartic.

    Returns
    -------
    list of GaitResult
        One per rung of the common phase, the quartic (on the common grid) first;
        each result's ``search["ladder"]`` lists the rungs so far (``knots``,
        ``criterion``, ``success``, ``time_s``, ``samples``, ``start``) and
        ``search["ladder_paper"]`` the quartic on the configuration's own grid and
        ``search["constraint_instants"]`` the problem's constraint-only instants.
    """
    ladder = climb_ladder(config, ladder_knots(int(config.paths.knots)), start, progress, log,
                          rung)  # fmt: skip
    sequence = ladder.rungs or ladder.climb
    history: list[dict] = []
    paper = {**_entry(0, ladder.paper), "samples": ladder.climb[0].problem.samples}
    for step in sequence:
        history.append({**_entry(step.knots, step.result), "samples": step.problem.samples,
                        "start": step.start})  # fmt: skip
        instants = step.problem.constraint_instants.tolist()
        step.result.search = {**step.result.search, "ladder": list(history),
                              "ladder_paper": paper, "constraint_instants": instants}  # fmt: skip
    return [s.result for s in sequence]


def _entry(knots: int, result) -> dict:
    return {
        "knots": knots,
        "criterion": float(result.criterion),
        "success": bool(result.success),
        "time_s": float(result.solve_time_total_s),
    }
