"""What the MuJoCo replay found: per-step measurements, the checks and the report section.

The tolerances follow from the soft contact (docs/verification.md, part 5): the
engine's touchdown is the paper's to a few contact time constants, and the
engine's state after a touchdown is not the impact map's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from armswing.verify.report import Checked

#: touchdown may differ from the plan by this many contact time constants
TOUCHDOWN_TIMECONSTS = 4.0
#: m, largest stance-foot slip over a step
SLIP_TOL = 0.005
#: rad, largest stance-foot rotation over a step
ROTATION_TOL = 0.02
#: contact forces below this fraction of the weight are left out of |Fx|/Fz and the CoP
LOADED = 0.1


#: frames per second recorded for a video
FPS = 30.0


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
class EngineReplay(Checked):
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
    clearance_tol: float = 1e-3
    gains: str = ""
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
            ("engine:clearance", bool(self.lowest_sole >= -self.clearance_tol)),
        ]

    @property
    def lowest_sole(self) -> float:
        """m, the lowest the swing sole went in mid-swing, its ground contact off."""
        return min((s.graze for s in self.steps), default=math.nan)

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
                "gains": self.gains,
                "tolerances": {
                    "touchdown": self.touchdown_tol,
                    "slip": SLIP_TOL,
                    "rotation": ROTATION_TOL,
                    "tracking": self.tube,
                    "clearance": self.clearance_tol,
                },
                "worst": {
                    k: self._worst(k)
                    for k in ("slip", "rotation", "friction_ratio", "tracking", "peak_torque")
                }
                | {
                    "cop_margin": min((s.cop_margin for s in self.steps), default=math.nan),
                    "swing_sole_lowest": self.lowest_sole,
                },
                "gif": self.gif,
                "steps": [s.to_dict(self.period) for s in self.steps],
            }
        )


def render(rep: EngineReplay) -> str:
    """The terminal section of the replay."""
    T = rep.period
    lines = [
        "",
        f"5. MuJoCo replay, {rep.requested} steps: the exported MJCF on a floor, soft "
        f"contacts (time constant {rep.timeconst * 1e3:g} ms, step {rep.timestep * 1e3:g} ms),",
        f"   friction μ = {rep.friction:g}; feed-forward + joint PD "
        f"(kp = {rep.kp:.4g} 1/s², kd = {rep.kd:.4g} 1/s, scaled by the stance inertia),",
        f"   gains {rep.gains}",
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
            f"{s.cop_margin * 1e3:>6.1f}  {s.cop_vs_plan * 1e3:>9.1f}  {s.tracking:>9.2e}"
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
        f"{_mm(rep.lowest_sole)} mm (>= -{rep.clearance_tol * 1e3:g}) {mark('engine:clearance')}",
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
