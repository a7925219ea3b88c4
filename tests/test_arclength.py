"""Pseudo-arclength continuation of KKT points: exact folds, active-set events, and on
the gait problem the tangent against IPOPT's own optima at neighbouring speeds."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
from conftest import SHIPPED

from armswing import GaitProblem, solve
from armswing.config import load_config
from armswing.gait.nlp.duals import WarmStart
from armswing.gait.nlp.transcription import Transcription
from armswing.gait.search.branches import POINT_BOX, load_atlas
from armswing.gait.search.branches import SHIPPED as SHIPPED_ATLAS
from armswing.gait.solver.arclength import FOLD_TOL, KKTSystem


def _nlp(f, x, p, g=None, upper=(), box=10.0) -> Transcription:
    g = ca.SX(0, 1) if g is None else g
    return Transcription(
        x=x,
        p=p,
        f=f,
        g=g,
        lbg=np.full(len(upper), -np.inf),
        ubg=np.array(upper, float),
        lbx=np.full(x.numel(), -box),
        ubx=np.full(x.numel(), box),
        p_fixed=np.empty(0),
    )


X, P = ca.SX.sym("x"), ca.SX.sym("p", 1)


def test_a_fold_of_minima_is_located_and_its_other_half_is_saddles():
    """min x³/3 - V x: the stationary points x² = V are minima for x > 0 and maxima
    for x < 0; going down in V from x = 1, the speed turns at exactly V = 0."""
    system = KKTSystem(_nlp(X**3 / 3 - P[0] * X, X, P))
    start = system.start(np.array([1.0]), 1.0, -1.0)
    assert start.minimum and start.tangent[-1] < 0
    out = system.follow(start, 2.0, (-1.0, 2.0))
    assert out.kind == "range" and len(out.folds) == 1
    low, high = out.fold
    assert low <= 0.0 + 1e-12 and high >= -1e-12 and high - low <= FOLD_TOL
    assert out.last.x[0] < 0 and out.last.negative == 1  # the other half: a maximum
    assert abs(out.last.V - out.last.x[0] ** 2) <= 1e-9


def test_a_branch_that_turns_twice_resumes_as_a_minimum():
    """∂f/∂x = x³ - 3x - V: minima for |x| > 1, folds at (x, V) = (1, -2) and (-1, 2)."""
    system = KKTSystem(_nlp(X**4 / 4 - 1.5 * X**2 - P[0] * X, X, P))
    start = system.start(np.array([2.0]), 2.0, -1.0)
    out = system.follow(start, 5.0, (-5.0, 5.0), max_steps=1000)
    assert out.kind == "fold" and len(out.folds) == 2
    (a, b), (c, d) = out.folds
    assert a - FOLD_TOL <= -2.0 <= b + FOLD_TOL and c - FOLD_TOL <= 2.0 <= d + FOLD_TOL
    r = out.resumed
    assert r.minimum and r.x[0] < -1.0 and r.tangent[-1] < 0  # on the same way again
    assert r.x[0] ** 3 - 3 * r.x[0] == pytest.approx(r.V, abs=1e-9)


def test_active_set_events_enter_and_leave_with_the_right_multiplier():
    """min (x1 - V)² + x2² with x1 <= 1: x1 = V until V = 1, then the bound, with
    multiplier 2 (V - 1); followed both ways through V = 1."""
    x = ca.SX.sym("x", 2)
    system = KKTSystem(_nlp((x[0] - P[0]) ** 2 + x[1] ** 2, x, P, x[0], [1.0]))
    up = system.follow(system.start(np.zeros(2), 0.0, 1.0), 2.0, (-5.0, 5.0))
    assert up.kind == "through" and up.events == 1
    assert list(up.last.active) == [0] and up.last.x[0] == pytest.approx(1.0)
    assert up.last.lam[0] == pytest.approx(2 * (up.last.V - 1.0), rel=1e-9)
    start = system.start(np.array([1.0, 0.0]), 2.0, -1.0)
    down = system.follow(start, 2.0, (-5.0, 5.0))
    assert down.kind == "through" and down.events == 1 and down.last.active.size == 0
    assert down.last.x[0] == pytest.approx(down.last.V)


def test_an_equality_rows_multiplier_changes_sign_and_the_row_stays():
    """min (x1 - V)² + (x2 + 1)² with x1 = x2: its multiplier, V + 1, crosses
    zero at V = -1, where an inequality would leave; the equality row stays."""
    x = ca.SX.sym("x", 2)
    nlp = _nlp((x[0] - P[0]) ** 2 + (x[1] + 1) ** 2, x, P, x[0] - x[1], [0.0])
    nlp.lbg = np.array([0.0])
    system = KKTSystem(nlp)
    start = system.start(np.array([-1.5, -1.5]), -2.0, 1.0)  # x1 = x2 = (V - 1) / 2
    assert list(start.active) == [0]
    out = system.follow(start, 2.0, (-5.0, 5.0))
    assert out.kind == "through" and out.events == 0 and list(out.last.active) == [0]
    assert out.last.x[0] == pytest.approx((out.last.V - 1) / 2)
    assert np.sign(start.lam[0]) != np.sign(out.last.lam[0])


@pytest.fixture(scope="module")
def gait():
    problem = GaitProblem(load_config(SHIPPED / "swing_0.8.yaml", {"solver.build": "sx"}))
    result = solve(problem, speed=0.8)
    tr = problem.transcription("sx")
    system = KKTSystem(tr)
    start = system.start(np.asarray(result.params), 0.8, 1.0)
    return problem, result, start, system


def test_the_gait_optimum_is_a_regular_minimum_whose_tangent_is_ipopts_derivative(gait):
    """dx/dV from the KKT system equals the central difference of IPOPT's optima at
    0.8 ± 0.005 m/s; the objective is IPOPT's to its constraint tolerance."""
    problem, result, start, _ = gait
    assert start.minimum and start.active.size >= 1
    assert start.objective == pytest.approx(result.criterion, rel=1e-4)
    h = 0.005
    warm = [WarmStart(start.x, result.duals)]
    x = [solve(problem, speed=0.8 + s, starts=0, initial_guesses=warm).params for s in (h, -h)]
    difference = (np.asarray(x[0]) - np.asarray(x[1])) / (2 * h)
    derivative = start.tangent[: start.x.size] / start.tangent[-1]
    assert np.max(np.abs(derivative - difference)) <= 2e-3 * np.max(np.abs(difference))


def test_following_the_gait_passes_active_set_changes_onto_ipopts_optimum(gait):
    """0.05 m/s along the branch, through changes of the active set: IPOPT, started
    there, stays there (to its tolerances: a row of multiplier ~1e5 is met to 1e-8,
    which moves rates by ~1e-3 rad/s) and finds the same objective."""
    problem, result, start, system = gait
    out = system.follow(start, 0.05, (0.1, 1.7))
    assert out.kind == "through" and out.last.minimum and out.last.V >= 0.85
    r = solve(problem, speed=out.last.V, starts=0, initial_guesses=[WarmStart(out.last.x)])
    assert r.success
    assert np.max(np.abs(np.asarray(r.params) - out.last.x)) <= 5e-3
    assert abs(out.last.V - 0.85) <= 1e-12
    assert r.criterion == pytest.approx(out.last.objective, rel=1e-4)


def test_a_fold_of_the_shipped_atlas_is_found_again_where_the_minima_end():
    """The shipped atlas's first located fold, computed again from its branch's point
    nearest to it: the speed turns there (to FOLD_TOL), the minimum becomes a saddle of
    index 1."""
    atlas = load_atlas(SHIPPED_ATLAS)
    branch, side, fold = next(
        (b, k, f) for b in atlas.branches for k, f in enumerate(b.folds) if f is not None
    )
    point = branch.points[0 if side == 0 else -1]
    config = load_config(SHIPPED / f"{branch.mode}_0.8.yaml", {"solver.build": "sx"})
    problem = GaitProblem(config)
    warm = [WarmStart(point.params, None, POINT_BOX)]
    result = solve(problem, speed=point.speed, starts=0, initial_guesses=warm)
    system = KKTSystem(problem.transcription("sx"))
    way = -1.0 if side == 0 else 1.0
    start = system.start(np.asarray(result.params), point.speed, way)
    assert start.minimum
    out = system.follow(start, 1.0, (0.05, 2.5), max_steps=200)
    assert out.folds, out.kind
    low, high = out.fold
    assert high - low <= FOLD_TOL and low <= fold[1] + 1e-5 and high >= fold[0] - 1e-5
    assert out.last.negative == 1  # beyond it: a saddle, which IPOPT does not return
