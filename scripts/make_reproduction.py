"""Write docs/reproduction.md and docs/figures/*.png from real sweep folders.

    python scripts/make_reproduction.py [--paper DIR] [--epsilon DIR] [--kappa DIR]
        [--step DIR] [--notes FILE] [--md FILE] [--figures DIR] [--dry-run]

Every number in the report is computed here from the sweeps' ``summary.json`` (and
the case trajectories for the shoulder torques); nothing is typed in. The report
checks the paper's claims one by one (holds / does not hold, by the rule stated
beside each), sets our relative costs at 1.2 m/s beside the human data of Collins,
Adamczyk and Kuo (2009), and summarizes the sensitivity sweeps.

The discussion (why a claim holds or fails) can only be written once the sweeps
have run: it comes from a notes file (``--notes``, default
``docs/reproduction_notes.yaml``), a YAML mapping of section keys (``intro``,
``claim1`` ... ``claim5``, ``human``, ``epsilon``, ``kappa``, ``step``,
``conclusion``) to markdown. A missing key leaves a marked placeholder
(``<!-- notes:KEY -->``) in the report. A missing sweep folder is reported as not
run yet. ``--dry-run`` prints the report and writes no file.
"""

from __future__ import annotations

import argparse
import csv
import math
import os
import sys
import tempfile
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

ROOT = Path(__file__).resolve().parents[1]
try:
    import armswing  # noqa: F401
except ImportError:  # run from a checkout without installing the package
    sys.path.insert(0, str(ROOT))

from armswing.presets import PRESETS  # noqa: E402
from armswing.sweep import SweepError, load_summary  # noqa: E402
from armswing.sweep_plots import (  # noqa: E402
    HUMAN_RELATIVE,
    arms_share_figure,
    criterion_figure,
    relative_figure,
    step_length_figure,
)

Row = Mapping[str, Any]
TOL = 1e-9  # speeds are compared to this precision
#: Claim (4): the swing share "grows" when Kendall's tau(speed, share) >= this ...
GROWS_TAU = 0.6
#: ... and the held share is "roughly flat" when its range is within this (percentage points).
FLAT_SPAN_PP = 2.0
#: Claim (5): the arms are "clearly" actuated when their share is at least this (%).
ACTIVE_SHARE_PCT = 1.0
HUMAN_SPEED = 1.25
SWEEPS = {
    "paper": ("sweep_paper", "configs/sweep_paper.yaml"),
    "epsilon": ("sensitivity_epsilon", "configs/sensitivity_epsilon.yaml"),
    "kappa": ("sensitivity_kappa", "configs/sensitivity_kappa.yaml"),
    "step": ("sensitivity_step", "configs/sensitivity_step.yaml"),
}


# --------------------------------------------------------------------------- data


@dataclass
class Sweep:
    """A sweep folder and its summary."""

    key: str
    folder: Path
    summary: dict[str, Any]

    @property
    def rows(self) -> list[dict[str, Any]]:
        return self.summary["cases"]

    @property
    def extra(self) -> list[str]:
        return list(self.summary.get("extra_axes", []))


def load(key: str, folder: Path) -> Sweep | None:
    """The sweep in ``folder``, or None when it has not run (no ``summary.json``)."""
    try:
        return Sweep(key, folder, load_summary(folder))
    except SweepError:
        return None


def good(rows: Iterable[Row], mode: str, **extra: Any) -> dict[float, Row]:
    """Speed -> row of the feasible cases of ``mode`` with the given extra axis values."""
    out = {}
    for row in rows:
        if row.get("mode") != mode or not row.get("success") or row.get("criterion") is None:
            continue
        if any(row.get(k) != v for k, v in extra.items()):
            continue
        out[round(float(row["speed"]), 9)] = row
    return out


def extra_values(rows: Iterable[Row], axis: str) -> list[Any]:
    """Distinct values of an extra axis, in order of appearance."""
    seen: list[Any] = []
    for row in rows:
        if row.get(axis) not in seen:
            seen.append(row.get(axis))
    return seen


def kendall_tau(x: Sequence[float], y: Sequence[float]) -> float:
    """Kendall's rank correlation (tau-a) of two equally long sequences."""
    n = len(x)
    if n < 2:
        return math.nan
    s = 0
    for i in range(n):
        for j in range(i + 1, n):
            s += _sign((x[j] - x[i]) * (y[j] - y[i]))
    return s / (n * (n - 1) / 2)


def _sign(v: float) -> int:
    return (v > 0) - (v < 0)


def shoulder_peak(folder: Path, row: Row) -> float | None:
    """Largest |shoulder torque| (N·m) of a case, from its ``trajectory.csv``."""
    path = folder / "cases" / str(row["case_id"]) / "trajectory.csv"
    if not path.is_file():
        return None
    with path.open(newline="", encoding="utf-8") as fh:
        reader = csv.DictReader(fh)
        if not reader.fieldnames or "tau7" not in reader.fieldnames:
            return None
        return max(
            (max(abs(float(r["tau7"])), abs(float(r["tau8"]))) for r in reader), default=None
        )


# --------------------------------------------------------------------------- claims


@dataclass
class Claim:
    """One statement of the paper checked against our numbers."""

    key: str
    title: str
    paper: str
    rule: str
    holds: bool | None  # None: not enough feasible cases to judge
    facts: str

    def verdict(self) -> str:
        if self.holds is None:
            return "not enough data"
        return "**holds**" if self.holds else "**does not hold**"


def pct(a: float, b: float) -> float:
    """100 (a / b - 1)."""
    return 100.0 * (a / b - 1.0)


def compare(
    rows: Sequence[Row], low: str, high: str, speeds: Callable[[float], bool], **extra: Any
) -> tuple[list[float], list[float], list[float]]:
    """Speeds where both modes are feasible, those where ``low`` < ``high``, the % gaps."""
    a, b = good(rows, low, **extra), good(rows, high, **extra)
    common = sorted(v for v in set(a) & set(b) if speeds(v))
    below = [v for v in common if a[v]["criterion"] < b[v]["criterion"]]
    gaps = [pct(a[v]["criterion"], b[v]["criterion"]) for v in common]
    return common, below, gaps


def ordering_claim(
    key: str, rows: Sequence[Row], low: str, high: str, speeds: Callable[[float], bool],
    title: str, paper: str, where: str, **extra: Any,
) -> Claim:  # fmt: skip
    """ "C_low < C_high at every speed of ``speeds``", with the gaps in percent."""
    common, below, gaps = compare(rows, low, high, speeds, **extra)
    speeds_text = f"speed {where}" if where else "speed"
    rule = f"C_{low} < C_{high} at every {speeds_text} where both have a feasible optimum"
    if not common:
        return Claim(key, title, paper, rule, None, "no speed with both modes feasible")
    fails = [v for v in common if v not in below]
    facts = (
        f"C_{low} < C_{high} at {len(below)} of {len(common)} speeds "
        f"({_speeds(common)}); C_{low}/C_{high} - 1 from {min(gaps):+.1f} % to "
        f"{max(gaps):+.1f} %"
    )
    if fails:
        facts += f"; not at V = {_speeds(fails)}"
    return Claim(key, title, paper, rule, not fails, facts)


def claim_swing_bound(rows: Sequence[Row], **extra: Any) -> Claim:
    """(1) swing below bound for V > 0.5 m/s."""
    claim = ordering_claim(
        "claim1", rows, "swing", "bound", lambda v: v > 0.5 + TOL,
        "Arms swing costs less than arms bound above 0.5 m/s",
        "For higher walking speeds more than V = 0.5 m/s, optimal trajectories with the "
        "arms swing seem to be more interesting [...] than [...] the arms bound model.",
        "with V > 0.5 m/s", **extra,
    )  # fmt: skip
    low, below, gaps = compare(rows, "swing", "bound", lambda v: v <= 0.5 + TOL, **extra)
    if low:
        claim.facts += (
            f". At V <= 0.5 m/s (where the paper implies bound is as good or better): "
            f"swing below bound at {len(below)} of {len(low)} speeds, "
            f"gaps {min(gaps):+.1f} % to {max(gaps):+.1f} %"
        )
    crossing = crossover(rows, **extra)
    if crossing is not None:
        claim.facts += f". Swing stays below bound from V = {crossing:g} m/s up"
    return claim


def crossover(rows: Sequence[Row], **extra: Any) -> float | None:
    """Least speed from which swing is below bound at every faster common speed."""
    common, below, _ = compare(rows, "swing", "bound", lambda v: True, **extra)
    start = None
    for v in reversed(common):
        if v not in below:
            break
        start = v
    return start


def claim_held_bound(rows: Sequence[Row], **extra: Any) -> Claim:
    """(2) held above bound at every speed."""
    return ordering_claim(
        "claim2", rows, "bound", "held", lambda v: True,
        "Arms held costs more than arms bound at every speed",
        "[...] the trajectories are more expensive if the arms are held. [...] such "
        "trajectories require higher criterion than bound arms model.",
        "", **extra,
    )  # fmt: skip


def claim_swing_held(rows: Sequence[Row], **extra: Any) -> Claim:
    """(3) swing below held at every speed."""
    return ordering_claim(
        "claim3", rows, "swing", "held", lambda v: True,
        "Arms swing costs less than arms held at every speed",
        "For the nine-link biped, it is always more interesting to swing the arms.",
        "", **extra,
    )  # fmt: skip


def share_series(rows: Sequence[Row], mode: str) -> tuple[list[float], list[float]]:
    data = good(rows, mode)
    speeds = sorted(v for v in data if data[v].get("arms_share_pct") is not None)
    return speeds, [float(data[v]["arms_share_pct"]) for v in speeds]


def claim_share(rows: Sequence[Row]) -> Claim:
    """(4) the arms' share grows with speed in swing, stays roughly flat in held."""
    rule = (
        f"swing: Kendall's tau(speed, share) >= {GROWS_TAU} and the share at the fastest "
        f"speed above the slowest; held: share range (max - min) <= {FLAT_SPAN_PP:g} "
        "percentage points"
    )
    paper = (
        "Figure 11 [...] For the arms held mode, the criterion repartition in arms seems "
        "to be almost constant versus walking speed."
    )
    title = "The arms' share of the criterion grows with speed in swing, is flat in held"
    sv, ss = share_series(rows, "swing")
    hv, hs = share_series(rows, "held")
    if len(sv) < 2 or len(hv) < 2:
        return Claim("claim4", title, paper, rule, None, "fewer than 2 feasible speeds")
    tau = kendall_tau(sv, ss)
    grows = tau >= GROWS_TAU and ss[-1] > ss[0]
    span = max(hs) - min(hs)
    flat = span <= FLAT_SPAN_PP
    facts = (
        f"swing: share {ss[0]:.2f} % at {sv[0]:g} m/s to {ss[-1]:.2f} % at {sv[-1]:g} m/s, "
        f"tau = {tau:.2f} ({'grows' if grows else 'does not grow'}); held: share "
        f"{min(hs):.2f} % to {max(hs):.2f} %, range {span:.2f} pp, tau = "
        f"{kendall_tau(hv, hs):.2f} ({'flat' if flat else 'not flat'})"
    )
    return Claim("claim4", title, paper, rule, grows and flat, facts)


def claim_active(sweep: Sweep) -> Claim:
    """(5) arm swing is not passive: the shoulders work."""
    rows = sweep.rows
    title = "Arm swing is not passive: the shoulder torques are clearly non-zero"
    paper = (
        "Figure 11 shows that arms swinging is not a passive movement [...] it is necessary "
        "to actuate the joints of the shoulders."
    )
    rule = (
        f"swing: criterion_arms > 0 and arms' share >= {ACTIVE_SHARE_PCT:g} % at every "
        "feasible speed"
    )
    data = good(rows, "swing")
    if not data:
        return Claim("claim5", title, paper, rule, None, "no feasible swing case")
    shares = {v: float(r.get("arms_share_pct") or 0.0) for v, r in data.items()}
    arms = {v: float(r.get("criterion_arms") or 0.0) for v, r in data.items()}
    ok = all(arms[v] > 0 and shares[v] >= ACTIVE_SHARE_PCT for v in data)
    low = min(shares, key=lambda v: shares[v])
    facts = (
        f"swing: criterion_arms from {min(arms.values()):.4g} to {max(arms.values()):.4g} "
        f"N²·m·s, share from {shares[low]:.2f} % (at {low:g} m/s) to "
        f"{max(shares.values()):.2f} %"
    )
    peaks = {v: shoulder_peak(sweep.folder, r) for v, r in data.items()}
    if any(p is not None for p in peaks.values()):
        known = [p for p in peaks.values() if p is not None]
        facts += f"; peak |shoulder torque| {min(known):.3g} to {max(known):.3g} N·m"
    return Claim("claim5", title, paper, rule, ok, facts)


def paper_claims(sweep: Sweep) -> list[Claim]:
    rows = sweep.rows
    return [
        claim_swing_bound(rows),
        claim_held_bound(rows),
        claim_swing_held(rows),
        claim_share(rows),
        claim_active(sweep),
    ]


# --------------------------------------------------------------------------- markdown


def table(headers: Sequence[str], rows: Iterable[Sequence[Any]]) -> str:
    lines = ["| " + " | ".join(headers) + " |", "|" + "---|" * len(headers)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def _speeds(values: Sequence[float]) -> str:
    return ", ".join(f"{v:g}" for v in values)


def _num(value: Any, fmt: str = ".4g") -> str:
    return "–" if value is None else format(float(value), fmt)


def note(notes: Mapping[str, str], key: str, what: str) -> str:
    text = notes.get(key)
    if text:
        return str(text).strip()
    return (
        f"<!-- notes:{key} -->\n> **Discussion to be written after the full runs** "
        f"(key `{key}` of the notes file): {what}"
    )


def provenance(sweep: Sweep) -> str:
    s = sweep.summary
    counts = s.get("counts", {})
    config = _first_config(sweep)
    grid = config.get("grid", {}).get("samples", "?")
    solver = config.get("solver", {})
    search = solver.get("search", "quick")
    starts = solver.get("starts", "?")
    if search in PRESETS and isinstance(starts, int):
        starts *= PRESETS[search].starts_factor
    build = solver.get("build", "?")
    ran = s.get("cross_mode", any("improved_by_cross_mode" in r for r in sweep.rows))
    crossed = ran and len({r.get("mode") for r in sweep.rows}) > 1
    total = sum(float(r.get("solve_time_total_s") or 0.0) for r in sweep.rows)
    return (
        f"`{_shown(sweep.folder)}` (sweep `{s.get('name')}` from `{s.get('source')}`): "
        f"{counts.get('cases')} cases, {counts.get('succeeded')} feasible, "
        f"{counts.get('failed')} failed, {counts.get('pending')} not run"
        f"{'' if s.get('complete') else ' (incomplete)'}; {grid} instants, {search} search "
        f"({starts} generated starts per case), {build} build, continuation "
        f"{'on' if s.get('continuation') else 'off'}, cross-mode pass "
        f"{'on' if crossed else 'off'}; "
        f"{total / 60:.1f} min of IPOPT time in all"
    )


def _shown(folder: Path) -> str:
    """``folder`` relative to the repository when it is inside it."""
    try:
        return str(Path(folder).resolve().relative_to(ROOT))
    except ValueError:
        return str(folder)


def _first_config(sweep: Sweep) -> dict[str, Any]:
    import json

    for row in sweep.rows:
        path = sweep.folder / "cases" / str(row["case_id"]) / "result.json"
        if path.is_file():
            return json.loads(path.read_text("utf-8")).get("config", {})
    return {}


def failures(sweep: Sweep) -> str:
    bad = [r for r in sweep.rows if r.get("status") != "pending" and not r.get("success")]
    if not bad:
        return "Every case found a feasible optimum."
    return "Cases without a feasible optimum: " + "; ".join(
        f"`{r['case_id']}` ({r.get('status')}: {r.get('error')})" for r in bad
    )


def paper_section(sweep: Sweep, figures: Mapping[str, str], notes: Mapping[str, str]) -> str:
    rows = sweep.rows
    claims = paper_claims(sweep)
    parts = [
        "## The paper's sweep: three arm modes versus speed",
        provenance(sweep) + ".",
        failures(sweep),
        f"![Criterion versus speed]({figures['paper_criterion']})",
        f"![Arms' share of the criterion]({figures['paper_arms_share']})",
        f"![Step length versus speed]({figures['paper_step_length']})",
        "### Criterion by speed",
        criterion_table(sweep),
        "### The claims, point by point",
        table(
            ["#", "paper's claim", "our result", "rule"],
            [(i + 1, c.title, c.verdict(), c.rule) for i, c in enumerate(claims)],
        ),
    ]
    for i, claim in enumerate(claims, start=1):
        parts += [
            f"#### ({i}) {claim.title}: {claim.verdict()}",
            f"Paper: _{claim.paper}_",
            f"Ours: {claim.facts}.",
            note(notes, claim.key, f"why claim ({i}) {'holds' if claim.holds else 'fails'}."),
        ]
    parts += [human_section(rows, figures), note(notes, "human", "compare with humans.")]
    return "\n\n".join(parts)


def criterion_table(sweep: Sweep) -> str:
    rows = sweep.rows
    data = {m: good(rows, m) for m in ("swing", "held", "bound")}
    speeds = sorted({round(float(r["speed"]), 9) for r in rows if r.get("speed") is not None})
    body = []
    for v in speeds:
        s, h, b = (data[m].get(v) for m in ("swing", "held", "bound"))
        body.append([
            f"{v:g}",
            _num(s and s["criterion"]),
            _num(h and h["criterion"]),
            _num(b and b["criterion"]),
            _num(s and s.get("arms_share_pct"), ".2f"),
            _num(h and h.get("arms_share_pct"), ".2f"),
            _num(b and s and pct(b["criterion"], s["criterion"]), "+.1f"),
            _num(h and s and pct(h["criterion"], s["criterion"]), "+.1f"),
        ])  # fmt: skip
    headers = ["V (m/s)", "C swing", "C held", "C bound", "arms % swing", "arms % held",
               "bound vs swing (%)", "held vs swing (%)"]  # fmt: skip
    return table(headers, body) + "\n\nC in N²·m·s; – marks a case without a feasible optimum."


def human_section(rows: Sequence[Row], figures: Mapping[str, str]) -> str:
    data = {m: good(rows, m) for m in ("swing", "held", "bound")}
    common = sorted(set(data["swing"]) & set(data["held"]) & set(data["bound"]))
    head = "### Beside human walking (Collins, Adamczyk and Kuo, Proc. R. Soc. B 2009)"
    if not common:
        return head + "\n\nNo speed where all three modes are feasible."
    v = min(common, key=lambda s: (abs(s - HUMAN_SPEED), -s))
    swing = data["swing"][v]["criterion"]
    ours = {m: pct(data[m][v]["criterion"], swing) for m in ("bound", "held")}
    body = [
        [f"arms {m}", f"{HUMAN_RELATIVE[m]:+.0f} % (metabolic, 1.25 m/s)", f"{ours[m]:+.1f} %"]
        for m in ("bound", "held")
    ]
    return "\n\n".join([
        head,
        f"Cost relative to normal arm swing; ours is the criterion at V = {v:g} m/s, the "
        "sweep's speed nearest to the humans' 1.25 m/s. The criterion "
        "(squared torques) is no metabolic cost: compare signs and ranking, not sizes.",
        table(["condition", "humans", "this model"], body),
        f"![Relative cost]({figures['paper_relative']})",
    ])  # fmt: skip


def sensitivity_section(
    key: str, sweep: Sweep | None, paper: Sweep | None, figures: Mapping[str, str],
    notes: Mapping[str, str],
) -> str:  # fmt: skip
    titles = {
        "epsilon": "Sensitivity: held mode, bound ε on the arms' velocity after impact",
        "kappa": "Sensitivity: least knee flexion before impact κ_min",
        "step": "Sensitivity: least step length",
    }
    head = f"## {titles[key]}"
    if sweep is None:
        name, config = SWEEPS[key]
        return f"{head}\n\n_Not run yet_: `armswing-sweep {config}` (→ `results/{name}/`)."
    axis = sweep.extra[0] if sweep.extra else None
    parts = [head, provenance(sweep) + ".", failures(sweep)]
    parts.append(f"![Criterion versus speed]({figures[f'{key}_criterion']})")
    if axis is not None:
        parts.append(sensitivity_table(key, sweep, paper, axis))
    what = {
        "epsilon": "how ε changes the held mode's cost and claims (2)-(3).",
        "kappa": "how κ_min changes the ordering of the modes.",
        "step": "how the least step length changes claim (1).",
    }[key]
    parts.append(note(notes, key, what))
    return "\n\n".join(parts)


def sensitivity_table(key: str, sweep: Sweep, paper: Sweep | None, axis: str) -> str:
    """Claims (1)-(3) for each value of the sweep's extra axis."""
    label = axis.split(".")[-1]
    body = []
    for value in extra_values(sweep.rows, axis):
        rows = [r for r in sweep.rows if r.get(axis) == value]
        if key == "epsilon" and paper is not None:  # bound and swing from the paper sweep
            rows += [r for r in paper.rows if r.get("mode") in ("swing", "bound")]
        claims = [
            claim_swing_bound(rows) if _has(rows, "swing", "bound") and key != "epsilon" else None,
            claim_held_bound(rows) if _has(rows, "held", "bound") else None,
            claim_swing_held(rows) if _has(rows, "swing", "held") else None,
        ]
        body.append([
            f"{label} = {'none' if value is None else format(value, 'g')}",
            *(c.verdict() + f" ({_short(c)})" if c else "–" for c in claims),
        ])  # fmt: skip
    if key == "epsilon":
        foot = "Swing and bound come from the paper sweep; (1) does not involve held."
    else:
        foot = "– : the modes needed are not in this sweep."
    headers = [label, "(1) swing < bound, V > 0.5", "(2) bound < held", "(3) swing < held"]
    return "\n\n".join([table(headers, body), foot, values_table(sweep, axis)])


def values_table(sweep: Sweep, axis: str) -> str:
    """Criterion by speed for every (mode, axis value) of a sensitivity sweep."""
    label = axis.split(".")[-1]
    columns = []
    for mode in ("swing", "held", "bound"):
        for value in extra_values(sweep.rows, axis):
            data = good(sweep.rows, mode, **{axis: value})
            if any(r.get("mode") == mode and r.get(axis) == value for r in sweep.rows):
                text = "none" if value is None else format(value, "g")
                columns.append((f"C {mode}, {label} = {text}", data))
    speeds = sorted({round(float(r["speed"]), 9) for r in sweep.rows})
    body = [
        [f"{v:g}", *(_num(d[v]["criterion"]) if v in d else "–" for _, d in columns)]
        for v in speeds
    ]
    return table(["V (m/s)", *(name for name, _ in columns)], body)


def _has(rows: Sequence[Row], *modes: str) -> bool:
    return all(any(r.get("mode") == m for r in rows) for m in modes)


def _short(claim: Claim) -> str:
    return claim.facts.split(";")[0].split(" (")[0]


# --------------------------------------------------------------------------- figures


def write_figures(sweeps: Mapping[str, Sweep | None], folder: Path, md: Path) -> dict[str, str]:
    """PNG files of the report; their paths relative to the markdown file."""
    folder.mkdir(parents=True, exist_ok=True)
    made: dict[str, Any] = {}
    paper = sweeps.get("paper")
    if paper is not None:
        made["paper_criterion"] = criterion_figure(paper.rows, paper.extra)
        made["paper_arms_share"] = arms_share_figure(paper.rows, paper.extra)
        made["paper_step_length"] = step_length_figure(paper.rows, paper.extra)
        made["paper_relative"] = relative_figure(paper.rows, paper.extra)
    for key in ("epsilon", "kappa", "step"):
        sweep = sweeps.get(key)
        if sweep is not None:
            made[f"{key}_criterion"] = criterion_figure(sweep.rows, sweep.extra)
    links = {}
    for name, fig in made.items():
        path = folder / f"{name}.png"
        fig.savefig(path, dpi=120)
        links[name] = Path(os.path.relpath(path, md.parent)).as_posix()
    return links


# --------------------------------------------------------------------------- main


def report(sweeps: Mapping[str, Sweep | None], figures: Mapping[str, str],
           notes: Mapping[str, str]) -> str:  # fmt: skip
    paper = sweeps.get("paper")
    parts = [
        "# Reproduction of Kaddar, Aoustin and Chevallereau (ESDA 2012)",
        "<!-- Generated by scripts/make_reproduction.py from the sweep folders; do not edit "
        "by hand: put the discussion in the notes file and run the script again. -->",
        "Every number below is computed from the sweeps' summaries by "
        "`scripts/make_reproduction.py`; the verdicts follow the rules stated beside them.",
        note(notes, "intro", "what was run and how it differs from the paper."),
    ]
    if paper is None:
        parts.append(
            "## The paper's sweep\n\n_Not run yet_: `armswing-sweep configs/sweep_paper.yaml`."
        )
    else:
        parts.append(paper_section(paper, figures, notes))
    for key in ("epsilon", "kappa", "step"):
        parts.append(sensitivity_section(key, sweeps.get(key), paper, figures, notes))
    parts += ["## Conclusion", note(notes, "conclusion", "what reproduces and what does not.")]
    return "\n\n".join(parts) + "\n"


def read_notes(path: Path) -> dict[str, str]:
    if not path.is_file():
        return {}
    data = yaml.safe_load(path.read_text("utf-8")) or {}
    if not isinstance(data, dict):
        raise SystemExit(f"make_reproduction: {path}: expected a mapping of section -> text")
    return {str(k): str(v) for k, v in data.items() if v}


def parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    for key, (name, _) in SWEEPS.items():
        ap.add_argument(f"--{key}", type=Path, default=ROOT / "results" / name,
                        help=f"sweep folder (default results/{name})")  # fmt: skip
    ap.add_argument("--notes", type=Path, default=ROOT / "docs" / "reproduction_notes.yaml",
                    help="YAML of the discussion texts")  # fmt: skip
    ap.add_argument("--md", type=Path, default=ROOT / "docs" / "reproduction.md")
    ap.add_argument("--figures", type=Path, default=ROOT / "docs" / "figures")
    ap.add_argument("--dry-run", action="store_true", help="print the report, write no file")
    return ap


def main(argv: Sequence[str] | None = None) -> int:
    args = parser().parse_args(argv)
    sweeps = {key: load(key, getattr(args, key)) for key in SWEEPS}
    if all(s is None for s in sweeps.values()):
        print("make_reproduction: no sweep folder found (run the sweeps first)", file=sys.stderr)
        return 2
    notes = read_notes(args.notes)
    if args.dry_run:
        with tempfile.TemporaryDirectory() as tmp:
            figures = write_figures(sweeps, Path(tmp) / "figures", args.md)
            print(report(sweeps, figures, notes), end="")
        return 0
    figures = write_figures(sweeps, args.figures, args.md)
    args.md.parent.mkdir(parents=True, exist_ok=True)
    from armswing.io import atomic_write_text

    atomic_write_text(args.md, report(sweeps, figures, notes))
    print(f"wrote {args.md} and {len(figures)} figures in {args.figures}/")
    return 0


if __name__ == "__main__":
    sys.exit(main())
