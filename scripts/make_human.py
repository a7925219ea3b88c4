"""Write docs/human.md (and its figure) from the human study's sweep.

    nice armswing-sweep configs/sweep_human.yaml --workers 1
    for c in results/sweep_human/cases/*; do armswing-verify "$c"; done
    python scripts/make_human.py [--sweep DIR] [--csv FILE] [--md FILE] [--figure FILE]
        [--config FILE]

When the sweep folder holds a ``summary.json``, its cases (with each case's arm
angles at ``T⁻`` and the verdict of its ``verify.json``) are stored first as the
CSV (default docs/data/sweep_human.csv); the page is then made from that CSV alone,
so it can be made again from a checkout without the sweep. Every number on the page
is computed here from the CSV (the body and limits read from the sweep file); the
human data are armswing.sweep_plots.HUMAN_RELATIVE.
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import os
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
try:
    import armswing  # noqa: F401
except ImportError:  # run from a checkout without installing the package
    sys.path.insert(0, str(ROOT))

import yaml  # noqa: E402

from armswing.io import atomic_write_text  # noqa: E402
from armswing.sweep_plots import HUMAN_RELATIVE, HUMAN_SPEED  # noqa: E402

CONDITIONS = {"swing": "normal", "bound": "bound", "held": "held", "anti_normal": "anti-normal"}
#: the stored CSV's columns: the summary's, and the arms relative to the trunk at T⁻ (rad)
COLUMNS = ("mode", "speed", "success", "verified", "criterion", "criterion_arms")
COLUMNS += ("arms_share_pct", "step_length", "period", "arm1_rel_minus", "arm2_rel_minus")
COLUMNS += ("status",)
Row = dict[str, Any]


def rows_from_sweep(folder: Path) -> list[Row]:
    """The CSV rows of the sweep in ``folder``: its summary, the arms at ``T⁻``
    relative to the trunk (rad, from each result's decision vector) and the verdict
    of each case's ``verify.json`` (empty when it was not verified)."""
    summary = json.loads((folder / "summary.json").read_text("utf-8"))
    out = []
    for case in summary["cases"]:
        row = {k: case.get(k) for k in COLUMNS}
        where = folder / "cases" / str(case["case_id"])
        result = where / "result.json"
        params = json.loads(result.read_text("utf-8"))["params"] if result.is_file() else []
        if params and case["mode"] != "bound":  # d, hip (2), q3⁻, q7⁻, q8⁻, ...
            row["arm1_rel_minus"], row["arm2_rel_minus"] = (
                params[4] - params[3],
                params[5] - params[3],
            )
        verify = where / "verify.json"
        row["verified"] = (
            json.loads(verify.read_text("utf-8"))["passed"] if verify.is_file() else ""
        )
        out.append(row)
    return out


def write_csv(rows: Sequence[Row], path: Path) -> None:
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=COLUMNS, lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: "" if row.get(k) is None else row[k] for k in COLUMNS})
    atomic_write_text(path, buf.getvalue())


def read_csv(path: Path) -> list[Row]:
    """The stored rows, numbers as floats and verdicts as booleans (None: empty)."""
    out = []
    with path.open(newline="", encoding="utf-8") as f:
        for raw in csv.DictReader(f):
            row: Row = {}
            for k, v in raw.items():
                if v == "":
                    row[k] = None
                elif v in ("True", "False"):
                    row[k] = v == "True"
                else:
                    try:
                        row[k] = float(v)
                    except ValueError:
                        row[k] = v
            out.append(row)
    return out


# ------------------------------------------------------------------ the page


def _table(head: Sequence[str], body: Sequence[Sequence[str]]) -> str:
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    return "\n".join(lines + ["| " + " | ".join(r) + " |" for r in body])


def _by(rows: Sequence[Row]) -> dict[tuple[str, float], Row]:
    return {(r["mode"], r["speed"]): r for r in rows}


def _rel(row: Row | None, ref: Row | None) -> float | None:
    if not row or not ref or not row["success"] or not ref["success"]:
        return None
    return 100.0 * (row["criterion"] / ref["criterion"] - 1.0)


def _pct(x: float | None) -> str:
    return "—" if x is None else f"{x:+.1f} %"


def _deg(x: float | None) -> str:
    return "—" if x is None else f"{x * 57.29577951308232:+.0f}°"


def _case_rows(rows: Sequence[Row], speeds: list[float], modes: list[str]) -> list[list[str]]:
    by, out = _by(rows), []
    for v in speeds:
        for m in modes:
            r = by.get((m, v))
            if r is None:
                continue
            ok = {True: "yes", False: "no"}.get(r["verified"], "not run")
            share = r["arms_share_pct"]
            out.append(
                [
                    f"{v:g}",
                    CONDITIONS[m],
                    f"{r['criterion']:.0f}" if r["success"] else (r["status"] or "no gait"),
                    "—" if m == "swing" else _pct(_rel(r, by.get(("swing", v)))),
                    "—" if share is None else f"{share:.1f} %",
                    "—" if r["step_length"] is None else f"{r['step_length']:.3f}",
                    _deg(r["arm1_rel_minus"]),
                    _deg(r["arm2_rel_minus"]),
                    ok,
                ]
            )
    return out


def _ordering(rows: Sequence[Row], speeds: list[float], modes: list[str]) -> str:
    by, out = _by(rows), []
    for v in speeds:
        done = [m for m in modes if by.get((m, v)) and by[(m, v)]["success"]]
        done.sort(key=lambda m: by[(m, v)]["criterion"])
        out.append(f"{v:g} m/s: " + " < ".join(CONDITIONS[m] for m in done))
    return "; ".join(out)


def _arms_together(rows: Sequence[Row]) -> list[float]:
    """Speeds whose normal optimum ends the step with both arms on one side."""
    return [
        r["speed"]
        for r in rows
        if r["mode"] == "swing" and r["success"] and r["arm1_rel_minus"] * r["arm2_rel_minus"] > 0
    ]


def study(path: Path) -> dict[str, float]:
    """The body, the limits and the verification gains of the sweep file ``path``
    (kg, m, N·m, rad/s, 1/s², 1/s)."""
    data = yaml.safe_load(path.read_text("utf-8"))
    model, limits, verify = data["model"], data["limits"], data["verify"]
    return {
        "body_mass": model["body_mass"],
        "height": model["height"],
        "torque_max": limits["torque_max"],
        "velocity_max": limits["velocity_max"],
        "kp": verify["kp"],
        "kd": verify["kd"],
    }


def page(rows: Sequence[Row], figure: str | None, setup: dict[str, float]) -> str:
    """The markdown of docs/human.md: ``rows`` of the CSV, ``setup`` of :func:`study`."""
    by = _by(rows)
    speeds = sorted({r["speed"] for r in rows})
    modes = [m for m in CONDITIONS if any(r["mode"] == m for r in rows)]
    verified = sum(1 for r in rows if r["verified"] is True)
    feasible = sum(1 for r in rows if r["success"])
    v0 = min(speeds, key=lambda s: abs(s - HUMAN_SPEED))
    side = []
    for m in (m for m in modes if m in HUMAN_RELATIVE):
        ours = _rel(by.get((m, v0)), by.get(("swing", v0)))
        side.append([CONDITIONS[m], f"{HUMAN_RELATIVE[m]:+.0f} %", _pct(ours)])
    anti = [_rel(by.get(("anti_normal", v)), by.get(("swing", v))) for v in speeds]
    anti = [a for a in anti if a is not None]
    dearer = (
        f"costs {min(anti):+.1f} % to {max(anti):+.1f} % against normal"
        if anti
        else "has no gait to compare"
    )
    head = ["V (m/s)", "condition", "criterion", "vs normal", "arms' share", "d (m)"]
    head += ["arm 1 at T⁻", "arm 2 at T⁻", "verified"]
    parts = [
        "# The human study: four arm conditions on a human-proportioned body",
        "<!-- generated by scripts/make_human.py from docs/data/sweep_human.csv: do not edit -->",
        "Collins, Adamczyk and Kuo (Proc. R. Soc. B 276, 2009) measured the metabolic cost "
        "of people walking at 1.25 m/s with their arms swinging normally, bound to the body, "
        "held and swung *anti-normally* (each arm in phase with the leg on its side). This "
        "page asks the planar model the same question: the body is Winter's table scaled to "
        f"{setup['body_mass']:g} kg and {setup['height']:g} m ([model.md](model.md), "
        '"A human body"), the conditions are the modes swing, bound, held and anti_normal '
        '([model.md](model.md), "The anti-phase condition"), and every gait minimizes the '
        "criterion of the torques squared (`configs/sweep_human.yaml`, thorough search). "
        f"Torques are bounded by {setup['torque_max']:g} N·m and joint rates by "
        f"{setup['velocity_max']:g} rad/s: HYDROiD's motor limits (150 N·m, 10 rad/s) "
        "are a robot's, not a body's.",
        f"{len(rows)} cases, {feasible} with a gait, {verified} passed by `armswing-verify` "
        "(dense re-check, cyclicity, criterion, closed-loop simulation and its return map), "
        f"with the sweep file's feedback gains kp = {setup['kp']:g} 1/s² and "
        f"kd = {setup['kd']:g} 1/s: the default ones are slow against these short steps "
        "([verification.md](verification.md)).",
        "## Beside the human data",
        f"Cost relative to normal arm swing at V = {v0:g} m/s. Humans: metabolic energy; "
        "the model: the criterion ∫Γᵀ Γ dt / d, which is not metabolic energy: compare "
        "signs and ranking, not sizes.",
        _table(["condition", "humans (Collins et al. 2009)", "this model"], side),
    ]
    if figure:
        parts.append(f"![Relative cost]({figure})")
    parts += [
        "## Every case",
        "Criterion in N²·m·s; relative to normal at the same speed; the arms' share of "
        "the criterion; step length; arm 1 (q7, the stance side's arm) and arm 2 (q8, "
        "the landing leg's side) relative to the trunk just before impact.",
        _table(head, _case_rows(rows, speeds, modes)),
        f"Order of the criteria, cheapest first: {_ordering(rows, speeds, modes)}.",
        "## What the planar model shows, and what it cannot",
        f"The free arms of the normal condition end the step together on one side of the "
        f"trunk at {len(_arms_together(rows))} of {len(speeds)} speeds: nothing in the "
        "sagittal plane asks them to counter-swing. Anti-normal forces them apart, one "
        f"with each leg, and {dearer}. By the model's symmetry (its two arms hang from one "
        "shoulder with the same parameters) the arms exchanged give a gait of the same "
        "criterion: in the plane, the people's counter-swing (q7 ahead, q8 behind at T⁻) "
        "costs exactly what anti-normal costs. What makes anti-normal dear for people, and "
        "counter-swing cheap, is out of the plane: the legs' swing twists the body about "
        "the vertical, arms swung against the legs cancel much of that angular momentum, "
        "and the ground need not supply a vertical moment; Collins et al. attribute much "
        "of the saving of normal arm swing to that smaller vertical ground reaction "
        "moment. A planar model has no vertical moment, no lateral balance and no sides, "
        "so it cannot tell counter-swing from anti-normal, and its criterion (torques "
        "squared, no muscle energetics, no cost of holding an arm still) is not metabolic "
        "energy.",
    ]
    return "\n\n".join(parts) + "\n"


def write_figure(rows: Sequence[Row], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    from armswing.plots import save_figures
    from armswing.sweep_plots import relative_figure

    path.parent.mkdir(parents=True, exist_ok=True)
    save_figures([(path.name, relative_figure(rows))], path.parent, 120)


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sweep", type=Path, default=ROOT / "results" / "sweep_human")
    ap.add_argument("--csv", type=Path, default=ROOT / "docs" / "data" / "sweep_human.csv")
    ap.add_argument("--md", type=Path, default=ROOT / "docs" / "human.md")
    ap.add_argument("--figure", type=Path, default=ROOT / "docs" / "figures" / "human_relative.png")
    ap.add_argument("--config", type=Path, default=ROOT / "configs" / "sweep_human.yaml")
    args = ap.parse_args(argv)
    if (args.sweep / "summary.json").is_file():
        write_csv(rows_from_sweep(args.sweep), args.csv)
    if not args.csv.is_file():
        print(f"make_human: error: no {args.csv} and no sweep in {args.sweep}", file=sys.stderr)
        return 2
    rows = read_csv(args.csv)
    write_figure(rows, args.figure)
    figure = Path(os.path.relpath(args.figure, args.md.parent)).as_posix()
    atomic_write_text(args.md, page(rows, figure, study(args.config)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
