"""The gait replayed in MuJoCo, an engine this project did not write.

The exported MJCF (:mod:`armswing.export.mjcf`) walks on a floor with real,
soft contacts and Coulomb friction ``limits.friction``, under the feed-forward
torques of the optimized step plus a joint PD, step after step, the legs and
arms relabelled at each touchdown. Nothing of the project's model enters the
engine's dynamics; the controller only reads the reference (joint targets and
torques of :mod:`armswing.export.gait`) and the engine's own state.

The controller, on the actuated joints ``θ`` (MJCF coordinates), is

    τ = S Γ_ref(t) + M_c(θ) (kp (θ_ref(t) - θ) + kd (θ̇_ref(t) - θ̇)) + G_c(θ) - G_c(θ_ref)

with ``kp``, ``kd`` (1/s², 1/s) of ``verify`` for the step's period
(:func:`~armswing.verify.simulation.feedback_gains`), ``M_c`` and ``G_c`` the engine's
inertia and gravity torques of the joints with the stance foot held (``M_c`` the
joints' own block while that foot is not flat): the gains mean what they mean in
the project's own simulation. ``t`` is the time since the step's touchdown, clamped
at ``T``; torques saturate at ``limits.torque_max`` and the stance ankle's keeps the
ZMP within :data:`ANKLE_SOLE` of the sole.

The replay, its measurements and checks are in :class:`EngineReplay`; mujoco is
imported only when a replay runs (:func:`require_mujoco`).
"""

from __future__ import annotations

import math
import os
from typing import Any

import numpy as np

from armswing.config import Config
from armswing.export.gait import StepSamples, coordinate_map, mjcf_state, step_samples
from armswing.export.mjcf import (
    CONTACT_TIMECONST,
    FOOT_BITS,
    INTEGRATOR,
    TIMESTEP,
    mjcf_text,
)
from armswing.export.tree import trunk_tree
from armswing.gait.results.reference import Reference
from armswing.model.biped import Biped
from armswing.verify.dense import dense_instants
from armswing.verify.engine_report import FPS, LOADED, EngineReplay, EngineStep, render
from armswing.verify.report import NO_FEEDBACK
from armswing.verify.simulation import (
    TOUCHDOWN_AFTER,
    TOUCHDOWN_BEFORE,
    feedback_gains,
    gains_rule,
)

EXTRA = "pip install 'armswing[engine]'"
#: share of the sole the stance ankle's torque may move the ZMP over
ANKLE_SOLE = 0.9
#: the soft impact lasts this many contact time constants after a touchdown; the
#: friction ratio and the CoP are measured in single support, after it
IMPACT_TIMECONSTS = 5.0


class EngineUnavailableError(RuntimeError):
    """The physics engine is not installed."""


def require_mujoco():
    """The ``mujoco`` module, or :class:`EngineUnavailableError` naming the extra.

    Without a display, offscreen rendering goes through EGL unless ``MUJOCO_GL`` says
    otherwise (it must be chosen before mujoco is imported).
    """
    if not os.environ.get("DISPLAY"):
        os.environ.setdefault("MUJOCO_GL", "egl")
    try:
        import mujoco
    except ImportError:
        raise EngineUnavailableError(
            f"the MuJoCo engine needs the mujoco package: {EXTRA}"
        ) from None
    return mujoco


class _Engine:
    """The MuJoCo model of a configuration, its joint indices and the controller."""

    def __init__(
        self, config: Config, timestep: float, timeconst: float, integrator: str = INTEGRATOR
    ) -> None:
        mj = require_mujoco()
        self.mj = mj
        self.tree = trunk_tree(config)
        self.model = mj.MjModel.from_xml_string(
            mjcf_text(self.tree, timestep, timeconst, integrator)
        )
        self.data = mj.MjData(self.model)
        self.n = config.n
        m = self.model
        self.floor = mj.mj_name2id(m, mj.mjtObj.mjOBJ_GEOM, "floor")
        self.sole = {k: mj.mj_name2id(m, mj.mjtObj.mjOBJ_GEOM, f"foot_{k}_sole") for k in (1, 2)}
        self.foot = {k: mj.mj_name2id(m, mj.mjtObj.mjOBJ_BODY, f"foot_{k}") for k in (1, 2)}
        self.feet_geoms = set(self.sole.values())
        self._M = np.zeros((m.nv, m.nv))
        self._jp = np.zeros((3, m.nv))
        self._jr = np.zeros((3, m.nv))
        self._f6 = np.zeros(6)
        self._g = np.zeros(m.nv)
        self.aux = mj.MjData(m)

    def foot_pose(self, k: int) -> tuple[float, float, float]:
        """World ``x``, ``z`` of foot ``k``'s ankle and the foot's angle (ccw)."""
        d, b = self.data, self.foot[k]
        R = d.xmat[b].reshape(3, 3)
        return float(d.xpos[b][0]), float(d.xpos[b][2]), float(math.atan2(-R[0, 2], R[0, 0]))

    def contacts(self) -> tuple[dict[int, list[tuple[np.ndarray, np.ndarray]]], bool]:
        """Per foot, (world force on the foot, world point) of each floor contact; and
        whether any other part touches the floor."""
        mj, m, d = self.mj, self.model, self.data
        out: dict[int, list[tuple[np.ndarray, np.ndarray]]] = {1: [], 2: []}
        other = False
        for i in range(d.ncon):
            c = d.contact[i]
            pair = {int(c.geom1), int(c.geom2)}
            if self.floor not in pair:
                continue
            g = (pair - {self.floor}).pop()
            if g not in self.feet_geoms:
                other = True
                continue
            mj.mj_contactForce(m, d, i, self._f6)
            f = c.frame.reshape(3, 3).T @ self._f6[:3]
            if f[2] < 0:
                f = -f
            k = 1 if g == self.sole[1] else 2
            out[k].append((f, np.array(c.pos)))
        return out, other

    def flat(self, contacts: list[tuple[np.ndarray, np.ndarray]], k: int) -> bool:
        """Foot ``k`` touches the ground at both its heel half and its toe half."""
        if not contacts:
            return False
        x, _, a = self.foot_pose(k)
        along = [(p[0] - x) * math.cos(a) for _, p in contacts]
        return min(along) < -self.tree.foot["heel"] / 2 and max(along) > self.tree.foot["toe"] / 2

    def sole_height(self, k: int) -> float:
        """m, height of the lowest point of foot ``k``'s sole (heel or toe)."""
        x, z, a = self.foot_pose(k)
        h = self.tree.foot["height"]
        return min(
            z + math.sin(a) * dx - math.cos(a) * h
            for dx in (-self.tree.foot["heel"], self.tree.foot["toe"])
        )

    def _null(self, data, stance: int) -> np.ndarray:
        """``N``: the velocities ``N θ̇`` of the joint rates ``θ̇`` with foot ``stance`` at rest."""
        self.mj.mj_jacBody(self.model, data, self._jp, self._jr, self.foot[stance])
        J = np.vstack([self._jp[0], self._jp[2], -self._jr[1]])  # foot x, z, angle
        return np.vstack([-np.linalg.solve(J[:, :3], J[:, 3:]), np.eye(self.model.nv - 3)])

    def gravity(self, qpos: np.ndarray, stance: int) -> np.ndarray:
        """Joint torques that hold configuration ``qpos`` against gravity, foot ``stance``
        at rest (the engine's own model)."""
        mj, d = self.mj, self.aux
        d.qpos[:], d.qvel[:] = qpos, 0.0
        mj.mj_kinematics(self.model, d)
        mj.mj_comPos(self.model, d)
        mj.mj_rne(self.model, d, 0, self._g)
        return self._null(d, stance).T @ self._g

    def gain_inertia(self, stance: int, flat: bool) -> np.ndarray:
        """The inertia that scales the PD gains: :meth:`stance_inertia` while the
        stance foot is flat on the ground, else that of the joints alone (trunk held)."""
        if flat:
            return self.stance_inertia(stance)
        self.mj.mj_fullM(self.model, self.data, self._M)
        return self._M[3:, 3:]

    def stance_inertia(self, stance: int) -> np.ndarray:
        """Inertia of the actuated joints with foot ``stance`` held fixed."""
        mj, m, d = self.mj, self.model, self.data
        mj.mj_fullM(m, d, self._M)
        N = self._null(d, stance)
        return N.T @ self._M @ N


def _search_from(samples: StepSamples, biped: Biped) -> float:
    """When a touchdown is looked for: the reference swing ankle's last height
    maximum before ``T`` (its final descent), not before ``TOUCHDOWN_AFTER T``."""
    T, t = samples.period, samples.t
    p = biped.params
    q = samples.q

    def u(th):
        return np.stack([-np.sin(th), np.cos(th)], axis=-1)

    hip = np.array([0, p.foot.height]) + p.tibia.length * u(q[:, 0]) + p.femur.length * u(q[:, 1])
    h = (hip - p.femur.length * u(q[:, 3]) - p.tibia.length * u(q[:, 4]))[:, 1]
    late = t >= TOUCHDOWN_AFTER * T
    hl, tl = h[late], t[late]
    peaks = np.flatnonzero((hl[1:-1] >= hl[:-2]) & (hl[1:-1] > hl[2:])) + 1
    return float(tl[peaks[-1]]) if peaks.size else TOUCHDOWN_AFTER * T


def _interp(samples: StepSamples, s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Reference ``q``, ``q̇``, ``Γ`` at time ``s`` since the step start (linear, clamped)."""
    t = samples.t
    s = min(max(s, 0.0), t[-1])
    i = min(int(np.searchsorted(t, s, side="right")) - 1, t.size - 2)
    w = (s - t[i]) / (t[i + 1] - t[i])
    return tuple((1 - w) * a[i] + w * a[i + 1] for a in (samples.q, samples.dq, samples.tau))


class _Controller:
    """Feed-forward torques plus the joint PD, saturated, the stance ankle kept from
    tipping the foot (module docstring)."""

    def __init__(self, eng: _Engine, samples: StepSamples, config: Config, feedback: bool):
        v, foot = config.verify, config.model.foot
        self.eng, self.samples = eng, samples
        self.kp, self.kd = feedback_gains(v, samples.period) if feedback else (0.0, 0.0)
        self.gains = gains_rule(v, samples.period) if feedback else NO_FEEDBACK
        self.tmax = config.limits.torque_max
        self.foot, self.gravity = foot, config.model.gravity

    def ankle_window(self, R: np.ndarray) -> tuple[float, float]:
        """Stance-ankle torques ``Γ1`` that keep the ZMP (docs/model.md) within
        :data:`ANKLE_SOLE` of the sole under the ground force ``R`` (world x, y, z)."""
        f = self.foot
        base = -f.com_x * f.mass * self.gravity + f.height * R[0]
        z = max(R[2], 0.0) * ANKLE_SOLE
        return base - f.heel * z, base + f.toe * z

    def torque(self, s: float, stance: int, maps: tuple, flat: bool, R: np.ndarray) -> np.ndarray:
        """MJCF joint torques at ``s`` s into a step on leg ``stance``."""
        eng, (P, S) = self.eng, maps
        d = eng.data
        q_r, dq_r, tau_r = _interp(self.samples, s)
        X_r = np.concatenate([[0.0], q_r, [0.0, 0.0]])
        dX_r = np.concatenate([[0.0], dq_r, [0.0, 0.0]])
        tau = S @ tau_r
        if not (self.kp or self.kd):
            return np.clip(tau, -self.tmax, self.tmax)
        e = (P @ X_r)[3:] - d.qpos[3:]
        de = (P @ dX_r)[3:] - d.qvel[3:]
        tau = tau + eng.gain_inertia(stance, flat) @ (self.kp * e + self.kd * de)
        if flat:  # gravity at the actual configuration, less at the planned one
            tau = tau + eng.gravity(d.qpos, stance) - eng.gravity(P @ X_r, stance)
        tau = np.clip(tau, -self.tmax, self.tmax)
        lo, hi = self.ankle_window(R)
        j = 3 * (stance - 1) + 2  # the stance leg's MJCF ankle, whose torque is -Γ1
        tau[j] = -min(max(-tau[j], lo), hi)
        return tau


class _StepMeter:
    """The measurements of one replayed step, updated after every engine step."""

    def __init__(self, eng: _Engine, k: int, stance: int, ctx: dict) -> None:
        self.eng, self.k, self.stance, self.swing = eng, k, stance, 3 - stance
        self.ctx = ctx
        self.x_start = eng.foot_pose(stance)[0]
        self.slip = self.rot = self.ratio = self.track = self.peak = 0.0
        self.cop_margin, self.cop_plan, self.graze = math.inf, 0.0, math.inf
        self.double = self.ratio_at = self.cop_at = math.nan
        self.lifted = self.touched = False

    def update(self, s: float, q_err: np.ndarray, forces: dict, tau: np.ndarray) -> None:
        """Slip, rotation, tracking, and in single support the friction ratio and CoP."""
        eng, c = self.eng, self.ctx
        x, _, ang = eng.foot_pose(self.stance)
        self.slip, self.rot = max(self.slip, abs(x - self.x_start)), max(self.rot, abs(ang))
        self.track = max(self.track, float(np.max(np.abs(q_err))))
        self.peak = max(self.peak, float(np.max(np.abs(tau))))
        swing_down = bool(forces[self.swing])
        if not self.lifted and not swing_down:
            self.double = s  # the trailing foot has left the ground
        self.touched = self.touched or (self.lifted and swing_down)
        loaded = forces[self.stance]
        F = sum((f for f, _ in loaded), np.zeros(3))
        single = (self.lifted or not swing_down) and not self.touched and s >= c["impact_end"]
        if F[2] > LOADED * c["weight"] and single:
            if abs(F[0]) / F[2] > self.ratio:
                self.ratio, self.ratio_at = abs(F[0]) / F[2], s
            cop = sum(f[2] * p[0] for f, p in loaded) / F[2] - x
            margin = min(cop + c["heel"], c["toe"] - cop)
            if margin < self.cop_margin:
                self.cop_margin, self.cop_at = margin, s
            if s <= c["T"]:
                zmp = c["zmp"]
                i = min(round(s / c["T"] * (zmp.size - 1)), zmp.size - 1)
                self.cop_plan = max(self.cop_plan, abs(cop - zmp[i]))

    def in_swing(self, s: float, forces: dict, search_from: float) -> bool:
        """Whether the swing foot is in mid-swing (left the ground, not yet descending)."""
        if s < search_from and (self.lifted or not forces[self.swing]):
            self.lifted = True
            self.graze = min(self.graze, self.eng.sole_height(self.swing))
            return True
        return False

    def result(self, touchdown: float | None) -> EngineStep:
        """The step's record."""
        return EngineStep(
            self.k,
            self.stance,
            touchdown,
            self.slip,
            self.rot,
            self.ratio,
            self.cop_margin,
            self.cop_plan,
            self.track,
            self.peak,
            self.graze,
            self.double,
            self.ratio_at,
            self.cop_at,
        )


def replay(
    samples: StepSamples,
    config: Config,
    biped: Biped,
    steps: int | None = None,
    feedback: bool = True,
    record: bool = False,
    timestep: float = TIMESTEP,
    timeconst: float = CONTACT_TIMECONST,
    integrator: str = INTEGRATOR,
) -> EngineReplay:
    """Replay ``steps`` steps of the sampled gait in MuJoCo.

    Parameters
    ----------
    samples : StepSamples
        The optimized step (:func:`~armswing.export.gait.step_samples`); a test may
        corrupt its torques.
    config : Config
        The result's configuration: model, friction, torque limit, ``verify`` gains
        (:func:`~armswing.verify.simulation.feedback_gains`), steps and tube.
    biped : Biped
        The model, for the reference's coordinates only.
    feedback : bool
        False: feed-forward torques alone (``kp = kd = 0``).
    record : bool
        Keep ``qpos`` at :data:`~armswing.verify.engine_report.FPS` frames per second
        (:attr:`EngineReplay.frames`).
    timestep, timeconst, integrator
        MuJoCo's step (s), the contact's time constant (s) and the integrator.

    Raises
    ------
    EngineUnavailableError
        When mujoco is not installed.
    """
    eng = _Engine(config, timestep, timeconst, integrator)
    mj, m, d, n = eng.mj, eng.model, eng.data, eng.n
    v = config.verify
    steps = v.steps if steps is None else int(steps)
    T = samples.period
    ctrl = _Controller(eng, samples, config, feedback)
    search_from = _search_from(samples, biped)
    count = samples.t.size
    zmp = biped.functions["zmp"].map(count)(samples.q.T, samples.dq.T, samples.ddq.T)
    weight = eng.tree.total_mass * config.model.gravity
    ctx = {
        "weight": weight,
        "heel": config.model.foot.heel,
        "toe": config.model.foot.toe,
        "T": T,
        "zmp": np.array(zmp).ravel(),
        "impact_end": IMPACT_TIMECONSTS * timeconst,
    }
    low_hip = 0.5 * (config.model.tibia.length + config.model.femur.length)
    maps = {k: coordinate_map(n, k) for k in (1, 2)}
    qpos, qvel = mjcf_state(biped, samples.q[:1], samples.dq[:1], 1)
    d.qpos[:], d.qvel[:] = qpos[0], qvel[0]
    mj.mj_forward(m, d)
    out: list[EngineStep] = []
    frames: list[np.ndarray] = []
    next_frame, fall = 0.0, None
    stance, t0 = 1, 0.0
    flat, R = True, np.array([0.0, 0.0, weight])  # the stance foot: flat, its ground force
    for k in range(1, steps + 1):
        P_inv = np.linalg.inv(maps[stance][0])
        meter = _StepMeter(eng, k, stance, ctx)
        m.geom_contype[eng.sole[stance]] = FOOT_BITS
        touchdown = None
        while True:
            tau = ctrl.torque(d.time - t0, stance, maps[stance], flat, R)
            d.ctrl[:] = tau
            if record and d.time >= next_frame:
                frames.append(d.qpos.copy())
                next_frame += 1.0 / FPS
            mj.mj_step(m, d)
            s = d.time - t0
            forces, other = eng.contacts()
            flat = eng.flat(forces[stance], stance)
            R = sum((f for f, _ in forces[stance]), np.zeros(3))
            q_err = (P_inv @ d.qpos)[1 : n + 1] - _interp(samples, s)[0]
            meter.update(s, q_err, forces, tau)
            if other or d.qpos[1] < low_hip:
                fall = f"step {k}: " + ("a link touched the ground" if other else "hip too low")
                break
            # mid-swing the foot meets the ground again only in its final descent: a
            # graze in between is measured (its lowest point), not felt
            mid = meter.in_swing(s, forces, search_from)
            m.geom_contype[eng.sole[3 - stance]] = 0 if mid else FOOT_BITS
            if s >= search_from and eng.flat(forces[3 - stance], 3 - stance):
                touchdown = s
                R = sum((f for f, _ in forces[3 - stance]), np.zeros(3))
                break
            if s > TOUCHDOWN_BEFORE * T:
                fall = f"step {k}: no touchdown by {TOUCHDOWN_BEFORE:g} T"
                break
        out.append(meter.result(touchdown))
        if touchdown is None:
            break
        stance, t0 = 3 - stance, d.time
    rep = EngineReplay(
        steps,
        T,
        out,
        fall,
        config.limits.friction,
        v.tube,
        timestep,
        timeconst,
        ctrl.kp,
        ctrl.kd,
        config.solver.feasibility_tol,
        gains=ctrl.gains,
    )
    rep.frames, rep.model = frames, m
    return rep


def replay_reference(ref: Reference, config: Config, biped: Biped, **kwargs: Any) -> EngineReplay:
    """:func:`replay` of the reference step sampled on the dense grid."""
    return replay(step_samples(ref, biped, dense_instants(config)), config, biped, **kwargs)


def engine_check(
    report, steps: int | None = None, gif: str | None = None, progress=None
) -> tuple[EngineReplay, str]:
    """The MuJoCo replay of a verified gait and its terminal section.

    Parameters
    ----------
    report : VerifyReport
        From :func:`armswing.verify.verify` (its reference and configuration).
    steps : int, optional
        Steps to replay; ``verify.steps`` by default.
    gif : str, optional
        Where to write a GIF of the replay; where no OpenGL context can be made the
        section says so in one line and the replay stands without it.
    """
    say = progress or (lambda _msg: None)
    config = report.config
    biped = Biped(config.n, config.model)
    say(f"MuJoCo replay, {steps or config.verify.steps} steps")
    rep = replay_reference(report.reference, config, biped, steps=steps, record=bool(gif))
    text = render(rep)
    if gif:
        from armswing.verify.engine_video import NoRenderingError, write_gif

        say("rendering the replay")
        try:
            rep.gif = str(write_gif(rep.model, rep.frames, gif))
            text += f"\n   replay written to {rep.gif}"
        except NoRenderingError as exc:
            text += f"\n   no GIF: {exc}"
        except OSError as exc:
            text += f"\n   no GIF: cannot write {gif}: {exc.strerror or exc}"
    return rep, text
