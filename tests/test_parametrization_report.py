"""scripts/make_parametrization.py: the upper-bound flag of the study's report."""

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
