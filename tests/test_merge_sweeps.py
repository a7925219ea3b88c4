"""scripts/merge_sweeps.py: the best of several searches of one sweep, per case."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

from armswing.sweep import load_summary

SCRIPT = Path(__file__).resolve().parents[1] / "scripts" / "merge_sweeps.py"
spec = importlib.util.spec_from_file_location("merge_sweeps", SCRIPT)
merge_sweeps = importlib.util.module_from_spec(spec)
spec.loader.exec_module(merge_sweeps)

COLUMNS = ["case_id", "mode", "speed", "criterion", "success", "status"]


def sweep_folder(
    root: Path, name: str, criteria: dict[str, float | None], friction: float = 0.7, starts: int = 1
) -> Path:
    folder = root / name
    rows = []
    for case_id, criterion in criteria.items():
        ok = criterion is not None
        status = "Solve_Succeeded" if ok else "Infeasible"
        rows.append({"case_id": case_id, "mode": "swing", "speed": 0.5, "criterion": criterion,
                     "success": ok, "status": status})  # fmt: skip
        case = folder / "cases" / case_id
        case.mkdir(parents=True)
        (case / "result.json").write_text(json.dumps({"from": name, "criterion": criterion}))
    summary = {"name": name, "source": f"{name}.yaml", "axes": {"speed": [0.5]},
               "extra_axes": [], "continuation": True, "complete": True,
               "counts": {"cases": len(rows)}, "columns": COLUMNS, "cases": rows}  # fmt: skip
    (folder / "summary.json").write_text(json.dumps(summary))
    base = {"name": name, "mode": "swing", "limits": {"friction": friction},
            "solver": {"starts": starts}, "output": {"plots": False}}  # fmt: skip
    plan = {"name": name, "axes": {"speed": [0.5]}, "base": base}
    (folder / "sweep.json").write_text(json.dumps(plan))
    return folder


def test_each_case_takes_the_lowest_feasible_criterion(tmp_path):
    a = sweep_folder(tmp_path, "screened", {"c1": 10.0, "c2": 5.0, "c3": None, "c4": 7.0})
    b = sweep_folder(tmp_path, "direct", {"c1": 8.0, "c2": 5.0, "c3": 9.0, "c4": None})
    assert merge_sweeps.main([str(tmp_path / "best"), str(a), str(b)]) == 0
    summary = load_summary(tmp_path / "best")
    picked = {r["case_id"]: (r["search"], r["criterion"]) for r in summary["cases"]}
    assert picked == {
        "c1": ("direct", 8.0),
        "c2": ("screened", 5.0),  # a tie keeps the first folder
        "c3": ("direct", 9.0),  # the only feasible one
        "c4": ("screened", 7.0),
    }
    assert summary["counts"]["succeeded"] == 4 and summary["columns"][-1] == "search"
    for case_id, (search, _) in picked.items():
        copied = json.loads((tmp_path / "best" / "cases" / case_id / "result.json").read_text())
        assert copied["from"] == search
    assert "search" in (tmp_path / "best" / "summary.csv").read_text().splitlines()[0]


def test_different_cases_are_refused_and_nothing_is_written(tmp_path, capsys):
    a = sweep_folder(tmp_path, "a", {"c1": 1.0})
    b = sweep_folder(tmp_path, "b", {"c2": 1.0})
    assert merge_sweeps.main([str(tmp_path / "best"), str(a), str(b)]) == 2
    assert "other cases" in capsys.readouterr().err
    assert not (tmp_path / "best").exists()


def test_sweeps_of_different_problems_are_refused(tmp_path, capsys):
    a = sweep_folder(tmp_path, "a", {"c1": 2.0}, starts=1)
    b = sweep_folder(tmp_path, "b", {"c1": 1.0}, starts=8)  # searched otherwise: merged
    assert merge_sweeps.main([str(tmp_path / "best"), str(a), str(b)]) == 0
    c = sweep_folder(tmp_path, "c", {"c1": 0.5}, friction=0.3)  # another problem
    assert merge_sweeps.main([str(tmp_path / "best2"), str(a), str(c)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "c solved another problem than a" in err
    assert "base.limits.friction" in err and not (tmp_path / "best2").exists()


def test_existing_output_needs_force(tmp_path):
    a = sweep_folder(tmp_path, "a", {"c1": 1.0})
    (tmp_path / "best").mkdir()
    assert merge_sweeps.main([str(tmp_path / "best"), str(a)]) == 2
    assert merge_sweeps.main([str(tmp_path / "best"), str(a), "--force"]) == 0
    assert load_summary(tmp_path / "best")["cases"][0]["search"] == "a"


def test_verified_prefers_gaits_that_pass_the_re_check(tmp_path):
    a = sweep_folder(tmp_path, "screened", {"c1": 5.0, "c2": 5.0, "c3": 5.0})
    b = sweep_folder(tmp_path, "direct", {"c1": 8.0, "c2": 8.0, "c3": 8.0})

    def report(folder: Path, case_id: str, failures: list[str]) -> None:
        path = folder / "cases" / case_id / "verify.json"
        path.write_text(json.dumps({"passed": not failures, "failures": failures}))

    report(a, "c1", ["simulation:tube", "simulation:contact", "return_map"])
    report(b, "c1", ["return_map"])  # the controller's return map only: re-checked
    report(a, "c2", [])
    report(b, "c2", [])
    report(b, "c3", [])  # the cheaper one has no report
    assert merge_sweeps.main([str(tmp_path / "best"), str(a), str(b), "--verified"]) == 0
    rows = {r["case_id"]: r for r in load_summary(tmp_path / "best")["cases"]}
    assert (rows["c1"]["search"], rows["c1"]["rechecked"]) == ("direct", True)
    assert (rows["c2"]["search"], rows["c2"]["rechecked"]) == ("screened", True)
    assert (rows["c3"]["search"], rows["c3"]["rechecked"]) == ("direct", True)
    assert merge_sweeps.rechecked(a, "c3") is None
    plain = merge_sweeps.best_rows([load_summary(a), load_summary(b)], ["screened", "direct"])
    assert [r["search"] for r in plain] == ["screened"] * 3 and "rechecked" not in plain[0]
