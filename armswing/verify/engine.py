"""The gait replayed in MuJoCo, an engine this project did not write (``--engine mujoco``).

The exported MJCF (:mod:`armswing.export.mjcf`) walks on a floor with real,
soft contacts and Coulomb friction ``limits.friction``, under the feed-forward
torques of the optimized step plus a joint PD, step after step, the legs and
arms relabelled at each touchdown. Nothing of the project's model enters the
engine's dynamics; the controller only reads the reference (joint targets and
torques of :mod:`armswing.export.gait`) and the engine's own state.

The controller, on the actuated joints ``θ`` (MJCF coordinates), is

    τ = S Γ_ref(t) + M_c(θ) (kp (θ_ref(t) - θ) + kd (θ̇_ref(t) - θ̇))

with ``kp``, ``kd`` of ``verify`` (1/s², 1/s) and ``M_c`` the engine's inertia of
the joints with the stance foot held fixed: the gains mean what they mean in the
project's own simulation. ``t`` is the time since the step's touchdown, clamped at
``T``; torques saturate at ``limits.torque_max``.

The replay, its measurements and checks are in :class:`EngineReplay`; mujoco is
imported only when a replay runs (:func:`require_mujoco`).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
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
from armswing.model.biped import Biped
from armswing.verify.dense import dense_instants
from armswing.verify.reference import Reference
from armswing.verify.simulation import TOUCHDOWN_AFTER, TOUCHDOWN_BEFORE

EXTRA = "pip install 'armswing[engine]'"
#: touchdown may differ from the plan by this many contact time constants
TOUCHDOWN_TIMECONSTS = 4.0
#: share of the sole the stance ankle's torque may move the ZMP over
ANKLE_SOLE = 0.9
#: m, largest stance-foot slip over a step
SLIP_TOL = 0.005
#: rad, largest stance-foot rotation over a step
ROTATION_TOL = 0.02
#: contact forces below this fraction of the weight are left out of |Fx|/Fz and the CoP
LOADED = 0.1
#: the soft impact lasts this many contact time constants after a touchdown; the
#: friction ratio and the CoP are measured in single support, after it
IMPACT_TIMECONSTS = 5.0
#: frames per second recorded for a video
FPS = 30.0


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
        raise EngineUnavailableError(f"--engine mujoco needs the mujoco package: {EXTRA}") from None
    return mujoco


@dataclass
class EngineStep:
    """One replayed step (times since its start, s; lengths m; angles rad)."""

    index: int
    stance_leg: int
    touchdown: float | None
    slip: float
    rotation: float
    friction_ratio: float
    cop_margin: float
    cop_vs_plan: float
    tracking: float
    peak_torque: float
    graze: float
    double_support: float
    friction_time: float
    cop_time: float

    def to_dict(self, period: float) -> dict[str, Any]:
        """JSON-ready."""
        td = self.touchdown
        return {
            "step": self.index,
            "stance_leg": self.stance_leg,
            "touchdown": td,
            "touchdown_minus_T": None if td is None else td - period,
            "slip": self.slip,
            "rotation": self.rotation,
            "friction_ratio": self.friction_ratio,
            "cop_margin": self.cop_margin,
            "cop_minus_planned_zmp": self.cop_vs_plan,
            "tracking_error": self.tracking,
            "peak_torque": self.peak_torque,
            "swing_sole_lowest": self.graze,
            "double_support": self.double_support,
            "friction_ratio_time": self.friction_time,
            "cop_margin_time": self.cop_time,
        }


@dataclass
class EngineReplay:
    """What the MuJoCo replay found, with its checks."""

    requested: int
    period: float
    steps: list[EngineStep]
    fall: str | None
    friction: float
    tube: float
    timestep: float
    timeconst: float
    kp: float
    kd: float
    frames: list[np.ndarray] = field(default_factory=list, repr=False)
    model: Any = field(default=None, repr=False)
    gif: str | None = None

    @property
    def touchdown_tol(self) -> float:
        """s, allowed ``|touchdown - T|``."""
        return TOUCHDOWN_TIMECONSTS * self.timeconst

    @property
    def completed(self) -> int:
        """Steps that touched down without a fall."""
        return sum(1 for s in self.steps if s.touchdown is not None)

    def _worst(self, name: str) -> float:
        vals = [getattr(s, name) for s in self.steps]
        return max(vals, default=math.nan)

    def checks(self) -> list[tuple[str, bool]]:
        """Pass/fail checks by name (the friction ratio and the CoP are reported)."""
        tds = [s.touchdown for s in self.steps if s.touchdown is not None]
        return [
            ("engine:steps", self.fall is None and self.completed == self.requested),
            ("engine:touchdown", all(abs(t - self.period) <= self.touchdown_tol for t in tds)),
            ("engine:slip", bool(self._worst("slip") <= SLIP_TOL)),
            ("engine:rotation", bool(self._worst("rotation") <= ROTATION_TOL)),
            ("engine:tracking", bool(self._worst("tracking") <= self.tube)),
        ]

    @property
    def failures(self) -> list[str]:
        """Names of the failing checks."""
        return [name for name, ok in self.checks() if not ok]

    @property
    def passed(self) -> bool:
        """Every check passed."""
        return not self.failures

    def to_dict(self) -> dict[str, Any]:
        """The ``engine`` section of ``verify.json``."""
        from armswing.verify.report import _plain

        return _plain(
            {
                "engine": "mujoco",
                "passed": self.passed,
                "failures": self.failures,
                "requested_steps": self.requested,
                "completed_steps": self.completed,
                "fall": self.fall,
                "period": self.period,
                "friction": self.friction,
                "timestep": self.timestep,
                "contact_timeconst": self.timeconst,
                "kp": self.kp,
                "kd": self.kd,
                "tolerances": {
                    "touchdown": self.touchdown_tol,
                    "slip": SLIP_TOL,
                    "rotation": ROTATION_TOL,
                    "tracking": self.tube,
                },
                "worst": {
                    k: self._worst(k)
                    for k in ("slip", "rotation", "friction_ratio", "tracking", "peak_torque")
                }
                | {
                    "cop_margin": min((s.cop_margin for s in self.steps), default=math.nan),
                    "swing_sole_lowest": min((s.graze for s in self.steps), default=math.nan),
                },
                "gif": self.gif,
                "steps": [s.to_dict(self.period) for s in self.steps],
            }
        )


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
        The result's configuration: model, friction, torque limit, ``verify`` gains,
        steps and tube.
    biped : Biped
        The model, for the reference's coordinates only.
    feedback : bool
        False: feed-forward torques alone (``kp = kd = 0``).
    record : bool
        Keep ``qpos`` at :data:`FPS` frames per second (:attr:`EngineReplay.frames`).

    Raises
    ------
    EngineUnavailableError
        When mujoco is not installed.
    """
    eng = _Engine(config, timestep, timeconst, integrator)
    mj, m, d, n = eng.mj, eng.model, eng.data, eng.n
    v = config.verify
    steps = v.steps if steps is None else int(steps)
    kp, kd = (v.kp, v.kd) if feedback else (0.0, 0.0)
    T = samples.period
    search_from = _search_from(samples, biped)
    weight = eng.tree.total_mass * config.model.gravity
    heel, toe = config.model.foot.heel, config.model.foot.toe
    zmp_plan = np.array(
        biped.functions["zmp"].map(samples.t.size)(samples.q.T, samples.dq.T, samples.ddq.T)
    ).ravel()
    maps = {k: coordinate_map(n, k) for k in (1, 2)}
    foot = config.model.foot

    def ankle_window(R: np.ndarray) -> tuple[float, float]:
        """Stance-ankle torques Γ1 that keep the ZMP within ANKLE_SOLE of the sole."""
        base = -foot.com_x * foot.mass * config.model.gravity + foot.height * R[0]
        z = max(R[2], 0.0) * ANKLE_SOLE
        return base - foot.heel * z, base + foot.toe * z

    R_stance = np.array([0.0, 0.0, weight])

    qpos, qvel = mjcf_state(biped, samples.q[:1], samples.dq[:1], 1)
    d.qpos[:], d.qvel[:] = qpos[0], qvel[0]
    mj.mj_forward(m, d)
    out: list[EngineStep] = []
    frames: list[np.ndarray] = []
    next_frame = 0.0
    fall = None
    stance, t0 = 1, 0.0
    for k in range(1, steps + 1):
        P, S = maps[stance]
        Pinv = np.linalg.inv(P)
        swing = 3 - stance
        x_start, _, _ = eng.foot_pose(stance)
        slip = rot = ratio = track = peak = 0.0
        cop_margin, cop_plan = math.inf, 0.0
        touchdown = None
        m.geom_contype[eng.sole[stance]] = FOOT_BITS
        impact_end = IMPACT_TIMECONSTS * timeconst
        lifted, touched, graze = False, False, math.inf
        double, ratio_at, cop_at = math.nan, math.nan, math.nan
        flat = True
        while True:
            s = d.time - t0
            q_r, dq_r, tau_r = _interp(samples, s)
            X_r = np.concatenate([[0.0], q_r, [0.0, 0.0]])
            dX_r = np.concatenate([[0.0], dq_r, [0.0, 0.0]])
            th_r, dth_r = (P @ X_r)[3:], (P @ dX_r)[3:]
            tau = S @ tau_r
            if kp or kd:
                e = th_r - d.qpos[3:]
                de = dth_r - d.qvel[3:]
                pd = eng.gain_inertia(stance, flat) @ (kp * e + kd * de)
                if flat:  # gravity at the actual configuration, less at the planned one
                    pd = pd + eng.gravity(d.qpos, stance) - eng.gravity(P @ X_r, stance)
                tau = tau + pd
            tau = np.clip(tau, -config.limits.torque_max, config.limits.torque_max)
            if kp or kd:  # the stance ankle may not tip the foot (docs/model.md's ZMP)
                lo, hi = ankle_window(R_stance)
                j = 3 * (stance - 1) + 2  # MJCF ankle of the stance leg: -Γ1
                tau[j] = -min(max(-tau[j], lo), hi)
            d.ctrl[:] = tau
            peak = max(peak, float(np.max(np.abs(tau))))
            if record and d.time >= next_frame:
                frames.append(d.qpos.copy())
                next_frame += 1.0 / FPS
            mj.mj_step(m, d)
            s = d.time - t0
            # measurements after the step
            x, _, ang = eng.foot_pose(stance)
            slip, rot = max(slip, abs(x - x_start)), max(rot, abs(ang))
            q = (Pinv @ d.qpos)[1 : n + 1]
            err = q - _interp(samples, s)[0]
            track = max(track, float(np.max(np.abs(err))))
            forces, other = eng.contacts()
            flat = eng.flat(forces[stance], stance)
            loaded = forces[stance]
            F = sum((f for f, _ in loaded), np.zeros(3))
            R_stance = F
            if not lifted and not forces[swing]:
                double = s  # the trailing foot has left the ground
            touched = touched or (lifted and bool(forces[swing]))
            single = (lifted or not forces[swing]) and not touched and s >= impact_end
            if F[2] > LOADED * weight and single:
                if abs(F[0]) / F[2] > ratio:
                    ratio, ratio_at = abs(F[0]) / F[2], s
                cop = sum(f[2] * p[0] for f, p in loaded) / F[2] - x
                if min(cop + heel, toe - cop) < cop_margin:
                    cop_margin, cop_at = min(cop + heel, toe - cop), s
                i = min(round(s / T * (samples.t.size - 1)), samples.t.size - 1)
                if s <= T:
                    cop_plan = max(cop_plan, abs(cop - zmp_plan[i]), key=abs)
            hip_z = d.qpos[1]
            if other or hip_z < 0.5 * (config.model.tibia.length + config.model.femur.length):
                fall = f"step {k}: " + ("a link touched the ground" if other else "hip too low")
                break
            if s < search_from and (lifted or not forces[swing]):
                # mid-swing: the foot has left the ground and meets it again only in
                # its final descent (a graze in between is measured, not felt)
                lifted = True
                m.geom_contype[eng.sole[swing]] = 0
                graze = min(graze, eng.sole_height(swing))
            else:
                m.geom_contype[eng.sole[swing]] = FOOT_BITS
            if s >= search_from and eng.flat(forces[swing], swing):
                touchdown = s
                break
            if s > TOUCHDOWN_BEFORE * T:
                fall = f"step {k}: no touchdown by {TOUCHDOWN_BEFORE:g} T"
                break
        out.append(
            EngineStep(
                k,
                stance,
                touchdown,
                slip,
                rot,
                ratio,
                cop_margin,
                cop_plan,
                track,
                peak,
                graze,
                double,
                ratio_at,
                cop_at,
            )
        )
        if touchdown is None:
            break
        stance, t0 = swing, d.time
    rep = EngineReplay(
        steps, T, out, fall, config.limits.friction, v.tube, timestep, timeconst, kp, kd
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


def render(rep: EngineReplay) -> str:
    """The terminal section of the replay."""
    T = rep.period
    lines = [
        "",
        f"5. MuJoCo replay, {rep.requested} steps: the exported MJCF on a floor, soft "
        f"contacts (time constant {rep.timeconst * 1e3:g} ms, step {rep.timestep * 1e3:g} ms),",
        f"   friction μ = {rep.friction:g}; feed-forward + joint PD "
        f"(kp = {rep.kp:g} 1/s², kd = {rep.kd:g} 1/s, scaled by the stance inertia)",
        f"   {'step':>4} {'leg':>3}  {'touchdown':>9}  {'minus T':>8}  {'2-supp ms':>9}  "
        f"{'slip mm':>7}  {'rot mrad':>8}  {'|Fx|/Fz':>7}  {'CoP mm':>6}  {'vs ZMP mm':>9}  "
        f"{'track rad':>9}",
    ]
    for s in rep.steps:
        td = "none" if s.touchdown is None else f"{s.touchdown:.4f}"
        dt = "-" if s.touchdown is None else f"{s.touchdown - T:+.4f}"
        lines.append(
            f"   {s.index:>4} {s.stance_leg:>3}  {td:>9}  {dt:>8}  {_mm(s.double_support):>9}  "
            f"{s.slip * 1e3:>7.2f}  {s.rotation * 1e3:>8.2f}  {s.friction_ratio:>7.3f}  "
            f"{s.cop_margin * 1e3:>6.1f}  {s.cop_vs_plan * 1e3:>+9.1f}  {s.tracking:>9.2e}"
        )
    checks = dict(rep.checks())

    def mark(name: str) -> str:
        return "ok" if checks[name] else "FAIL"

    w = rep.to_dict()["worst"]
    fall = f" (fall: {rep.fall})" if rep.fall else ""
    lines += [
        f"   steps without a fall: {rep.completed} of {rep.requested}{fall} {mark('engine:steps')}",
        f"   touchdown within ±{rep.touchdown_tol * 1e3:g} ms of T = {T:.4f} s "
        f"{mark('engine:touchdown')}",
        f"   stance-foot slip {_mm(w['slip'])} mm (<= {SLIP_TOL * 1e3:g}) "
        f"{mark('engine:slip')}; rotation {_mm(w['rotation'])} mrad "
        f"(<= {ROTATION_TOL * 1e3:g}) {mark('engine:rotation')}",
        f"   swing sole's lowest point in mid-swing (its ground contact off) "
        f"{_mm(min((s.graze for s in rep.steps), default=math.nan))} mm",
        f"   tracking error {_num(w['tracking'])} rad (<= tube {rep.tube:g}) "
        f"{mark('engine:tracking')}",
        f"   reported (single support, stance foot loaded > {LOADED:g} of the weight): "
        f"peak |Fx|/Fz {_num(w['friction_ratio'])}{_at(rep, 'friction_ratio', max)} "
        f"against μ = {rep.friction:g};",
        f"   CoP at least {_mm(w['cop_margin'])} mm inside the sole{_at(rep, 'cop_margin', min)}",
        "   engine verdict: " + ("PASS" if rep.passed else "FAIL: " + ", ".join(rep.failures)),
    ]
    return "\n".join(lines)


def _at(rep: EngineReplay, name: str, pick) -> str:
    """Where the extreme of a per-step measurement is: `` (step k, t = … s)``."""
    steps = [s for s in rep.steps if math.isfinite(getattr(s, name))]
    if not steps:
        return ""
    s = pick(steps, key=lambda o: getattr(o, name))
    t = s.friction_time if name == "friction_ratio" else s.cop_time
    return f" (step {s.index}, t = {t:.4f} s)"


def _num(x: float | None) -> str:
    return "-" if x is None or not math.isfinite(x) else f"{x:.3g}"


def _mm(x: float | None) -> str:
    return "-" if x is None or not math.isfinite(x) else f"{x * 1e3:.3g}"
