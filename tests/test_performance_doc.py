"""docs/performance.md's figures that are not times come from the stored benchmark
results: a table edited by hand, or results measured again without the page, fail.
(Times are never compared: they are the machine's.)"""

from __future__ import annotations

import json
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PAGE = (ROOT / "docs" / "performance.md").read_text("utf-8")


def _stored(name: str):
    return json.loads((ROOT / "benchmarks" / name).read_text("utf-8"))


def path_rows(data: dict) -> list[str]:
    """The page's rows of the path families' sizes, from ``results_paths.json``."""
    rows = []
    for r in data["rows"]:
        k = f"{r['knots']} (quartic)" if r["knots"] == 0 else str(r["knots"])
        var = str(r["variables"])
        if r["instants"] != 51:
            var += f" ({r['instants']} instants)"
        rows.append(f"| {k} | {var} | {r['constraints']} | {r['jac_nnz']} "
                    f"({r['jac_nnz_per_row']:.1f}) | {r['hess_nnz']} |")  # fmt: skip
    return rows


def atlas_counts(rows: list[dict]) -> dict[str, str]:
    """Per search, how many cases reached their reference within 0.5 %."""
    counts = {}
    for search in ("quick", "default", "thorough"):
        ok = sum(
            1 for r in rows
            if r["runs"][search]["criterion"] is not None
            and r["runs"][search]["criterion"] <= r["reference"] * 1.005
        )  # fmt: skip
        counts[search] = f"{ok} of {len(rows)}"
    return counts


def test_the_path_family_sizes_are_the_stored_ones():
    data = _stored("results_paths.json")
    for row in path_rows(data):
        assert row in PAGE, f"docs/performance.md lacks the stored row {row!r}"
    changed = dict(data, rows=[dict(data["rows"][0], hess_nnz=254), *data["rows"][1:]])
    assert path_rows(changed)[0] not in PAGE  # a stale number is caught


def test_the_atlas_table_counts_are_the_stored_ones():
    rows = _stored("results_atlas.json")
    counts = atlas_counts(rows)
    lines = {ln.split("|")[1].strip(): ln for ln in PAGE.splitlines() if ln.startswith("| ")}
    quick = next(v for k, v in lines.items() if k.startswith("quick without the atlas"))
    default = next(v for k, v in lines.items() if k.startswith("**default**"))
    thorough = next(v for k, v in lines.items() if k.startswith("thorough (with the atlas)"))
    assert f"| {counts['quick']} |" in quick
    assert f"| **{counts['default']}** |" in default
    assert f"| {counts['thorough']} |" in thorough
    worse = [dict(r, runs={**r["runs"], "default": {**r["runs"]["default"], "criterion": None}})
             for r in rows[:1]] + rows[1:]  # fmt: skip
    assert atlas_counts(worse)["default"] != counts["default"]  # a changed result shows


def test_the_atlas_benchmark_runs_a_case():
    """benchmarks/bench_atlas.py still runs against the library (a case of its own)."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "bench_atlas", ROOT / "benchmarks" / "bench_atlas.py"
    )
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    mode, overrides = bench.CASES[0]
    out = bench.run(mode, overrides, bench.SEARCHES["default"], None)
    assert out["criterion"] is not None and out["criterion"] > 0
    assert set(out) == {"criterion", "wall_s", "ipopt_s", "branch"}
