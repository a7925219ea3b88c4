"""``armswing-verify RESULT_DIR``: check an optimized gait independently of the optimizer.

Prints a readable report and writes ``verify.json`` beside ``result.json`` (or to
``--json PATH``). Exit codes: 0 every check passed; 1 a check failed (named on
stderr; an incomplete ``trajectory.csv`` fails the record check); 2 bad input
(missing folder or ``result.json``, a malformed result file: one line naming the
file and the key, from :mod:`armswing.gait.results.result_file`; a result that cannot be
verified; ``--engine mujoco`` without mujoco installed); 130 interrupted.
Feed-forward stability is reported, never pass/fail. ``--engine mujoco`` adds the
replay in MuJoCo (:mod:`armswing.verify.engine`) to the report and the verdict.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from armswing.cli.common import (
    EXIT_FAILED_CHECK,
    EXIT_INTERRUPTED,
    EXIT_OK,
    OneLineParser,
    add_set_option,
    fail,
    guarded,
    positive_int,
    refused_output,
    with_result_overrides,
)

PROG = "armswing-verify"
#: a failed closed loop whose error decays fewer time constants than this in a step
#: gets a note with gains made for the step
SLOW_LOOP = 4.0


def parser() -> argparse.ArgumentParser:
    """Arguments of ``armswing-verify``."""
    ap = OneLineParser(
        prog=PROG,
        description="Verify an optimized gait: dense constraint re-check, cyclicity, "
        "criterion, hybrid simulation, feed-forward stability and the return map.",
    )
    ap.add_argument("result_dir", metavar="RESULT_DIR", help="folder holding result.json")
    ap.add_argument(
        "--steps",
        type=positive_int,
        metavar="K",
        help="steps to simulate (default: the result's verify.steps)",
    )
    ap.add_argument(
        "--no-simulation",
        action="store_true",
        help="dense re-check, cyclicity and criterion only (fast)",
    )
    ap.add_argument(
        "--engine",
        choices=("mujoco",),
        help="also replay the gait in this physics engine (needs the [engine] extra)",
    )
    ap.add_argument(
        "--gif",
        metavar="PATH",
        help="with --engine: write an animated GIF of the engine's replay",
    )
    ap.add_argument(
        "--json",
        metavar="PATH",
        help="where to write the JSON report (default: RESULT_DIR/verify.json, replaced)",
    )
    ap.add_argument("--force", action="store_true", help="replace an existing --json or --gif")
    add_set_option(ap, "the result's configuration for the checks")
    return ap


# --------------------------------------------------------------------- rendering


def _num(x: float | None, fmt: str = ".4g") -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "-"
    if isinstance(x, float) and math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return format(x, fmt)


def _mark(ok: bool) -> str:
    return "ok" if ok else "FAIL"


def _where(m) -> str:
    parts = []
    if m.time is not None:
        parts.append(f"t = {m.time:.4f} s")
    if m.component:
        parts.append(m.component)
    return ", ".join(parts) if parts else "-"


def _margin_rows(margins, indent: str = "   ") -> list[str]:
    """The margins' table; each column as wide as its longest entry, two spaces apart."""
    name = max([len("constraint"), *(len(m.name) for m in margins)]) + 2
    unit = max([len("unit"), *(len(m.unit) for m in margins)]) + 2
    where = max([len("where"), *(len(_where(m)) for m in margins)]) + 2
    rows = [
        f"{indent}{'constraint':<{name}}{'worst margin':>13}  {'unit':<{unit}}{'where':<{where}}"
    ]
    for m in margins:
        rows.append(
            f"{indent}{m.name:<{name}}{_num(m.margin, '+.4g'):>13}  {m.unit:<{unit}}"
            f"{_where(m):<{where}}{_mark(m.passed)}"
        )
    return rows


def _eigen_line(rm) -> str:
    if rm.failed:
        return f"{rm.failed} perturbed steps without touchdown at every step tried"
    mods = ", ".join(_num(abs(e), ".3g") for e in rm.eigenvalues[:6])
    return f"|λ| = {mods}, …"


def _render_header(report) -> list[str]:
    r, ref, cfg = report.result, report.reference, report.config
    ok = "feasible optimum" if r.success else "NO feasible optimum"
    return [
        f"gait: mode {r.mode} (n = {r.n}), V = {ref.V:g} m/s, d = {ref.d:.4f} m, "
        f"T = {ref.T:.4f} s, criterion {_num(r.criterion, '.6g')} N²·m·s",
        f"      optimizer: {r.status} ({ok}), {cfg.grid.samples} instants",
    ]


def _render_dense(report) -> list[str]:
    cfg, crit = report.config, report.criterion
    tol = cfg.solver.feasibility_tol
    lines = [
        "",
        f"1. Dense re-check on {report.dense_instants} instants "
        f"({cfg.verify.dense_factor} x denser than the {cfg.grid.samples} optimized),",
        "   recomputed from the polynomials with the model",
        f"   margin >= 0: satisfied; passes when the violation is <= {tol:g} "
        "in the constraint's unit",
        *_margin_rows(report.dense),
        "",
        f"   {'consistency':<24}{'error':>13}  {'unit':<11}{'what':<32}",
    ]
    for a in report.cyclicity + report.record:
        lines.append(
            f"   {a.name:<24}{_num(a.error, '.3g'):>13}  {a.unit:<11}{a.detail:<32}"
            f"{_mark(a.passed)}"
        )
    arms = ""
    if report.result.n == 8:
        arms = f"\n   arms share: quad {crit.arms:.6g} vs stored {_num(crit.stored_arms, '.6g')}"
    lines.append(
        f"\n   criterion: adaptive quadrature {crit.value:.8g} N²·m·s ({crit.evaluations} "
        f"evaluations, error estimate {crit.quad_error:.1e})\n"
        f"   vs stored {_num(crit.stored, '.8g')}: relative difference "
        f"{crit.relative_difference:.2e} (<= 1 %) {_mark(crit.passed)}{arms}"
    )
    return lines


def _render_closed(report) -> list[str]:
    cl, cfg, T = report.closed_loop, report.config, report.reference.T
    v = cfg.verify
    lines = [
        "",
        f"2. Hybrid simulation, {cl.requested} steps: feed-forward + computed torque "
        f"(kp = {cl.kp:.4g} 1/s², kd = {cl.kd:.4g} 1/s),",
        f"   gains {cl.gains},",
        f"   DOP853 rtol {v.rtol:g} atol {v.atol:g}, touchdown event, impact map, relabelling",
        "   error: scaled state distance max(|q - q_ref|∞, T |dq - dq_ref|∞) in rad, "
        f"tube {v.tube:g}",
        f"   {'step':>4}  {'touchdown (s)':>13}  {'minus T (s)':>11}  {'start error':>11}  "
        f"{'max error':>10}  {'at t (s)':>8}  contact",
    ]
    for o in cl.steps:
        td = "none" if o.touchdown is None else f"{o.touchdown:.6f}"
        dt = "-" if o.touchdown is None else f"{o.touchdown - T:+.1e}"
        lines.append(
            f"   {o.index:>4}  {td:>13}  {dt:>11}  {o.start_error:>11.2e}  "
            f"{o.tube_error:>10.2e}  {o.tube_time:>8.4f}  {_mark(o.contact_ok)}"
        )
    inside = cl.steps_in_tube == cl.requested
    lines.append(
        f"   stayed in the tube for {cl.steps_in_tube} of {cl.requested} steps "
        f"{_mark(inside)}; contact conditions along the simulated motion "
        f"{_mark(cl.contact_ok)}"
    )
    from armswing.config import Verify
    from armswing.verify.simulation import error_decay_rate, step_gains

    rate = error_decay_rate(cl.kp, cl.kd)
    if not (inside and cl.contact_ok) and 0.0 < rate * T < SLOW_LOOP:
        n = max(v.time_constants, Verify.time_constants)
        kp, kd = step_gains(T, n)
        lines.append(
            f"   note: the feedback's error decays as exp(-t / {1 / rate:.2g} s), slow against "
            f"the step (T = {T:.3g} s); the gains scaled to the step, --set verify.kp=null "
            f"--set verify.kd=null --set verify.time_constants={n:g} (kp = {kp:.4g}, "
            f"kd = {kd:.4g}), tell whether the gait can be held at all"
        )
    worst = {}
    for o in cl.steps:
        for m in o.contact:
            if m.name not in worst or m.margin < worst[m.name].margin:
                worst[m.name] = m
    lines.append("   worst simulated contact margins over all steps:")
    lines += _margin_rows(list(worst.values()), "     ")
    return lines


def _render_open(report) -> list[str]:
    ol = report.open_loop
    lines = [
        "",
        "3. Feed-forward alone (kp = kd = 0, torques Γ_ref(t)): reported, not pass/fail",
    ]
    for o in ol.steps:
        td = "no touchdown" if o.touchdown is None else f"touchdown {o.touchdown:.4f} s"
        lines.append(
            f"   step {o.index}: max error {o.tube_error:.2e} at t = {o.tube_time:.4f} s, {td}"
        )
    left = ol.left_tube
    if left is None:
        lines.append(f"   stayed in the tube ({ol.tube:g}) for all {ol.requested} steps")
    else:
        lines.append(
            f"   left the tube ({ol.tube:g}) in step {left[0]} at t = {_num(left[1], '.4f')} s"
            f" of that step: {ol.steps_in_tube} complete step(s) inside"
        )
    return lines


def _render_map(report) -> list[str]:
    fb, op = report.map_feedback, report.map_open
    n2 = report.reference.x_star.size
    lines = [
        "",
        f"4. Linearized return map P: (q, dq) at a step start -> (q, dq) at the next one "
        f"({n2} x {n2}),",
        "   central differences, one simulated step per perturbed component and sign",
    ]
    for label, rm, judged in (("with feedback", fb, True), ("feed-forward", op, False)):
        verdict = _mark(rm.spectral_radius < 1.0) if judged else "(reported)"
        tried = ", ".join(f"{h:g}: {_num(r, '.4g')}" for h, r, _ in rm.tried)
        lines += [
            f"   {label}: spectral radius {_num(rm.spectral_radius, '.4g')} "
            f"{'< 1' if rm.spectral_radius < 1 else '>= 1'} {verdict}   (h = {rm.h:g})",
            f"     {_eigen_line(rm)}",
            f"     radius per step h tried: {tried}; |P(x*) - x*| = "
            f"{_num(rm.fixed_point_error, '.2e')} rad",
        ]
        if rm.early:
            lines.append(
                f"     not smooth here: {len(rm.early)} perturbed step(s) touched down early "
                f"(the earliest at {min(rm.early):.4f} s, T = {report.reference.T:.4f} s), so "
                "the differences measure that jump: the sole has no margin where it "
                "comes closest to the ground"
            )
    return lines


def render(report, engine=None, engine_text: str = "") -> str:
    """The terminal report of a :class:`~armswing.verify.VerifyReport`, with the MuJoCo
    replay's part (``engine``, its report, and ``engine_text``) before the one verdict
    of all the checks."""
    lines = _render_header(report) + _render_dense(report)
    if report.closed_loop is not None:
        lines += _render_closed(report) + _render_open(report) + _render_map(report)
    else:
        lines += ["", "2.-4. simulation skipped (--no-simulation)"]
    if engine_text:
        lines.append(engine_text)
    checks = report.checks() + (engine.checks() if engine is not None else [])
    failures = [name for name, ok in checks if not ok]
    lines.append("")
    if report.not_rechecked:
        lines.append(
            f"not re-checked: {', '.join(report.not_rechecked)} (added through the "
            "Python API: the result holds no function to evaluate)"
        )
    if not failures:
        lines.append(f"verdict: PASS ({len(checks)} checks)")
    else:
        lines.append(
            f"verdict: FAIL ({len(failures)} of {len(checks)} checks): " + ", ".join(failures)
        )
    return "\n".join(lines)


# --------------------------------------------------------------------- main


@guarded(PROG)
def main(argv: list[str] | None = None) -> int:
    """Entry point of ``armswing-verify``."""
    args = parser().parse_args(argv)
    folder = Path(args.result_dir)
    if not folder.is_dir():
        return fail(PROG, f"{folder}: no such result folder")
    if not (folder / "result.json").is_file():
        return fail(PROG, f"{folder}: no result.json in the folder")

    if args.gif and not args.engine:
        return fail(PROG, "--gif needs --engine mujoco")
    for option, given in (("--json", args.json), ("--gif", args.gif)):
        if given is not None and (
            refused := refused_output(Path(given), args.force, option, folder)
        ):
            return fail(PROG, refused)
    if args.engine:
        from armswing.verify.engine import EngineUnavailableError, require_mujoco

        try:
            require_mujoco()
        except EngineUnavailableError as exc:
            return fail(PROG, f"--engine mujoco: {exc}")

    from armswing.config import ConfigError
    from armswing.gait.results.result_file import ResultFileError, load_result
    from armswing.util.files import atomic_write_json
    from armswing.verify import VerifyInputError, verify

    try:
        result = with_result_overrides(load_result(folder), args.sets)
    except (ResultFileError, ConfigError) as exc:
        return fail(PROG, str(exc))

    def progress(message: str) -> None:
        if sys.stderr.isatty():
            print(f"{PROG}: {message} …", file=sys.stderr, flush=True)

    from armswing.util.heartbeat import heartbeat

    try:  # in a terminal, a line every few seconds of a long part too
        with heartbeat(progress if sys.stderr.isatty() else None, "verifying"):
            report = verify(
                result, steps=args.steps, simulate=not args.no_simulation, progress=progress
            )
    except VerifyInputError as exc:
        return fail(PROG, f"{folder}: {exc}")
    except KeyboardInterrupt:
        return fail(PROG, "interrupted; nothing was written", EXIT_INTERRUPTED)
    target = Path(args.json) if args.json else folder / "verify.json"
    doc = report.to_dict()
    failures = list(report.failures)
    engine, engine_text = None, ""
    if args.engine:
        from armswing.verify.engine import engine_check

        try:
            engine, engine_text = engine_check(report, args.steps, args.gif, progress)
        except KeyboardInterrupt:
            return fail(PROG, "interrupted; nothing was written", EXIT_INTERRUPTED)
        doc["engine"] = engine.to_dict()
        failures += engine.failures
        doc["passed"], doc["failures"] = not failures, failures
    print(f"{PROG} {folder}")
    print(render(report, engine, engine_text))
    try:
        atomic_write_json(target, doc)
    except OSError as exc:
        return fail(PROG, f"cannot write {target}: {exc.strerror or exc}")
    print(f"report written to {target}")
    if failures:
        print(f"{PROG}: FAIL: {', '.join(failures)}", file=sys.stderr)
        return EXIT_FAILED_CHECK
    return EXIT_OK


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
