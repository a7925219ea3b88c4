"""scripts/parametrization_sweep.py: the order of the speed continuation, and the
upper-bound flag of the study's report."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

SCRIPTS = Path(__file__).resolve().parents[1] / "scripts"


def _load(name: str):
    sys.path.insert(0, str(SCRIPTS))
    spec = importlib.util.spec_from_file_location(name, SCRIPTS / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_each_speed_starts_from_its_nearest_solved_neighbour():
    sweep = _load("parametrization_sweep")
    speeds = [0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2]
    order = sweep._order(speeds, [0.4, 0.8, 1.2])
    assert sorted(v for v, _ in order) == [v for v in speeds if v not in (0.4, 0.8, 1.2)]
    solved = {0.4, 0.8, 1.2}
    for v, u in order:
        assert u in solved  # the source was solved before
        assert abs(v - u) <= min(abs(v - w) for w in solved) + 1e-12  # and is the nearest
        solved.add(v)
    assert all(abs(v - u) < 0.1 + 1e-9 for v, u in order)  # one paper step at a time


def test_a_case_whose_lower_rung_lies_below_its_last_is_an_upper_bound():
    mp = _load("make_parametrization")

    def case(criteria, stopped):
        rungs = [{"knots": k, "criterion": c, "success": True} for k, c in criteria]
        return {"rungs": rungs, "stopped": stopped}

    assert mp._standing(case([(0, 10.0), (1, 9.0), (3, 8.99)], "converged: 0.11 %")) == ""
    assert mp._standing(case([(0, 10.0), (1, 8.0), (3, 8.5)], "converged: 0.1 %")).startswith(
        "rose: K = 1"
    )
    assert mp._standing(case([(0, 10.0), (1, 9.0)], "K = 1 reached")) == "not converged"
