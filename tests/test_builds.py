"""The three builds of the NLP (sx, map, compiled) are the same problem.

The compiled build is checked once (on the 7-link model, whose C compiles
fastest); its library is cached, so later runs of the suite pay no compiler.
"""

from __future__ import annotations

import numpy as np
import pytest

from armswing import GaitProblem, load_config
from armswing.gait import compiled
from armswing.gait.guess import nominal_guess
from armswing.gait.solve import nlp_solver

SMALL = {"grid.samples": 11, "solver.starts": 1}


def solve_from_nominal(build: str):
    problem = GaitProblem(load_config("configs/bound_0.8.yaml", {**SMALL, "solver.build": build}))
    tr = problem.transcription(build)
    x0 = nominal_guess(problem, 0.8)
    solver = nlp_solver(problem)
    sol = solver(x0=x0, p=0.8, lbx=tr.lbx, ubx=tr.ubx, lbg=tr.lbg, ubg=tr.ubg)
    return problem, tr, x0, solver, sol


@pytest.fixture(scope="module")
def reference():
    return solve_from_nominal("sx")


def test_sx_and_map_graphs_are_the_same_function(reference):
    problem, tr_sx, x0, _, _ = reference
    import casadi as ca

    tr_map = problem.transcription("map")
    f_sx = ca.Function("a", [tr_sx.x, tr_sx.p], [tr_sx.f, tr_sx.g])
    f_map = ca.Function("b", [tr_map.x, tr_map.p], [tr_map.f, tr_map.g])
    rng = np.random.default_rng(3)
    for x in (x0, x0 + 0.01 * rng.standard_normal(x0.size)):
        a, b = f_sx(x, 0.8), f_map(x, 0.8)
        np.testing.assert_allclose(np.array(a[0]), np.array(b[0]), rtol=1e-12)
        np.testing.assert_allclose(np.array(a[1]), np.array(b[1]), rtol=1e-12, atol=1e-9)
    np.testing.assert_array_equal(tr_sx.lbg, tr_map.lbg)
    np.testing.assert_array_equal(tr_sx.ubg, tr_map.ubg)


@pytest.mark.skipif(compiled.c_compiler() is None, reason="no C compiler")
def test_compiled_build_reaches_the_same_optimum(reference):
    _, _, _, solver_sx, sol_sx = reference
    _, _, _, solver_c, sol_c = solve_from_nominal("compiled")
    assert solver_c.stats()["return_status"] == solver_sx.stats()["return_status"]
    assert float(sol_c["f"]) == pytest.approx(float(sol_sx["f"]), rel=1e-8)
    np.testing.assert_allclose(np.array(sol_c["x"]), np.array(sol_sx["x"]), atol=1e-6)


@pytest.mark.skipif(compiled.c_compiler() is None, reason="no C compiler")
def test_compiled_library_is_reused(monkeypatch):
    problem = GaitProblem(load_config("configs/bound_0.8.yaml", SMALL))
    tr = problem.transcription("compiled")
    fn = compiled.nlp_function({"x": tr.x, "p": tr.p, "f": tr.f, "g": tr.g})
    key = compiled.library_key(fn)
    library = compiled.build_library(fn, key, compiled.c_compiler())
    stamp = library.stat().st_mtime_ns

    def no_compiler(*args, **kwargs):
        raise AssertionError("the compiler ran again")

    monkeypatch.setattr(compiled.subprocess, "Popen", no_compiler)
    assert compiled.build_library(fn, key, "cc") == library
    assert library.stat().st_mtime_ns == stamp


def test_no_compiler_falls_back_to_sx_with_a_warning(monkeypatch, tmp_path, reference):
    monkeypatch.setenv("ARMSWING_CACHE_DIR", str(tmp_path))  # nothing cached: a compiler needed
    monkeypatch.setattr(compiled, "c_compiler", lambda: None)
    with pytest.warns(RuntimeWarning, match="no C compiler"):
        _, _, _, solver, sol = solve_from_nominal("compiled")
    assert float(sol["f"]) == pytest.approx(float(reference[4]["f"]), rel=1e-10)
