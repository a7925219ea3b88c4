"""The exported robot in the ecosystem's tools: URDF in Pinocchio, MJCF in MuJoCo.

Pinocchio is an oracle of the project's dynamics: its RNEA and CRBA on the exported
URDF (the fixed-base chain from the stance foot) equal ``Biped.inverse_dynamics``
and ``Biped.mass_matrix`` once the absolute angles are mapped to relative ones
(``q_rel = Bᵀ q``; the mass matrices relate by ``A = B M_pin Bᵀ``). MuJoCo's mass
matrix and energies of the exported MJCF equal the project's floating-base model.
The replay test walks a gait (one start, solved once with the sx build) in
MuJoCo, and a gait with corrupted torques must fail.
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import sys
from pathlib import Path

import numpy as np
import pytest

from armswing.cli.export import main as export_main
from armswing.config import config_from_dict
from armswing.export import mjcf_text, stance_tree, trunk_tree, urdf_text
from armswing.export.gait import (
    coordinate_map,
    gait_table,
    joint_names,
    step_samples,
)
from armswing.model.biped import Biped

if not os.environ.get("DISPLAY"):  # offscreen rendering, chosen before mujoco is imported
    os.environ.setdefault("MUJOCO_GL", "egl")
pin = pytest.importorskip("pinocchio", reason="pin (Pinocchio) not installed: pip install pin")
mujoco = pytest.importorskip("mujoco", reason="mujoco not installed: pip install mujoco")

#: agreement of two computations of the same dynamics (N·m, kg·m²)
ORACLE_TOL = 1e-9
MODES = {8: "swing", 6: "bound"}


def _config(n: int, **extra):
    return config_from_dict({"mode": MODES[n], "speed": 0.8, **extra})


@pytest.fixture(scope="module")
def bipeds() -> dict[int, Biped]:
    return {n: Biped(n) for n in (8, 6)}


def _pin_model(n: int):
    model = pin.buildModelFromXML(urdf_text(stance_tree(_config(n))))
    index = {j.name: j.index - 1 for j in stance_tree(_config(n)).joints}
    # Pinocchio orders joints depth-first; map them by name to docs/model.md's joints
    order = [index[model.names[i]] for i in range(1, model.njoints)]
    return model, model.createData(), order


# ----------------------------------------------------------------------------- URDF


@pytest.mark.parametrize("n", [8, 6])
def test_urdf_loads_in_pinocchio_with_the_model_masses(n, bipeds):
    model, data, order = _pin_model(n)
    assert model.nq == model.nv == n
    assert sorted(order) == list(range(n))
    # the fixed root (stance foot) is merged into the universe body
    total = sum(model.inertias[i].mass for i in range(model.njoints))
    assert total == pytest.approx(bipeds[n].total_mass, abs=1e-12)
    # the joints sit where docs/model.md's formulas put them, for a random configuration
    q = np.random.default_rng(1).uniform(-1.0, 1.0, n)
    pin.framesForwardKinematics(model, data, (bipeds[n].B.T @ q)[order])
    points = bipeds[n].positions(q)
    for body, point in (("tibia_1", "A1"), ("femur_1", "K1"), ("trunk", "H"),
                        ("tibia_2", "K2"), ("foot_2", "A2")):  # fmt: skip
        where = data.oMf[model.getFrameId(body)].translation
        assert where[[0, 2]] == pytest.approx(points[point], abs=1e-12), body


@pytest.mark.parametrize("n", [8, 6])
def test_pinocchio_oracle_rnea_and_crba(n, bipeds):
    model, data, order = _pin_model(n)
    b = bipeds[n]
    B = b.B
    rng = np.random.default_rng(15)
    for _ in range(20):
        q, dq, ddq = rng.uniform(-1.0, 1.0, (3, n))
        rel = [B.T @ v for v in (q, dq, ddq)]  # relative joint angles, rates, accelerations
        tau = pin.rnea(model, data, *(r[order] for r in rel))
        gamma = np.empty(n)
        gamma[order] = tau
        np.testing.assert_allclose(gamma, b.inverse_dynamics(q, dq, ddq), rtol=0, atol=ORACLE_TOL)
        M = pin.crba(model, data, rel[0][order])
        M = np.triu(M) + np.triu(M, 1).T
        M_rel = np.empty_like(M)
        M_rel[np.ix_(order, order)] = M
        np.testing.assert_allclose(B @ M_rel @ B.T, b.mass_matrix(q), rtol=0, atol=ORACLE_TOL)


def test_urdf_joint_limits_are_the_anatomical_ranges():
    cfg = _config(8)
    joints = {j.name: j for j in stance_tree(cfg).joints}
    lim = cfg.limits
    # knee_1 = femur - tibia (stance knee flexion); knee_2 = tibia - femur (its negative)
    assert (joints["knee_1"].lower, joints["knee_1"].upper) == lim.knee_range
    assert (joints["knee_2"].lower, joints["knee_2"].upper) == (-2.2, -0.0)
    assert (joints["hip_2"].lower, joints["hip_2"].upper) == lim.hip_range
    assert joints["shoulder_1"].upper == pytest.approx(cfg.arms.theta_max)


# ----------------------------------------------------------------------------- MJCF


@pytest.mark.parametrize("n", [8, 6])
def test_mjcf_matches_the_floating_base_model(n, bipeds):
    """MuJoCo's mass matrix and energies in the MJCF's coordinates ``P X`` are the
    project's extended model ``A_e(X)`` (docs/model.md, impact), for either stance leg."""
    b = bipeds[n]
    m = mujoco.MjModel.from_xml_string(mjcf_text(trunk_tree(_config(n))))
    d = mujoco.MjData(m)
    assert m.nq == m.nv == n + 3 and m.nu == n
    assert sum(m.body_mass) == pytest.approx(b.total_mass, abs=1e-12)
    rng = np.random.default_rng(6)
    for stance in (1, 2):
        P, S = coordinate_map(n, stance)
        for _ in range(5):
            X, dX = rng.uniform(-1.0, 1.0, (2, n + 3))
            X[-1] += 1.0
            d.qpos[:], d.qvel[:] = P @ X, P @ dX
            mujoco.mj_forward(m, d)
            mujoco.mj_energyPos(m, d)
            mujoco.mj_energyVel(m, d)
            M = np.zeros((m.nv, m.nv))
            mujoco.mj_fullM(m, d, M)
            np.testing.assert_allclose(
                P.T @ M @ P, b.extended_mass_matrix(X), rtol=0, atol=ORACLE_TOL
            )
            T, V = b.extended_energy(X, dX)
            assert d.energy == pytest.approx([V, T], abs=ORACLE_TOL)
            # the actuators' power is the joints' power: (S Γ) · θ̇ = Γ · (relative rates)
            gamma = rng.normal(size=n)
            rates = b.B.T @ dX[1 : n + 1] - np.eye(n)[0] * dX[0]
            assert (S @ gamma) @ (P @ dX)[3:] == pytest.approx(gamma @ rates, abs=1e-12)


# ------------------------------------------------------------------- gait and replay


@pytest.fixture(scope="module")
def swing_gait(tmp_path_factory) -> Path:
    """A swing gait, solved once: one start on the default 51 instants (on 21 the
    gait lands too far from flat for the replay to track it within the tube)."""
    from armswing.gait.nlp.problem import GaitProblem
    from armswing.gait.search.solve import solve

    cfg = _config(8, solver={"starts": 1, "build": "sx"})
    result = solve(GaitProblem(cfg))
    assert result.success, result.message
    return result.write(tmp_path_factory.mktemp("gait") / "swing")


@pytest.fixture(scope="module")
def swing_samples(swing_gait):
    from armswing.gait.results.reference import reference_from_result, result_config
    from armswing.gait.results.result_file import load_result

    result = load_result(swing_gait)
    cfg = result_config(result)
    biped = Biped(cfg.n, cfg.model)
    ref = reference_from_result(result, biped)
    return cfg, biped, step_samples(ref, biped, 401)


def test_gait_table_is_continuous_through_the_relabelling(swing_samples):
    """The impact changes no configuration: in the MJCF's physical joints the angles
    and the hip at the end of a step are those at the start of the next one."""
    cfg, biped, smp = swing_samples
    table = gait_table(smp, biped, 3)
    cols = {c: i for i, c in enumerate(table.columns)}
    rows = table.rows
    assert rows.shape == (3 * smp.t.size, len(table.columns))
    assert list(np.unique(rows[:, cols["stance_leg"]])) == [1.0, 2.0]
    m = smp.t.size
    angles = [cols[name] for name in ("root_x", "root_z", "root_pitch", *joint_names(8))]
    for k in range(2):
        end, start = rows[(k + 1) * m - 1], rows[(k + 1) * m]
        assert start[cols["stance_leg"]] != end[cols["stance_leg"]]
        np.testing.assert_allclose(start[angles], end[angles], atol=1e-9)
    # the torques are the step's inverse dynamics, relabelled (S Γ)
    _, S = coordinate_map(8, 2)
    torque = [cols[f"{name}_torque"] for name in joint_names(8)]
    np.testing.assert_allclose(rows[m + 7, torque], S @ smp.tau[7], atol=1e-12)


def test_export_cli_writes_the_three_formats(swing_gait, tmp_path, capsys):
    for fmt in ("urdf", "mjcf", "csv"):
        target = tmp_path / f"robot.{fmt}"
        assert export_main([str(swing_gait), "--format", fmt, "--out", str(target)]) == 0
        assert capsys.readouterr().out.strip() == str(target)
    pin.buildModelFromXML((tmp_path / "robot.urdf").read_text("utf-8"))
    mujoco.MjModel.from_xml_string((tmp_path / "robot.mjcf").read_text("utf-8"))
    header = (tmp_path / "robot.csv").read_text("utf-8").splitlines()[0].split(",")
    assert header[:7] == ["step", "stance_leg", "t", "t_step", "root_x", "root_z", "root_pitch"]


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--format", "urdf", "--steps", "2"], "--steps applies to --format csv only"),
        (["--format", "sdf"], "invalid choice"),
        (["--format", "csv", "--steps", "1000000000"], "expected at most 10000 steps"),
    ],
)
def test_export_cli_bad_input_is_one_line(swing_gait, capsys, args, message):
    with pytest.raises(SystemExit) as stop:
        code = export_main([str(swing_gait), *args])
        raise SystemExit(code)
    assert stop.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0] and err[0].startswith("armswing-export: error:")


def test_export_cli_replaces_an_existing_file_only_with_force(swing_gait, tmp_path, capsys):
    target = tmp_path / "mine.txt"
    target.write_text("keep me")
    assert export_main([str(swing_gait), "--format", "urdf", "--out", str(target)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "exists; --force replaces it" in err
    assert target.read_text() == "keep me"
    assert export_main([str(swing_gait), "--format", "urdf", "--out", str(target), "--force"]) == 0
    assert target.read_text().startswith("<")


def test_export_cli_missing_folder(tmp_path, capsys):
    assert export_main([str(tmp_path / "nope"), "--format", "mjcf"]) == 2
    assert "no such result folder" in capsys.readouterr().err


def test_mujoco_replay_walks_and_reports(swing_gait, tmp_path):
    from armswing.cli.verify import main

    target = tmp_path / "verify.json"
    buf = io.StringIO()
    gif = tmp_path / "replay.gif"
    argv = [str(swing_gait), "--no-simulation", "--engine", "mujoco", "--steps", "3"]
    with contextlib.redirect_stdout(buf):
        code = main([*argv, "--json", str(target), "--gif", str(gif)])
    doc = json.loads(target.read_text("utf-8"))
    engine = doc["engine"]
    assert code == 0, buf.getvalue()
    assert engine["passed"] and doc["passed"]
    assert engine["completed_steps"] == 3 and engine["fall"] is None
    T = doc["period"]
    for step in engine["steps"]:
        assert abs(step["touchdown"] - T) <= engine["tolerances"]["touchdown"]
        assert step["slip"] <= engine["tolerances"]["slip"]
        assert step["tracking_error"] <= engine["tolerances"]["tracking"]
        assert step["friction_ratio"] <= engine["friction"] + 1e-6  # MuJoCo's cone
    assert [s["stance_leg"] for s in engine["steps"]] == [1, 2, 1]
    assert engine["kp"] == pytest.approx((10 / T) ** 2) and engine["kd"] == pytest.approx(20 / T)
    assert engine["gains"].startswith("scaled to T by the step rule")  # part 2's gains
    assert "5. MuJoCo replay" in buf.getvalue()
    if engine["gif"] is None:  # no OpenGL on this machine: one line says so
        assert "no GIF: no OpenGL for offscreen rendering" in buf.getvalue()
    else:
        from PIL import Image

        with Image.open(gif) as im:
            assert im.n_frames >= 30  # 3 steps of 0.46 s at 30 frames per second


def test_corrupted_torques_fail(swing_samples):
    """The same PD that walks the gait (test above) cannot make up for wrong
    feed-forward torques: halved, or with noise of 5 N·m, the replay fails."""
    from dataclasses import replace

    from armswing.verify.engine import replay

    cfg, biped, smp = swing_samples
    halved = replay(replace(smp, tau=0.5 * smp.tau), cfg, biped, steps=2)
    assert not halved.passed and "engine:tracking" in halved.failures
    rng = np.random.default_rng(0)
    noisy = replace(smp, tau=smp.tau + rng.normal(0.0, 5.0, smp.tau.shape))
    rep = replay(noisy, cfg, biped, steps=2)
    assert not rep.passed and "engine:tracking" in rep.failures


def test_engine_missing_is_one_line_naming_the_extra(swing_gait, monkeypatch, capsys):
    from armswing.cli.verify import main

    monkeypatch.setitem(sys.modules, "mujoco", None)  # import mujoco raises ImportError
    assert main([str(swing_gait), "--engine", "mujoco"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert "pip install 'armswing[engine]'" in err[0]


def test_gif_needs_the_engine(swing_gait, capsys):
    from armswing.cli.verify import main

    assert main([str(swing_gait), "--gif", "x.gif"]) == 2
    assert "--gif needs --engine mujoco" in capsys.readouterr().err
    assert not Path("x.gif").exists()


def test_gif_without_opengl_is_one_clear_message(monkeypatch, tmp_path):
    from armswing.verify import engine_video

    def no_gl(*args, **kwargs):
        raise RuntimeError("cannot create an OpenGL context")

    m = mujoco.MjModel.from_xml_string(mjcf_text(trunk_tree(_config(6))))
    monkeypatch.setattr(mujoco, "Renderer", no_gl)
    with pytest.raises(engine_video.NoRenderingError, match="no OpenGL for offscreen rendering"):
        engine_video.write_gif(m, [np.zeros(m.nq)], tmp_path / "x.gif")
    assert not (tmp_path / "x.gif").exists()
