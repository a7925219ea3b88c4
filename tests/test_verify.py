"""armswing-verify: independent checks of optimized gaits.

Gaits are optimized once per module on a coarse grid (21 instants, one start)
and reused; corruptions work on copies.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import shutil
from pathlib import Path

import numpy as np
import pytest

from armswing.cli.verify import main
from armswing.config import config_from_dict
from armswing.gait.nlp.problem import GaitProblem
from armswing.gait.results.result_file import load_result
from armswing.gait.search.solve import solve
from armswing.model.biped import Biped
from armswing.verify import (
    HybridSimulator,
    Margin,
    reference_from_result,
    result_config,
    state_distance,
    worst_margin,
)

#: the closed loop must stay this close to the orbit (scaled state norm, rad)
ORBIT_TOL = 1e-6


@pytest.fixture(scope="module")
def gaits(tmp_path_factory) -> dict[str, Path]:
    """One solved gait per mode, 21 instants, one start."""
    root = tmp_path_factory.mktemp("gaits")
    out = {}
    for mode in ("swing", "held", "bound"):
        cfg = config_from_dict(
            {
                "mode": mode,
                "speed": 0.8,
                "grid": {"samples": 21},
                "solver": {"starts": 1, "build": "sx"},
            }
        )
        result = solve(GaitProblem(cfg))
        assert result.success, f"{mode}: {result.message}"
        out[mode] = result.write(root / mode)
    return out


@pytest.fixture(scope="module")
def swing_full(gaits, tmp_path_factory) -> tuple[int, str, dict]:
    """The whole verification (3 simulated steps) of the swing gait, run once
    (capsys is function-scoped, so stdout is captured by hand)."""
    target = tmp_path_factory.mktemp("full") / "verify.json"
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        code = main([str(gaits["swing"]), "--steps", "3", "--json", str(target)])
    return code, buf.getvalue(), json.loads(target.read_text("utf-8"))


def _copy(src: Path, dst: Path) -> Path:
    shutil.copytree(src, dst)
    return dst


def _edit(folder: Path, change) -> None:
    path = folder / "result.json"
    data = json.loads(path.read_text("utf-8"))
    change(data)
    path.write_text(json.dumps(data), "utf-8")


# ----------------------------------------------------------------- passing gaits


@pytest.mark.slow
@pytest.mark.parametrize("mode", ["swing", "held", "bound"])
def test_dense_check_passes_on_each_mode(gaits, mode, tmp_path, capsys):
    target = tmp_path / "v.json"
    code = main([str(gaits[mode]), "--no-simulation", "--json", str(target)])
    out = capsys.readouterr().out
    assert code == 0, out
    doc = json.loads(target.read_text("utf-8"))
    assert doc["passed"] and doc["failures"] == []
    names = {c["name"] for c in doc["dense"]["constraints"]}
    assert {"no_takeoff", "friction", "zmp", "clearance", "torque", "impulse_cop"} <= names
    assert ("arm_swing" in names) == (mode == "swing")
    assert ("held_pose_at_impact" in names) == (mode == "held")
    assert doc["dense"]["instants"] == 20 * 20 + 1
    assert all(c["passed"] for c in doc["cyclicity"])
    assert doc["criterion"]["relative_difference"] < 0.01
    assert "closed_loop" not in doc
    assert "verdict: PASS" in out


@pytest.mark.slow
def test_full_verification_passes_on_swing(swing_full):
    code, out, doc = swing_full
    assert code == 0, out
    cl = doc["closed_loop"]
    assert cl["simulated_steps"] == cl["steps_in_tube"] == 3
    assert cl["contact_ok"]
    assert doc["return_map_feedback"]["spectral_radius"] < 1.0
    assert len(doc["return_map_feedback"]["moduli"]) == 16
    T = doc["period"]  # the gains used, scaled to the step by default, are recorded
    assert doc["verify_config"]["kp"] is None and doc["verify_config"]["time_constants"] == 10
    assert cl["kp"] == pytest.approx((10 / T) ** 2) and cl["kd"] == pytest.approx(20 / T)
    assert cl["gains"].startswith("scaled to T by the step rule")
    assert f"(kp = {cl['kp']:.4g} 1/s², kd = {cl['kd']:.4g} 1/s)," in out
    assert f"   gains {cl['gains']}," in out
    assert doc["feed_forward"]["kp"] == doc["feed_forward"]["kd"] == 0.0
    for section in ("1. Dense re-check", "2. Hybrid simulation", "3. Feed-forward alone",
                    "4. Linearized return map", "verdict: PASS"):  # fmt: skip
        assert section in out


@pytest.mark.slow
def test_feed_forward_is_reported_not_judged(swing_full):
    code, out, doc = swing_full
    ff = doc["feed_forward"]
    assert ff["pass_fail"] is False
    # open loop: the orbit is unstable, the state leaves the tube within the 3 steps
    assert ff["left_tube"] is not None and ff["steps_in_tube"] < 3
    assert doc["return_map_feed_forward"]["spectral_radius"] > 1.0
    assert code == 0  # and that does not fail the verification
    assert "reported, not pass/fail" in out


@pytest.mark.slow
def test_closed_loop_stays_on_the_orbit_for_ten_steps(gaits):
    result = load_result(gaits["swing"])
    config = result_config(result)
    biped = Biped(config.n, config.model)
    ref = reference_from_result(result, biped)
    steps = HybridSimulator(ref, biped, config).run(10, feedback=True)
    assert len(steps) == 10
    # The touchdown is where the simulated sole (accurate to about 1e-8 m at the
    # integrator's tolerances of 1e-9) meets the ground, descending at about 0.1 m/s:
    # within 1e-7 s of T. A touchdown early by dt enters the impact with the rates off
    # by about the joint accelerations times dt (ACCEL), and the feedback takes that
    # back within a step. Measured (scipy 1.17.1, numpy 2.4.6, casadi 3.8.2): step 5
    # 2.6e-8 s early with the heel 2.7e-9 m low, step 6 starting 2.4e-6 off, step 7
    # 1.3e-8; every other touchdown within 1.3e-11 s (earlier versions: all steps).
    accel, shift = 100.0, 0.0
    for o in steps:
        assert o.touchdown is not None
        assert abs(o.touchdown - ref.T) < 1e-7
        assert o.start_error < ORBIT_TOL + accel * shift
        shift = max(shift, abs(o.touchdown - ref.T))
        assert o.tube_error < ORBIT_TOL + accel * shift
        assert o.contact_ok, [m.name for m in o.contact if not m.passed]
        shift = abs(o.touchdown - ref.T)
    assert steps[-1].start_error < ORBIT_TOL  # back on the orbit


# ----------------------------------------------------------------- failing gaits


@pytest.mark.slow
def test_edited_start_breaks_cyclicity(gaits, tmp_path, capsys):
    folder = _copy(gaits["swing"], tmp_path / "edited")

    def change(data):
        data["q_ini"][0] += 0.01

    _edit(folder, change)
    code = main([str(folder), "--no-simulation"])
    captured = capsys.readouterr()
    assert code == 1
    assert "cyclicity:q" in captured.err
    assert "FAIL" in captured.out
    doc = json.loads((folder / "verify.json").read_text("utf-8"))
    assert not doc["passed"] and "cyclicity:q" in doc["failures"]


@pytest.mark.slow
def test_torque_limit_of_one_newton_metre_fails(gaits, tmp_path, capsys):
    folder = _copy(gaits["bound"], tmp_path / "weak")

    def change(data):
        data["config"]["limits"]["torque_max"] = 1.0

    _edit(folder, change)
    code = main([str(folder), "--no-simulation"])
    captured = capsys.readouterr()
    assert code == 1
    assert "dense:torque" in captured.err
    doc = json.loads((folder / "verify.json").read_text("utf-8"))
    torque = next(c for c in doc["dense"]["constraints"] if c["name"] == "torque")
    assert torque["violation"] > 10.0 and not torque["passed"]


# ----------------------------------------------------------------- bad input


def _one_error_line(err: str) -> None:
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("armswing-verify: error: ")


def test_missing_folder_is_bad_input(tmp_path, capsys):
    assert main([str(tmp_path / "nowhere")]) == 2
    _one_error_line(capsys.readouterr().err)


def test_folder_without_result_is_bad_input(tmp_path, capsys):
    assert main([str(tmp_path)]) == 2
    _one_error_line(capsys.readouterr().err)


def test_corrupt_json_is_bad_input(tmp_path, capsys):
    (tmp_path / "result.json").write_text('{"mode": "swing", ', "utf-8")
    assert main([str(tmp_path)]) == 2
    err = capsys.readouterr().err
    _one_error_line(err)
    assert "expected valid JSON" in err


def test_json_of_the_wrong_shape_is_bad_input(tmp_path, capsys):
    (tmp_path / "result.json").write_text("[1, 2, 3]", "utf-8")
    assert main([str(tmp_path)]) == 2
    _one_error_line(capsys.readouterr().err)


@pytest.mark.slow
def test_wrong_parameter_count_is_bad_input(gaits, tmp_path, capsys):
    folder = _copy(gaits["bound"], tmp_path / "short")
    _edit(folder, lambda data: data["params"].pop())
    assert main([str(folder), "--no-simulation"]) == 2
    err = capsys.readouterr().err
    _one_error_line(err)
    assert "params" in err


@pytest.mark.slow
def test_invalid_stored_config_is_bad_input(gaits, tmp_path, capsys):
    folder = _copy(gaits["bound"], tmp_path / "badcfg")

    def change(data):
        data["config"]["limits"]["friction"] = -1

    _edit(folder, change)
    assert main([str(folder), "--no-simulation"]) == 2
    err = capsys.readouterr().err
    _one_error_line(err)
    assert "limits.friction" in err


@pytest.mark.slow
def test_one_gain_set_alone_is_bad_input(gaits, capsys):
    """The stored gains are null (scaled to the step): ``--set verify.kp`` alone is no
    fixed pair, and the error names the missing key."""
    assert main([str(gaits["bound"]), "--no-simulation", "--set", "verify.kp=900"]) == 2
    err = capsys.readouterr().err
    _one_error_line(err)
    assert "verify.kd: expected a number >= 0 with verify.kp (900.0)" in err


def test_bad_steps_flag_is_rejected(tmp_path):
    with pytest.raises(SystemExit) as info:
        main([str(tmp_path), "--steps", "0"])
    assert info.value.code == 2


# ----------------------------------------------------------------- helpers


def test_worst_margin_reports_the_worst_instant_and_component():
    t = np.array([0.0, 0.1, 0.2])
    values = np.array([[1.0, 5.0], [2.0, 9.5], [0.5, 4.0]])
    m = worst_margin("torque", values, -10.0, 10.0, "N·m", 1e-3, t, ["j1", "j2"])
    assert m.margin == pytest.approx(0.5)
    assert m.time == pytest.approx(0.1) and m.component == "j2"
    assert m.passed


def test_margin_tolerance_and_nan():
    assert Margin("x", -5e-4, "m", 1e-3).passed
    assert not Margin("x", -2e-3, "m", 1e-3).passed
    assert not Margin("x", math.nan, "m", 1e-3).passed
    nan = worst_margin("zmp", np.array([0.0, math.nan]), -1.0, 1.0, "m", 1e-3, np.arange(2.0))
    assert not nan.passed


def test_state_distance_scales_rates_by_the_period():
    x = np.array([0.01, 0.0, 0.0, 0.5])
    d = state_distance(x, np.zeros(4), 2, 0.4)
    assert d[0] == pytest.approx(0.2)  # 0.4 s * 0.5 rad/s beats 0.01 rad


@pytest.mark.parametrize("kp, kd", [(400.0, 40.0), (400.0, 100.0), (400.0, 10.0), (1.0, 3.0)])
def test_error_decay_rate_is_the_slowest_root(kp, kd):
    """The decay rate of ë + kd ė + kp e = 0 against numpy's roots of s² + kd s + kp."""
    from armswing.verify.simulation import error_decay_rate

    roots = np.roots([1.0, kd, kp])
    assert error_decay_rate(kp, kd) == pytest.approx(min(-roots.real), rel=1e-9)


def test_step_gains_are_critically_damped_and_decay_per_step():
    from armswing.verify.simulation import error_decay_rate, step_gains

    for period in (0.14, 0.46, 1.9):
        kp, kd = step_gains(period, per_step=10.0)
        assert kd * kd == pytest.approx(4.0 * kp, rel=1e-12)  # a double root
        assert error_decay_rate(kp, kd) * period == pytest.approx(10.0, rel=1e-6)
    assert error_decay_rate(0.0, 0.0) == 0.0  # feed-forward alone: nothing decays


def test_feedback_gains_are_scaled_to_the_step_unless_fixed():
    """Both gains null (the default): the step rule, kp = (N/T)², kd = 2N/T, whose
    error decays N/T; a fixed pair is returned as given at every step duration."""
    from armswing.config import Verify
    from armswing.verify.simulation import error_decay_rate, feedback_gains, gains_rule

    default = Verify()
    assert (default.kp, default.kd, default.time_constants) == (None, None, 10.0)
    for period in (0.18, 0.46, 1.3):
        for n in (2.0, 10.0, 25.0):
            kp, kd = feedback_gains(Verify(time_constants=n), period)
            assert kp == pytest.approx((n / period) ** 2, rel=1e-12)
            assert kd == pytest.approx(2.0 * n / period, rel=1e-12)
            assert error_decay_rate(kp, kd) == pytest.approx(n / period, rel=1e-6)
        assert feedback_gains(Verify(kp=400.0, kd=40.0, time_constants=3.0), period) == (
            400.0,
            40.0,
        )
        assert feedback_gains(Verify(kp=0.0, kd=0.0), period) == (0.0, 0.0)
    short, long = feedback_gains(default, 0.18), feedback_gains(default, 0.46)
    assert short[0] / long[0] == pytest.approx((0.46 / 0.18) ** 2)  # faster for shorter
    assert gains_rule(default, 0.18).startswith("scaled to T by the step rule kp = (10/T)²")
    fixed = gains_rule(Verify(kp=400.0, kd=40.0), 0.18)  # 20/s over 0.18 s
    assert fixed == "fixed (verify.kp, verify.kd): 3.6 time constants of the error per step"
    assert gains_rule(Verify(kp=400.0, kd=40.0), 0.46).startswith(
        "fixed (verify.kp, verify.kd): 9.2"
    )


def _tracking_error_at_touchdown(gait: Path, overrides: dict) -> tuple[float, np.ndarray, float]:
    """The step period, the joint-angle error ``q - q_ref`` over the initial one and
    the time, at the touchdown of a step started with every joint angle off by
    ``E0`` (the sign whose touchdown comes before ``T``, where the reference is not
    clamped)."""
    result = load_result(gait)
    config = result_config(result)
    config = config_from_dict(
        {**config.to_dict(), "verify": {**config.verify.to_dict(), **overrides}}
    )
    biped = Biped(config.n, config.model)
    ref = reference_from_result(result, biped)
    sim = HybridSimulator(ref, biped, config)
    for sign in (1.0, -1.0):
        x0 = ref.x_star.copy()
        x0[: ref.n] += sign * E0
        o = sim.step(x0, feedback=True, diagnose=False)
        assert o.touchdown is not None
        if o.touchdown <= ref.T:
            q_ref = ref.at(o.touchdown)[0][0]
            return ref.T, (o.x_minus[: ref.n] - q_ref) / (sign * E0), o.touchdown
    raise AssertionError("neither perturbation touched down before T")


#: the initial joint-angle error of :func:`_tracking_error_at_touchdown` (rad)
E0 = 1e-3


@pytest.mark.slow
@pytest.mark.parametrize("fixed", [False, True], ids=["scaled", "fixed 400, 40"])
def test_a_short_step_decays_the_error_as_the_gains_rule_says(gaits, fixed):
    """The held gait's step is short (T about 0.18 s). Under computed torque every
    joint's error obeys ë + kd ė + kp e = 0, so a start off by e0 (at rest relative
    to the reference) is e0 (1 + λt) exp(-λt) at t, λ = kd / 2 when critically damped:
    with the gains scaled to T, (1 + 10) exp(-10) = 5e-4 at T; with the fixed pair
    400, 40 (λ = 20/s, 3.6 time constants) about 0.13. The simulation of the hybrid
    model measures it at the touchdown (the event located by the integrator, on this
    gait about 5 % before T)."""
    from armswing.verify.simulation import error_decay_rate

    over = {"kp": 400.0, "kd": 40.0} if fixed else {}
    T, ratio, t = _tracking_error_at_touchdown(gaits["held"], over)
    assert 0.15 < T < 0.22 and t > 0.9 * T
    rate = 20.0 if fixed else 10.0 / T
    kp, kd = (400.0, 40.0) if fixed else (rate**2, 2 * rate)
    assert error_decay_rate(kp, kd) == pytest.approx(rate)
    expected = (1.0 + rate * t) * math.exp(-rate * t)
    # measured: within 1e-7 (scaled) and 5e-7 (fixed) of it, relative
    assert ratio == pytest.approx(np.full(ratio.size, expected), rel=1e-5)


@pytest.mark.slow
def test_a_failed_slow_fixed_pair_is_told_the_scaled_gains(gaits, tmp_path):
    """Fixed gains 400, 40 damp the held step's error 3.6 time constants: when that
    loop fails, the report says so and gives the gains the step rule makes for T."""
    target = tmp_path / "v.json"
    buf = io.StringIO()
    fixed = ["--set", "verify.kp=400", "--set", "verify.kd=40"]
    with contextlib.redirect_stdout(buf):
        code = main([str(gaits["held"]), "--steps", "2", *fixed, "--json", str(target)])
    out, doc = buf.getvalue(), json.loads(target.read_text("utf-8"))
    T = doc["period"]
    assert code == 1 and not doc["closed_loop"]["contact_ok"]
    assert doc["closed_loop"]["gains"] == (
        f"fixed (verify.kp, verify.kd): {20 * T:.3g} time constants of the error per step"
    )
    assert (
        "--set verify.kp=null --set verify.kd=null --set verify.time_constants=10 "
        f"(kp = {(10 / T) ** 2:.4g}, kd = {20 / T:.4g})"
    ) in out


class _LinearStep:
    """A stand-in for HybridSimulator: the step map x -> x* + A (x - x*), touching
    down at T, except that a perturbation of the first component by more than
    ``graze`` touches down early, 0.2 T sooner, at a state 1e-2 off the map (a sole
    that grazes the ground)."""

    def __init__(self, A, graze=None):
        from types import SimpleNamespace

        self.A, self.graze = A, graze
        n2 = A.shape[0]
        self.ref = SimpleNamespace(x_star=np.linspace(0.1, 0.2, n2), n=n2 // 2, T=0.5)
        self.config = SimpleNamespace(verify=SimpleNamespace(early_contact_tol=0.005))

    def step(self, x, feedback, diagnose=False):
        from types import SimpleNamespace

        d = x - self.ref.x_star
        nxt, td = self.ref.x_star + self.A @ d, self.ref.T
        if self.graze is not None and d[0] > self.graze:
            nxt, td = nxt + 1e-2, 0.8 * self.ref.T
        return SimpleNamespace(x_next=nxt, touchdown=td)


def test_return_map_of_a_linear_step_is_its_matrix_and_an_early_touchdown_is_named():
    """Central differences of a linear step map give the matrix itself (radius = the
    largest eigenvalue modulus); a perturbation that makes the step touch down early
    is reported, with the jump's huge radius, and the JSON lists its touchdown."""
    from armswing.verify.poincare import return_map

    rng = np.random.default_rng(4)
    A = 0.3 * rng.standard_normal((4, 4))
    smooth = return_map(_LinearStep(A), True)
    np.testing.assert_allclose(smooth.jacobian, A, atol=1e-9)
    assert smooth.spectral_radius == pytest.approx(max(abs(np.linalg.eigvals(A))), rel=1e-9)
    assert smooth.early == []
    grazing = return_map(_LinearStep(A, graze=1e-5), True)
    assert grazing.early and all(t == pytest.approx(0.4) for t in grazing.early)
    assert grazing.spectral_radius > 10.0  # 1e-2 / (2 h): the jump, not a slope
    assert grazing.to_dict()["early_touchdowns"] == grazing.early
