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


def test_an_unfinished_case_is_kept_on_disk_in_place_of_its_earlier_record(tmp_path):
    """The compute step's ``save`` writes the data with the unfinished case in place of
    the earlier record of its mode and speed (other cases untouched), and the report
    says how far its climb had come."""
    import json

    mp = _load("make_parametrization")
    path = tmp_path / "study.json"
    other = {"mode": "swing", "speed": 0.8, "finished": True, "stopped": "converged"}
    old = {"mode": "held", "speed": 1.2, "finished": True, "stopped": "rose"}
    data = {"meta": {"commit": "abc"}, "cases": [other, old]}
    save = mp._keep_unfinished(data, path, {"commit": "def", "build": "jit"})
    case = {"mode": "held", "speed": 1.2, "finished": False,
            "climb_so_far": [{"knots": 1, "criterion": 1575.04, "success": True},
                             {"knots": 3, "criterion": 1474.42, "success": True},
                             {"knots": 7, "criterion": 2000.0, "success": False}]}  # fmt: skip
    save(case)
    stored = json.loads(path.read_text(encoding="utf-8"))
    assert stored["cases"] == [other, {**case, "commit": "def", "build": "jit"}]
    assert data["cases"] == [other, old]  # (the run's own record is the caller's)
    assert mp._so_far(case) == (
        "not finished: the climb had reached K = 3 (1474.42; not re-checked)"
    )
    assert mp._so_far({"mode": "held"}) == "not finished"


def test_cases_computed_again_are_named_with_their_commit_and_other_build():
    mp = _load("make_parametrization")
    meta = {"commit": "aaa", "build": "map"}
    cases = [
        {"mode": "swing", "speed": 0.4},
        {"mode": "held", "speed": 1.2, "commit": "bbb", "build": "map"},
        {"mode": "held", "speed": 0.8, "commit": "bbb", "build": "jit"},
    ]
    assert mp._recomputed(meta, cases) == (
        " (held 1.2 computed again at commit `bbb`)"
        " (held 0.8 computed again at commit `bbb` with `solver.build: jit`)"
    )


def test_this_editions_sweep_comes_first_and_the_previous_one_says_so(tmp_path):
    """With a sweep of this page's family (however partial) and one of an earlier
    edition, the page shows this edition's first; the earlier one is titled and
    introduced as such, and names the one above as this family's."""
    import json

    mp = _load("make_parametrization")
    graded = {"paths.family": "graded", "grid.spacing": "graded"}

    def sweep(name, settings, speeds):
        meta = {"commit": "abc", "started": "s", "build": "jit", "modes": ["swing"],
                "speeds": speeds, "settings": settings}  # fmt: skip
        path = tmp_path / name
        path.write_text(json.dumps({"meta": meta, "cases": []}), encoding="utf-8")
        return str(path)

    paths = [sweep("even.json", {}, [0.2, 0.3]), sweep("graded.json", graded, [0.2])]
    study = {"settings": graded}
    text = "\n".join(mp._sweep_sections(paths, tmp_path / "figs", study))
    first, second = text.split("## The sweep over the paper's speeds")[1:]
    assert not first.startswith(",") and "Not computed in the time we had: swing 0.2." in first
    assert second.startswith(", previous edition")
    assert "this page's family is the one above" in second
    alone = "\n".join(mp._sweep_sections(paths[:1], tmp_path / "figs", study))
    assert "this page's family was not computed in the time we had" in alone
