"""The atlas's two kinds of task, run in worker processes: the distinct optima at an
anchor speed (a thorough search), and one optimum followed along the speed.

A task takes and returns plain JSON data, so that any executor (a process pool, Dask)
can run it and its outcome can be stored as it is.

Following an optimum (:func:`follow`): from the last two points, the next one is
predicted along their secant and solved for from there, with the last multipliers.
A step is kept when IPOPT converged near the prediction (:data:`JUMP_POSE`,
:data:`JUMP_RATE`); otherwise it is halved, down to :data:`MIN_STEP`. Points are
kept at the atlas's speeds; the steps between are only the way there. Every piece
says why it ended (:data:`ENDS`):

- ``range``: the last speed of the range was reached;
- ``merged``: it reached an optimum another anchor found (``joins``), whose own
  following goes on;
- ``not_gait``: two atlas speeds in a row gave optima that are not gaits (one alone
  is a gap and following goes on);
- ``fold``: the speed along the branch turns back. Where a step of :data:`MIN_STEP`
  fails, the branch's KKT points are followed on by pseudo-arclength in
  (decision vector, speed) (:mod:`armswing.gait.solver.arclength`) from the last
  optimum, through any change of the active set. A fold is where the tangent's speed
  component changes sign, located to :data:`armswing.gait.solver.arclength.FOLD_TOL`;
  beyond it the branch is saddle points, which IPOPT does not return. Where they turn
  once more into minima (a second fold), that minimum is followed on the way the piece
  went (``turned``, up to :data:`MAX_TURNS` a piece);
- ``solver``: the KKT points could not be followed either (the corrector failed at
  its smallest step, or they left the range without turning). Where they pass the
  failed step still minima, IPOPT goes on from there: the failure was IPOPT's, not
  the branch's end.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from armswing.config import config_from_dict
from armswing.gait import GaitProblem, solve
from armswing.gait.nlp.duals import Duals, WarmStart
from armswing.gait.paths.families import family_of
from armswing.gait.results.reference import reference_from_result
from armswing.gait.search.branches import POINT_BOX
from armswing.gait.search.optima import DISTINCT
from armswing.gait.search.validity import CONVERGED
from armswing.gait.solver.arclength import KKTSystem, Passage
from armswing.model.biped import Biped
from armswing.verify.poincare import return_map
from armswing.verify.simulation import HybridSimulator

#: a continuation step is kept when its optimum lies within this of the prediction:
#: positions and angles (m, rad) …
JUMP_POSE = 0.1
#: … and rates (rad/s)
JUMP_RATE = 0.5
#: two solutions at one speed closer than this (largest entry) are one point
SAME_POINT = 1e-4
#: the smallest continuation step (m/s); where it fails, the KKT points are followed
MIN_STEP = 0.05 / 16
#: an anchor's gait is solved again within this box about itself, so that it stays
#: that gait; one that still is not (the identity rule) is not followed
ANCHOR_BOX = POINT_BOX
#: the words a followed piece ends with
ENDS = ("range", "merged", "not_gait", "fold", "solver")
#: the second folds one following task goes on from at most
MAX_TURNS = 2
#: how far beyond a failed step (m/s) the KKT points must stay minima for IPOPT to go on
PASS_SPAN = 2 * MIN_STEP
#: the KKT passages one atlas speed is reached by at most
MAX_PASSES = 8
#: the size of the perturbation whose growth checks the radius (rad, rad/s)
RADIUS_STEP = 1e-4
#: the simulated steps over which a perturbation's growth is measured
GROWTH_STEPS = 4
#: a perturbation smaller than this (rad, rad/s) is below the integrator's noise
GROWTH_NOISE = 1e-8
#: a measured growth confirms a radius within this (relative) …
GROWTH_AGREEMENT = 0.25
#: … plus this (absolute): small radii decay towards the integrator's noise
GROWTH_FLOOR = 0.05
#: a radius and a growth both below this agree that the loop contracts strongly
SMALL_RADIUS = 0.2

#: the problems of this process, by configuration and mode (built once per worker)
_PROBLEMS: dict[str, GaitProblem] = {}
#: their KKT systems and rows' names, by problem (built at a branch's first failure)
_SYSTEMS: dict[int, tuple[KKTSystem, tuple]] = {}
#: the speeds (m/s) KKT points are followed within
SPEED_RANGE = (0.05, 2.5)


def _problem(config: dict[str, Any], mode: str) -> GaitProblem:
    """The problem of ``config`` (its solver section as the atlas sets it) in ``mode``."""
    key = repr(sorted(config.items())) + mode
    if key not in _PROBLEMS:
        _PROBLEMS[key] = GaitProblem(config_from_dict({**config, "mode": mode}, "atlas"))
    return _PROBLEMS[key]


def anchor(spec: dict[str, Any]) -> dict[str, Any]:
    """The distinct gaits the configuration's search (the atlas's: thorough) finds at
    ``spec["speed"]`` for ``spec["mode"]``: decision vector, criterion, step length."""
    problem = _problem(spec["config"], spec["mode"])
    V = float(spec["speed"])
    result = solve(problem, speed=V)
    optima = [
        {"params": o.params, "criterion": o.criterion, "step_length": o.step_length}
        for o in result.optima
        if o.success and o.params is not None
    ]
    return {"mode": spec["mode"], "speed": V, "optima": optima}


def follow(spec: dict[str, Any]) -> dict[str, Any]:
    """Follow one optimum along the speed.

    ``spec``: ``config``, ``mode``, ``speed`` and ``params`` (the optimum), ``speeds``
    (the atlas's speeds the branch is recorded at, in the direction followed, the
    first being ``speed``), ``grid`` (every speed of the atlas, for a half that comes
    on from a second fold; default ``speeds``) and ``stops`` (speed -> list of
    ``[criterion, step_length]``: other known optima where following ends if the
    branch reaches one).

    Returns ``points`` (dicts as :class:`armswing.gait.branches.AtlasPoint`), ``end``
    (one of :data:`ENDS`), ``joins`` (the optimum reached, as ``[speed, index]``, or
    None), ``fold`` (the turning point's speed bracket, or None) and ``turned`` (the
    minimum the saddle half turns into at a second fold, followed on the same way: an
    outcome of the same form, with that fold's bracket as ``fold_back``, or None).
    """
    problem = _problem(spec["config"], spec["mode"])
    speeds = [float(v) for v in spec["speeds"]]
    grid = sorted(float(v) for v in spec.get("grid", speeds))
    stops = {round(float(v), 9): lists for v, lists in spec.get("stops", {}).items()}
    first = _solve(problem, speeds[0], np.asarray(spec["params"], float), None, ANCHOR_BOX)
    known = spec.get("criterion"), spec.get("step_length")
    if (
        first is not None
        and None not in known  # the anchor's gait, not a neighbour's
        and not DISTINCT(known[0], first.criterion, known[1], first.step_length)
    ):
        first = None
    if first is None:
        return _ending([], "solver")
    return _leg(
        problem,
        [(speeds[0], first)],
        [_point(first, speeds[0])],
        speeds[1:],
        grid,
        stops,
        MAX_TURNS,
    )


def _ending(points: list, end: str, joins=None, fold=None, turned=None) -> dict[str, Any]:
    """A piece's outcome (:func:`follow`)."""
    return {"points": points, "end": end, "joins": joins, "fold": fold, "turned": turned}


def _leg(
    problem, trail: list, points: list, targets: list, grid: list, stops: dict, turns: int
) -> dict[str, Any]:
    """Follow ``trail`` through ``targets`` (atlas speeds in one direction), keeping a
    point at each; the outcome as :func:`follow` returns it."""
    for target in targets:
        reached, passes = _walk(problem, trail, target), 0
        while reached is None:  # the smallest step failed: follow the KKT points on
            V, r = trail[-1]
            passes += 1
            span = min(PASS_SPAN, abs(target - V))  # never beyond the target
            passage = _beyond(problem, V, r, target, span) if passes <= MAX_PASSES else None
            if passage is None or (not passage.folds and passage.kind != "through"):
                return _ending(points, "solver")
            if passage.kind == "through":
                resumed = _resume(problem, passage.last)
                if resumed is None:
                    return _ending(points, "solver")
                trail[:] = [trail[-1], resumed]
                at_target = math.isclose(resumed[0], target, abs_tol=1e-12)
                reached = resumed[1] if at_target else _walk(problem, trail, target)
                continue
            turned, way = None, math.copysign(1.0, target - V)
            if passage.resumed is not None and turns > 0:
                again = _resume(problem, passage.resumed)
                if again is not None:
                    on = sorted(
                        (v for v in grid if (v - again[0]) * way > 0), key=lambda v: way * v
                    )
                    turned = _leg(problem, [again], [], on, grid, stops, turns - 1)
                    turned["fold_back"] = list(passage.folds[1])
            return _ending(points, "fold", fold=list(passage.fold), turned=turned)
        points.append(_point(reached, target))
        hit = _known(points[-1], stops.get(round(target, 9), []))
        if hit is not None:
            return _ending(points, "merged", joins=[target, hit])
        if len(points) >= 2 and not (points[-1]["success"] or points[-2]["success"]):
            return _ending(points, "not_gait")
    return _ending(points, "range")


def _beyond(problem, V: float, result, target: float, span: float) -> Passage | None:
    """The branch's KKT points followed from the optimum ``result`` at ``V`` towards
    ``target`` (:meth:`KKTSystem.follow`), or None when that optimum is not a regular
    KKT point."""
    system, _ = _kkt_system(problem)
    try:
        start = system.start(np.asarray(result.params, float), V, target - V)
    except ArithmeticError:
        return None
    return system.follow(start, span, SPEED_RANGE)


def _resume(problem, point) -> tuple[float, Any] | None:
    """IPOPT's optimum at a KKT point's speed from its decision vector and
    multipliers (within :data:`ANCHOR_BOX`), as a trail entry, when it is that point
    (the jump test)."""
    system, rows = _kkt_system(problem)
    lam = np.zeros(system.rows)
    lam[point.active] = point.lam
    duals = Duals(lam[: len(rows)], lam[len(rows) :], rows)
    r = _solve(problem, point.V, point.x, duals, ANCHOR_BOX)
    if r is None or not _near(problem, np.asarray(r.params, float), point.x):
        return None
    return point.V, r


def _kkt_system(problem) -> tuple[KKTSystem, tuple]:
    """The KKT system of ``problem``'s NLP and its rows' names (built once per
    problem and process)."""
    if id(problem) not in _SYSTEMS:
        tr = problem.transcription("sx")
        _SYSTEMS[id(problem)] = (KKTSystem(tr), tr.rows)
    return _SYSTEMS[id(problem)]


def _walk(problem, trail: list, target: float):
    """Continue ``trail`` (speed, result pairs, last one current) to ``target`` in
    steps halved as needed; the result at ``target`` or None (the branch ends; the
    trail then ends at the last point reached)."""
    V = trail[-1][0]
    h = target - V
    while not math.isclose(V, target, abs_tol=1e-12):
        h = math.copysign(min(abs(h), abs(target - V)), target - V)
        (V0, r0), prev = trail[-1], trail[-2] if len(trail) > 1 else None
        x0 = np.asarray(r0.params, float)
        predicted = x0
        if prev is not None:
            predicted = x0 + (x0 - np.asarray(prev[1].params, float)) * h / (V0 - prev[0])
        r = _solve(problem, V0 + h, predicted, r0.duals)
        if r is None or not _near(problem, np.asarray(r.params, float), predicted):
            if abs(h) <= MIN_STEP * (1 + 1e-9):
                return None  # not even the smallest step
            h = math.copysign(max(abs(h) / 2, MIN_STEP), h)
            continue
        V = V0 + h
        trail.append((V, r))
        del trail[:-2]
        h *= 2  # the next step may be longer again
    return trail[-1][1]


def _solve(problem, V: float, x0: np.ndarray, duals, radius: float | None = None):
    """The warm solve from ``x0`` at ``V`` (within ``radius`` of it if given); None
    unless IPOPT converged to finite numbers."""
    r = solve(problem, speed=V, starts=0, initial_guesses=[WarmStart(x0, duals, radius)])
    if r.status not in CONVERGED or not r.params or not math.isfinite(r.criterion):
        return None
    return r


def _near(problem, x: np.ndarray, predicted: np.ndarray) -> bool:
    """Whether an optimum lies near the prediction (the same branch)."""
    parts = problem.layout.unpack(np.arange(problem.layout.size))
    gap = np.abs(x - predicted)
    rates = np.zeros(x.size, bool)
    rates[parts.dq_minus] = True
    return bool(gap[~rates].max() <= JUMP_POSE and gap[rates].max() <= JUMP_RATE)


def _known(point: dict[str, Any], known: list) -> int | None:
    """The index of the known optimum ``point`` is, or None."""
    for i, (criterion, step) in enumerate(known):
        if DISTINCT(criterion, point["criterion"], step, point["step_length"]):
            return i
    return None


def _point(result, V: float) -> dict[str, Any]:
    """An atlas point of a solve's optimum (its return map not computed yet)."""
    return {
        "speed": V,
        "params": list(result.params),
        "criterion": result.criterion,
        "criterion_arms": result.criterion_arms,
        "step_length": result.step_length,
        "period": result.period,
        "success": bool(result.success),
        "radius": None,
    }


def radii(spec: dict[str, Any]) -> dict[str, Any]:
    """The closed loop's return map at points of one branch: ``spec``: ``config``,
    ``mode``, ``points`` (``[speed, params]`` pairs). Each point is solved again from
    itself (IPOPT stops at once) to have the gait to simulate. Returns ``radii`` and
    ``decays`` (:func:`closed_loop_radius`), point by point."""
    problem = _problem(spec["config"], spec["mode"])
    radii_, decays = [], []
    for V, params in spec["points"]:
        r = _solve(problem, float(V), np.asarray(params, float), None)
        radius, decay = (None, None) if r is None else closed_loop_radius(problem, r)
        radii_.append(radius)
        decays.append(decay)
    return {"radii": radii_, "decays": decays}


def closed_loop_radius(problem, result) -> tuple[float | None, float | None]:
    """The closed loop's return map at a gait, with ``armswing-verify``'s gains.

    The loop is ``armswing-verify``'s computed-torque feedback with the configuration's
    gains (:func:`armswing.verify.simulation.feedback_gains`): by default scaled to the
    gait's period (critically damped, ``verify.time_constants`` time constants per
    step), so that its radius is a property of the gait, not of gains made for another
    step duration.

    Returns the spectral radius of the linearized step map (central differences of
    the whole simulated step: stance, touchdown event, impact map; ``armswing-verify``'s
    steps until two agree) and the measured per-step growth of a perturbation along
    the leading eigenvector (:func:`simulated_growth`), each None when unknown. The
    differences use one step, :data:`RADIUS_STEP`; the simulation is their check.
    """
    biped = Biped(problem.n, problem.config.model)
    ref = reference_from_result(result, biped, family_of(problem.config))
    sim = HybridSimulator(ref, biped, problem.config)
    rmap = return_map(sim, True, steps=(RADIUS_STEP,))
    value = rmap.spectral_radius
    if rmap.failed or not math.isfinite(value):
        return None, None
    return float(value), simulated_growth(sim, rmap)


def simulated_growth(sim, rmap) -> float | None:
    """The per-step growth factor of a perturbation of size :data:`RADIUS_STEP` along
    the leading eigenvector (its real part, or imaginary part when that is larger),
    measured against the unperturbed motion over :data:`GROWTH_STEPS` simulated steps:
    ``(e_k / e_0) ** (1 / k)`` at the last step ``k`` reached whose ``e_k`` is above
    :data:`GROWTH_NOISE` (the first step counts always). It checks the radius
    (equal for a linear map after enough steps); None when no step was reached."""
    eigvals, eigvecs = np.linalg.eig(rmap.jacobian)
    v = eigvecs[:, int(np.argmax(np.abs(eigvals)))]
    direction = v.real if np.linalg.norm(v.real) >= np.linalg.norm(v.imag) else v.imag
    direction = direction / np.max(np.abs(direction))
    x_ref = np.asarray(sim.ref.x_star, float)
    x = x_ref + RADIUS_STEP * direction
    e0 = float(np.max(np.abs(x - x_ref)))
    growth = None
    for k in range(1, GROWTH_STEPS + 1):
        a, b = sim.step(x, True, diagnose=False), sim.step(x_ref, True, diagnose=False)
        if a.x_next is None or b.x_next is None:
            break
        x, x_ref = a.x_next, b.x_next
        e = float(np.max(np.abs(x - x_ref)))
        if growth is not None and e < GROWTH_NOISE:
            break  # below the integrator's noise: the earlier steps measure it
        growth = (e / e0) ** (1.0 / k)
    return growth


def radius_check(radius: float | None, growth: float | None) -> str:
    """What the simulation says of a radius: ``"confirmed"`` (:func:`radius_agrees`),
    ``"both small"`` (both below :data:`SMALL_RADIUS`: the loop contracts strongly by
    both, though the simulated size differs), ``"disagrees"`` or ``"unmeasured"``."""
    if radius is None or growth is None:
        return "unmeasured"
    if radius_agrees(radius, growth):
        return "confirmed"
    return "both small" if max(radius, growth) < SMALL_RADIUS else "disagrees"


def radius_agrees(radius: float, growth: float) -> bool:
    """Whether a simulated growth confirms a radius: within :data:`GROWTH_AGREEMENT`
    (relative) plus :data:`GROWTH_FLOOR`, and on the same side of 1."""
    close = abs(growth - radius) <= GROWTH_AGREEMENT * max(radius, growth) + GROWTH_FLOOR
    return close and (radius < 1.0) == (growth < 1.0)
