"""The atlas of optima: its record and file, its branches, the shipped atlas, the
starts it gives the default search, and ``armswing-atlas``."""

import json
import os
import re
import signal
import subprocess
import sys

import casadi as ca
import numpy as np
import pytest
from conftest import SHIPPED, SMALL

from armswing import GaitProblem, solve
from armswing.atlas import trace
from armswing.atlas.analysis import branch_count, coverage, crossings, lowest, lowest_changes
from armswing.atlas.build import assemble
from armswing.config import load_config
from armswing.gait.nlp.duals import Duals
from armswing.gait.nlp.transcription import Transcription
from armswing.gait.search import branches
from armswing.gait.search.branches import (
    Atlas,
    AtlasFileError,
    AtlasPoint,
    Branch,
    atlas_from_dict,
    problem_digest,
)
from armswing.gait.search.starts import generated_points
from armswing.gait.solver.arclength import FOLD_TOL, KKTSystem
from armswing.gait.solver.ipopt import solver_of


def _point(V, params, C, d=0.3, ok=True):
    return AtlasPoint(V, tuple(params), C, 0.0, d, d / V, ok)


def test_branch_at_interpolates_linearly_and_reaches_one_step_out():
    a = _point(0.8, np.arange(16.0), 10.0)
    b = _point(0.9, np.arange(16.0) + 1.0, 20.0)
    branch = Branch("bound/1", "bound", (a, b))
    mid = branch.at(0.85, reach=0.05)
    assert mid.criterion == pytest.approx(15.0)
    np.testing.assert_allclose(mid.params, np.arange(16.0) + 0.5)
    assert branch.at(0.94, reach=0.05) is b and branch.at(0.76, reach=0.05) is a
    assert branch.at(0.96, reach=0.05) is None


def test_atlas_file_errors_name_the_file_and_key():
    good = Atlas({"digest": "x"}, (Branch("bound/1", "bound", (_point(0.8, [0.0] * 16, 1.0),)),))
    data = good.to_dict()
    assert atlas_from_dict(json.loads(json.dumps(data)), "f.json") == good
    bad = json.loads(json.dumps(data))
    bad["branches"][0]["points"][0]["params"] = [0.0] * 15
    with pytest.raises(AtlasFileError, match=r"f.json: branches\[0\].*16 finite"):
        atlas_from_dict(bad, "f.json")
    bad["branches"][0]["mode"] = "wings"
    with pytest.raises(AtlasFileError, match=r"branches\[0\].mode"):
        atlas_from_dict(bad, "f.json")
    with pytest.raises(AtlasFileError, match="format"):
        atlas_from_dict({"format": "other"}, "f.json")


def test_digest_names_the_problem_not_the_search():
    base = load_config(SHIPPED / "swing_0.8.yaml")
    same = load_config(SHIPPED / "swing_0.8.yaml", {"speed": 1.1, "mode": "held",
                       "solver.starts": 3, "solver.search": "thorough"})  # fmt: skip
    other = load_config(SHIPPED / "swing_0.8.yaml", {"limits.friction": 0.5})
    assert problem_digest(base) == problem_digest(same) != problem_digest(other)


def _piece(way, anchor, speeds, crits, end="range", joins=None, fold=None, turned=None):
    return ({"mode": "bound", "way": way, "anchor": anchor}, _leg(speeds, crits, end, joins,
                                                                  fold, turned))  # fmt: skip


def _leg(speeds, crits, end="range", joins=None, fold=None, turned=None, ok=True):
    points = [{"speed": v, "params": [0.0] * 16, "criterion": c, "criterion_arms": 0.0,
               "step_length": 0.3, "period": 0.3 / v, "success": ok, "radius": None}
              for v, c in zip(speeds, crits, strict=True)]  # fmt: skip
    return {"points": points, "end": end, "joins": joins, "fold": fold, "turned": turned}


def test_assemble_joins_pieces_that_coincide_and_keeps_other_optima_apart():
    pieces = [
        _piece("up", [0.5, 0], [0.5, 0.6, 0.7], [5.0, 6.0, 7.0], "merged", [0.7, 0]),
        _piece("down", [0.7, 0], [0.7, 0.6, 0.5], [7.0, 6.0, 5.0], "merged", [0.5, 0]),
        _piece("up", [0.7, 0], [0.7, 0.8], [7.0, 8.0], "solver"),
        _piece("down", [0.5, 0], [0.5, 0.4], [5.0, 4.0]),
        _piece("up", [0.5, 1], [0.5, 0.6], [9.0, 6.5], "not_gait"),  # another optimum
        _piece("down", [0.5, 1], [0.5], [9.0], "solver"),
    ]
    found = assemble("bound", pieces, (0.4, 0.9))
    assert [b.id for b in found] == ["bound/1", "bound/2"]
    one, two = found
    assert [p.speed for p in one.points] == [0.4, 0.5, 0.6, 0.7, 0.8]
    assert one.ends == ("range", "solver") and two.ends == ("solver", "not_gait")
    atlas = Atlas({}, tuple(found))
    assert [b.id for _, b, _ in lowest(atlas, "bound")] == ["bound/1"] * 5
    assert crossings(atlas, "bound") == []


def test_a_fold_joins_two_branches_by_their_turning_points_and_a_merge_names_its_branch():
    """A piece that turns twice (up to a fold at 0.81, back as saddles to one at 0.64)
    goes on up as another branch; each names the other at its fold."""
    on = _leg([0.7, 0.8, 0.9], [12.0, 13.0, 14.0], "range") | {"fold_back": [0.64, 0.641]}
    pieces = [
        _piece(
            "up",
            [0.5, 0],
            [0.5, 0.6, 0.7, 0.8],
            [5.0, 6.0, 7.0, 8.0],
            "fold",
            fold=[0.81, 0.813],
            turned=on,
        ),
        _piece("down", [0.5, 0], [0.5], [5.0], "range"),
        _piece("up", [0.8, 1], [0.8], [13.0], "merged", [0.9, 0]),  # the far branch's anchor
        _piece("down", [0.8, 1], [0.8, 0.7], [13.0, 12.0], "merged", [0.7, 0]),
    ]
    one, two = assemble("bound", pieces, (0.5, 0.9))
    assert one.ends == ("range", "fold bound/2") and one.folds[1] == (0.81, 0.813)
    assert two.ends == ("fold bound/1", "range") and two.folds[0] == (0.64, 0.641)
    assert [p.speed for p in two.points] == [0.7, 0.8, 0.9]
    lone = [_piece("up", [0.5, 0], [0.5, 0.6], [5.0, 6.0], "fold", fold=[0.61, 0.62])]
    (three,) = assemble("bound", lone, (0.5, 0.9))
    assert three.ends == ("range", "fold") and three.folds[1] == (0.61, 0.62)


def test_crossings_lie_between_gaits_and_a_failed_point_is_a_gap():
    def branch(k, crits, oks):
        pts = tuple(_point(v, [0.0] * 16, c, ok=ok)
                    for v, c, ok in zip((0.5, 0.6, 0.7, 0.8), crits, oks, strict=True))  # fmt: skip
        return Branch(f"bound/{k}", "bound", pts)

    a = branch(1, [1.0, 2.0, 3.0, 4.0], [True, True, False, True])  # a gap at 0.7
    b = branch(2, [2.0, 2.5, 2.8, 3.0], [True] * 4)  # crosses a between 0.6 and 0.7 …
    atlas = Atlas({}, (a, b))
    assert [c.speed for c in crossings(atlas, "bound")] == []  # … but a is no gait at 0.7
    a2 = branch(1, [1.0, 2.0, 3.0, 4.0], [True] * 4)
    (c,) = crossings(Atlas({}, (a2, b)), "bound")
    # 2.0 - 2.5 = -0.5 at 0.6, 3.0 - 2.8 = 0.2 at 0.7: zero at 0.6 + 0.1 * 0.5 / 0.7
    assert c.below == "bound/1" and c.above == "bound/2" and c.between == (0.6, 0.7)
    assert c.speed == pytest.approx(0.6 + 0.1 * 0.5 / 0.7)
    assert [x[-1] for x in lowest_changes(atlas, "bound")] == [False]  # a gap
    met = branch(3, [1.0, 1.5, 2.0, 2.5], [True] * 4)  # shares a2's gait at 0.5
    assert crossings(Atlas({}, (a2, met)), "bound") == []  # they meet, not cross
    assert lowest_changes(Atlas({}, (a2, met)), "bound")[0][-1] is False
    assert branch_count(Atlas({}, (a2, b)), "bound", 1.0, 1.0) == 1
    assert branch_count(Atlas({}, (a2, b)), "bound", 1e-4, 2e-3) == 2


class _Optimum:
    """A minimizer's result on the toy S-curve ``x³ - 3x = V`` (its minima: |x| > 1)."""

    def __init__(self, V, x):
        self.params, self.duals = [x], Duals(np.empty(0), np.zeros(1), ())
        self.criterion, self.criterion_arms, self.step_length = 10.0 + x, 0.0, 0.3 + 0.01 * x
        self.period, self.success, self.status = 1.0, True, "Solve_Succeeded"


def test_following_goes_round_two_folds_by_arclength(monkeypatch):
    """min x⁴/4 - 3x²/2 - V x: Newton on the minima stands in for IPOPT, and fails
    past the fold at V = -2 going down; the KKT points, followed by arclength, turn
    there, go back up as maxima to the second fold at V = 2, and the minimum there
    (x < -1) is followed on down by the minimizer."""
    x, p = ca.SX.sym("x"), ca.SX.sym("p", 1)
    toy = Transcription(x=x, p=p, f=x**4 / 4 - 1.5 * x**2 - p[0] * x, g=ca.SX(0, 1),
                        lbg=np.empty(0), ubg=np.empty(0), lbx=np.array([-10.0]),
                        ubx=np.array([10.0]), p_fixed=np.empty(0))  # fmt: skip
    system = (KKTSystem(toy), ())

    def minimize(problem, V, x0, duals, radius=None):
        x = float(x0[0])
        for _ in range(40):
            if 3 * x * x - 3 <= 0:
                return None  # not a minimum's basin
            x -= (x**3 - 3 * x - V) / (3 * x * x - 3)
        return _Optimum(V, x) if abs(x**3 - 3 * x - V) < 1e-12 else None

    monkeypatch.setattr(trace, "_problem", lambda config, mode: None)
    monkeypatch.setattr(trace, "_solve", minimize)
    monkeypatch.setattr(trace, "_kkt_system", lambda problem: system)
    monkeypatch.setattr(trace, "_near", lambda problem, x, p: abs(x[0] - p[0]) <= 0.1)
    monkeypatch.setattr(trace, "SPEED_RANGE", (-5.0, 5.0))
    grid = [1.5, 0.5, -0.5, -1.5, -2.5]
    out = trace.follow({"config": {}, "mode": "bound", "speed": 1.5, "params": [2.1],
                        "speeds": grid, "grid": grid})  # fmt: skip
    assert out["end"] == "fold" and [p["speed"] for p in out["points"]] == grid[:4]
    low, high = out["fold"]
    assert low - FOLD_TOL <= -2.0 <= high + FOLD_TOL and high - low <= 2 * FOLD_TOL
    on = out["turned"]
    assert on["fold_back"][0] - FOLD_TOL <= 2.0 <= on["fold_back"][1] + FOLD_TOL
    assert on["end"] == "range" and [p["speed"] for p in on["points"]] == grid
    for point in on["points"]:
        assert point["params"][0] < -1.0
        assert point["params"][0] ** 3 - 3 * point["params"][0] == pytest.approx(point["speed"])


def test_following_a_branch_obeys_the_envelope_theorem():
    """Along a branch of optima, dC/dV equals the Lagrangian's partial derivative in V
    (the multipliers' sensitivity identity): a jump to another optimum would break it."""
    config = {**load_config(SHIPPED / "bound_0.8.yaml", SMALL).to_dict()}
    problem = trace._problem(config, "bound")
    start = solve(problem, speed=0.8)
    out = trace.follow({"config": config, "mode": "bound", "speed": 0.8,
                        "params": start.params, "speeds": [0.8, 0.85, 0.9]})  # fmt: skip
    assert out["end"] == "range" and [p["speed"] for p in out["points"]] == [0.8, 0.85, 0.9]
    mid = trace._solve(problem, 0.85, np.asarray(out["points"][1]["params"]), None)
    assert mid.criterion == pytest.approx(out["points"][1]["criterion"], rel=1e-7)
    tr = solver_of(problem).transcription
    f = ca.Function("f", [tr.x, tr.p], [tr.f])
    c = [float(f(p["params"], tr.parameters(p["speed"]))) for p in out["points"]]
    lam = ca.SX.sym("lam", tr.g.shape[0])
    dL = ca.Function("dL", [tr.x, tr.p, lam], [ca.jacobian(tr.f + ca.dot(lam, tr.g), tr.p)[0]])
    lam_g, _ = mid.duals.onto(tr.rows, tr.lbx.size)
    slope = float(dL(mid.params, tr.parameters(0.85), lam_g))
    assert (c[2] - c[0]) / 0.1 == pytest.approx(slope, rel=2e-2)


def test_thorough_starts_begin_with_the_quick_ones():
    config = load_config(SHIPPED / "swing_0.8.yaml", SMALL | {"solver.starts": 3})
    problem = GaitProblem(config)
    quick = generated_points(problem, 0.8, 3, 0, config.solver.spread, 3)
    more = generated_points(problem, 0.8, 12, 0, config.solver.spread, 3)
    assert len(more) == 12 and [o for _, o in more].count("nominal") == 1
    for (a, oa), (b, ob) in zip(quick, more, strict=False):
        assert oa == ob and np.array_equal(a, b)


@pytest.mark.parametrize(("mode", "V"), [("swing", 0.2), ("bound", 0.15)])
def test_the_default_search_at_an_atlas_speed_ends_no_higher_than_the_atlas(mode, V):
    """At a speed of the shipped atlas, the default search solves its own points there
    within a box about themselves, so it ends at its lowest gait there or lower."""
    atlas = branches.load_atlas(branches.SHIPPED)
    gaits = [p for _, p in atlas.at(mode, V) if p.success]
    result = solve(GaitProblem(load_config(SHIPPED / f"{mode}_0.8.yaml")), speed=V)
    assert result.success
    assert result.criterion <= min(p.criterion for p in gaits) * (1 + 1e-6)


def test_shipped_atlas_is_of_the_default_problem_and_its_points_are_optima():
    """The shipped atlas is stamped with the default configuration's problem, and
    sampled points of it, perturbed, are solved back to themselves."""
    atlas = branches.load_atlas(branches.SHIPPED)
    default = load_config(SHIPPED / "swing_0.8.yaml")
    assert atlas.matches(default), "the shipped atlas is stale: run `make atlas`"
    assert {b.mode for b in atlas.branches} == {"swing", "held", "bound"}
    rng = np.random.default_rng(7)
    for mode in ("swing", "held", "bound"):
        low = lowest(atlas, mode)
        V, _, point = low[rng.integers(len(low))]
        config = load_config(SHIPPED / f"{mode}_0.8.yaml", {"solver.build": "sx"})
        problem = GaitProblem(config)
        x0 = np.asarray(point.params) * (1 + 1e-3 * rng.standard_normal(len(point.params)))
        r = solve(problem, speed=V, starts=0, initial_guesses=[x0])
        assert r.success, (mode, V, r.message)
        assert r.criterion == pytest.approx(point.criterion, rel=1e-6), (mode, V)


def test_default_search_starts_from_the_atlas_and_says_so():
    config = load_config(SHIPPED / "held_0.8.yaml", SMALL | {"solver.atlas": "shipped"})
    result = solve(GaitProblem(config), speed=1.0)
    atlas = [o for o in result.starts if o.origin == "atlas"]
    assert atlas and all(o.branch and "/" in o.branch for o in atlas)
    report = result.search.atlas
    assert report["matches"] is False  # 21 instants: the atlas's points are only starts
    assert "atlas" in result.summary()
    explicit = solve(GaitProblem(config), speed=1.0, starts=1)
    assert not any(o.origin == "atlas" for o in explicit.starts)


def _ctrl_c_delivered() -> None:
    """A command started from a background job inherits SIGINT ignored: Ctrl-C at a
    terminal reaches it, so the test restores the default before it starts."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _run_atlas(args, env, **kw):
    cmd = [sys.executable, "-m", "armswing.cli.atlas", *args]
    return subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, preexec_fn=_ctrl_c_delivered, **kw)  # fmt: skip


def test_cli_draws_the_figures_and_resumes_after_ctrl_c(tmp_path):
    env = {**os.environ, "ARMSWING_CACHE_DIR": str(tmp_path / "cache")}
    out = tmp_path / "atlas"
    args = [str(SHIPPED / "bound_0.8.yaml"), "--modes", "bound", "--speeds", "0.8", "0.9",
            "0.05", "--anchor-every", "0.1", "--workers", "1", "--out", str(out),
            "--set", "grid.samples=21", "--set", "solver.build=sx", "--set", "solver.starts=1",
            "--set", "solver.screen_samples=null"]  # fmt: skip
    first = _run_atlas(args, env)
    line = first.stdout.readline()
    while line and not (line.startswith("[1/") and "] anchors: " in line):
        line = first.stdout.readline()
    first.send_signal(signal.SIGINT)
    _, err = first.communicate(timeout=120)
    assert first.returncode in (130, 128 + signal.SIGINT) and "--resume" in err
    kept = sorted(p.name for p in (out / "parts").iterdir() if p.name != "plan.json")
    assert kept and not (out / "atlas.json").exists()
    again = _run_atlas(args, env)
    assert again.wait(timeout=300) == 2  # the folder exists: --resume or --force
    done = _run_atlas([*args, "--resume"], env)
    text, err = done.communicate(timeout=300)
    assert done.returncode == 0, err
    first = next(line for line in text.splitlines() if line.startswith("["))
    count, phase = re.match(r"\[(\d+)/\d+\] (\w[\w ]*): ", first).groups()  # by phase
    prefix = {"anchors": "anchor-", "branches": "follow-", "return maps": "radius-"}[phase]
    assert int(count) == 1 + sum(k.startswith(prefix) for k in kept)  # none is run again
    atlas = branches.load_atlas(out / "atlas.json")
    assert atlas.branches and all(b.mode == "bound" for b in atlas.branches)
    assert atlas.stamp["failed"] == [] and "failed" not in text
    assert (out / "atlas_bound.png").stat().st_size > 0 and (out / "atlas_modes.png").is_file()


def test_cli_bad_input_is_one_line(tmp_path):
    env = {**os.environ, "ARMSWING_CACHE_DIR": str(tmp_path / "cache")}
    for args, words in (
        (["--modes", "wings"], "--modes"),
        (["--speeds", "1.0", "0.5", "0.1"], "--speeds"),
    ):
        p = _run_atlas([str(SHIPPED / "bound_0.8.yaml"), *args, "--out", str(tmp_path / "a")], env)
        _, err = p.communicate(timeout=60)
        assert p.returncode == 2 and err.count("\n") == 1 and words in err, err
    assert not (tmp_path / "a").exists()


def test_return_map_radius_is_confirmed_by_the_simulated_growth():
    """A perturbation along the leading eigenvector of the linearized step map grows
    (or decays) per simulated step as the spectral radius says; the gains follow the
    step's duration (2 time constants per step here: a radius near 1)."""
    overrides = {"solver.build": "sx", "solver.atlas": "none", "verify.time_constants": 2.0}
    config = load_config(SHIPPED / "held_0.8.yaml", overrides).to_dict()
    problem = trace._problem(config, "held")
    gait = solve(problem, speed=0.6)
    radius, growth = trace.closed_loop_radius(problem, gait)
    assert 0.5 < radius < 1.5, radius
    assert growth == pytest.approx(radius, rel=0.15) and trace.radius_agrees(radius, growth)
    assert not trace.radius_agrees(radius, 1.3 * radius + 0.2)
    assert trace.radius_check(radius, growth) == "confirmed"
    assert trace.radius_check(0.006, 0.11) == "both small"  # strongly stable by both
    assert trace.radius_check(0.5, 1.6) == "disagrees" and trace.radius_check(2.0, None) == (
        "unmeasured")  # fmt: skip


def test_report_compares_with_the_atlas_only_when_it_is_this_problems():
    """For this problem's atlas a gait below the answer is named with why; an atlas of
    another problem, or this one with a Python-API constraint, is only a source of
    starts: no branch of it is called lower."""
    config = load_config(SHIPPED / "bound_0.8.yaml", SMALL | {"solver.atlas": "none"})
    problem = GaitProblem(config)
    result = solve(problem, speed=0.8)
    assert result.success
    below = _point(0.8, result.params, result.criterion - 1.0, d=result.step_length + 0.1)
    same = _point(0.8, result.params, result.criterion, d=result.step_length)
    branches_ = (Branch("bound/1", "bound", (below,)), Branch("bound/2", "bound", (same,)))
    mine = Atlas({"digest": problem_digest(config), "speed_step": 0.05}, branches_)
    report = branches.atlas_report(problem, 0.8, mine, result, {})
    assert report["matches"] and report["branch"] == "bound/2" and not report["below_all"]
    assert [x["branch"] for x in report["lower"]] == ["bound/1"]
    assert "no start from it" in report["lower"][0]["why"]
    result.search.atlas = report
    assert "above the atlas's bound/1 here" in result.summary()
    other = load_config(SHIPPED / "bound_0.8.yaml", SMALL | {"limits.friction": 0.5})
    theirs = Atlas({"digest": problem_digest(other), "speed_step": 0.05}, branches_)
    for p, atlas in ((problem, theirs), (problem, mine)):
        if atlas is mine:
            p.add_path_constraint(lambda s: s.q[0], upper=10.0, name="loose")
        report = branches.atlas_report(p, 0.8, atlas, result, {})
        assert not report["matches"] and report["lower"] == [] and report["unlike"]
        result.search.atlas = report
        text = result.summary()
        assert "not this problem's" in text and "above the atlas" not in text


def test_every_branch_of_a_crowded_mode_has_its_own_style():
    from armswing.figures.atlas import branch_style

    styles = [branch_style(k) for k in range(40)]
    assert len(set(styles)) == 40
    assert len({(c, line) for c, line, _ in styles}) == 40  # colour and line alone too
    assert len({(c, m) for c, _, m in styles}) == 40  # colour and marker alone too


def test_the_figure_marks_each_located_fold_and_says_so():
    from armswing.figures.atlas import mode_figure

    b = Branch("bound/1", "bound", (_point(0.5, [0.0] * 16, 5.0), _point(0.6, [0.0] * 16, 6.0)),
               ("range", "fold"), (None, (0.6312, 0.6312)))  # fmt: skip
    fig = mode_figure(Atlas({}, (b,)), "bound")
    top = fig.axes[0]
    bars = [ln for ln in top.get_lines() if ln.get_marker() == "|"]
    assert len(bars) == 1 and list(bars[0].get_xdata()) == [0.6312]
    assert list(bars[0].get_ydata()) == [6.0]  # at the end's criterion
    texts = [t.get_text() for t in fig.legends[0].get_texts()]
    assert any(t.startswith("bar: fold") for t in texts)


def test_coverage_flags_a_search_below_the_lowest_branch():
    b = Branch("bound/1", "bound", (_point(0.5, [0.0] * 16, 5.0), _point(0.6, [0.0] * 16, 6.0)))
    anchors = [{"mode": "bound", "speed": 0.5, "optima": [{"criterion": 5.0}]},
               {"mode": "bound", "speed": 0.6, "optima": [{"criterion": 5.5}]},
               {"mode": "bound", "speed": 0.7, "optima": []}]  # fmt: skip
    found = coverage(Atlas({}, (b,)), anchors)
    assert [(c["speed"], c["below"]) for c in found] == [(0.5, False), (0.6, True), (0.7, False)]
    assert found[1]["lowest"] == 6.0 and found[1]["branch"] == "bound/1"


def test_the_stored_paper_sweep_is_nowhere_above_the_shipped_atlas():
    """docs/data/sweep_paper.csv (what docs/reproduction.md is written from) is, at
    every case, no higher than the shipped atlas's lowest gait of that mode and speed:
    the search solves the atlas's own points there (docs/reproduction.md says so)."""
    import csv

    atlas = branches.load_atlas(branches.SHIPPED)
    path = SHIPPED.parent / "docs" / "data" / "sweep_paper.csv"
    rows = [r for r in csv.DictReader(path.open()) if r["success"] == "true"]
    assert len(rows) == 33
    for r in rows:
        V = float(r["speed"])
        on_grid = [p for b, p in atlas.at(r["mode"], V) if p.success and
                   np.any(np.isclose(b.speeds, V, atol=1e-9))]  # fmt: skip
        assert on_grid, r["case_id"]
        assert float(r["criterion"]) <= min(p.criterion for p in on_grid) * (1 + 1e-6), r
