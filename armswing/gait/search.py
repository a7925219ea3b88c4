"""How hard a solve looks for the best gait: search presets, cross-mode seeds and
the distinct optima a search reached.

``solver.search`` picks a preset (:data:`PRESETS`):

- ``quick`` (the default): ``solver.starts`` generated starts (the nominal gait,
  gaits drawn space-filling over their features, perturbations of the nominal
  one), each screened, the ``solver.refine`` best distinct ones refined;
- ``thorough``: four times the starts, at least four refinements, and *cross-mode
  seeds*: the other two arm modes are solved (quick) at the same speed and their
  optima, mapped to this mode (:func:`convert_params`), are extra starts. A held
  optimum whose arms stay within ``θ_max`` of the trunk is feasible for swing, so
  with it the swing optimum is never dearer than the held one.

The modes' decision vectors map onto each other: held and swing share theirs;
bound → swing/held locks the arms to the trunk (angle and rate); swing/held →
bound drops the arm entries (the arms merge into the trunk); between a mode whose
record says ``arms_swapped`` (anti-normal) and one that does not, the two arms
exchange their entries (the mirrored gait, of the same criterion).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from armswing.gait.layout import DecisionLayout
from armswing.gait.modes import MODES, coordinates
from armswing.modes import arm_mode


@dataclass(frozen=True)
class SearchPreset:
    """What a ``solver.search`` preset does.

    Attributes
    ----------
    starts_factor : int
        Generated starts: this times ``solver.starts``.
    min_refine : int
        Refinements: at least this many (``solver.refine`` if larger).
    cross_mode : bool
        Solve the other arm modes first and start from their optima.
    """

    starts_factor: int
    min_refine: int
    cross_mode: bool


#: the presets of ``solver.search``
PRESETS: dict[str, SearchPreset] = {
    "quick": SearchPreset(starts_factor=1, min_refine=1, cross_mode=False),
    "thorough": SearchPreset(starts_factor=4, min_refine=4, cross_mode=True),
}

#: two optima of one search are the same when their criteria agree to this
#: (relative) and their step lengths to SAME_STEP (m)
SAME_CRITERION = 1e-4
SAME_STEP = 2e-3
#: status of a start whose screened optimum another start already refines
SAME_SCREENED = "not refined: same screened optimum as start"


def preset(solver_cfg) -> SearchPreset:
    """The preset of a ``solver`` section."""
    return PRESETS[solver_cfg.search]


def generated_starts(solver_cfg) -> int:
    """Number of generated starts of a ``solver`` section under its preset."""
    return int(solver_cfg.starts) * preset(solver_cfg).starts_factor


def refinements(solver_cfg) -> int:
    """Number of screened optima refined under the section's preset."""
    return max(int(solver_cfg.refine), preset(solver_cfg).min_refine)


def convert_params(params: Sequence[float], source_mode: str, target_mode: str) -> np.ndarray:
    """A decision vector of ``source_mode`` as a starting point of ``target_mode``.

    Held and swing share one layout; bound → 9 links locks both arms to the trunk
    (``q7 = q8 = q3`` at ``T⁻`` and mid-step, the same rates); 9 links → bound drops
    the arms; into or out of a mode with swapped arms, ``q7`` and ``q8`` exchange.
    """
    x = np.asarray(params, dtype=float)
    n_from, n_to = coordinates(source_mode), coordinates(target_mode)
    extra = max(x.size - (3 * n_from - 2), 0) // n_from  # path corrections per joint
    src, dst = DecisionLayout(n_from, extra), DecisionLayout(n_to, extra)
    if x.shape != (src.size,):
        raise ValueError(f"a {source_mode} decision vector has {src.size} entries, got {x.size}")
    if n_from == n_to:
        swap = arm_mode(source_mode).arms_swapped != arm_mode(target_mode).arms_swapped
        return _swap_arms(x, src) if n_to == 8 and swap else x.copy()
    p = src.unpack(x)
    out = np.empty(dst.size)
    q = dst.unpack(np.arange(dst.size))
    out[q.d], out[q.hip], out[q.trunk] = p.d, p.hip, p.trunk
    if n_to == 8:  # arms locked to the trunk
        out[q.arms] = [p.trunk, p.trunk]
        out[q.dq_minus] = [*p.dq_minus, p.dq_minus[2], p.dq_minus[2]]
        out[q.q_mid] = [*p.q_mid, p.q_mid[2], p.q_mid[2]]
    else:  # arms merged into the trunk
        out[q.dq_minus] = p.dq_minus[:6]
        out[q.q_mid] = p.q_mid[:6]
    a = src.extra_matrix(x)  # the corrections: the arms' follow the trunk's
    out[q.extra] = (np.vstack([a, a[2], a[2]]) if n_to == 8 else a[:6]).ravel()
    return out


def _swap_arms(x: np.ndarray, layout: DecisionLayout) -> np.ndarray:
    """``x`` with the two arms' entries exchanged (angles, rates, corrections)."""
    out = x.copy()
    idx = layout.unpack(np.arange(layout.size))
    pairs = [idx.arms, idx.dq_minus[6:], idx.q_mid[6:]]
    if layout.extra:
        pairs.append(idx.extra.reshape(8, layout.extra)[6:])
    for pair in pairs:
        out[pair[0]], out[pair[1]] = x[pair[1]], x[pair[0]]
    return out


def cross_mode_seeds(
    problem, V: float, log: Callable[[str], None] | None = None
) -> list[tuple[np.ndarray, str]]:
    """Optima of the other arm modes at speed ``V`` (quick search, same config
    otherwise), mapped to ``problem``'s mode, with origin ``"seed:<mode>"``.

    Modes whose search found no finite optimum give no seed.
    """
    from armswing.gait.problem import GaitProblem
    from armswing.gait.solve import solve

    cfg = problem.config
    seeds = []
    for mode in MODES:
        if mode == problem.mode:
            continue
        if log is not None:
            log(f"cross-mode seed: solving {mode} at {V:g} m/s (quick search)")
        solver = dataclasses.replace(cfg.solver, search="quick")
        other = GaitProblem(dataclasses.replace(cfg, mode=mode, solver=solver))
        result = solve(other, speed=V, cross_mode=False)
        if result.params and math.isfinite(result.criterion):
            seeds.append((convert_params(result.params, mode, problem.mode), f"seed:{mode}"))
    return seeds


def distinct_optima(outcomes: Sequence, step_lengths: dict[int, float]) -> list[dict]:
    """The distinct optima a search reached on the full grid, best first.

    Parameters
    ----------
    outcomes : sequence of StartOutcome
        Every start of the search.
    step_lengths : dict
        Start index -> step length (m) of its full-grid optimum.

    Returns
    -------
    list of dict
        ``criterion``, ``step_length``, ``success``, ``reason`` (why not a
        success, or None), ``starts`` (indices of the starts that reached it),
        ``origins``; successful optima before failed ones, each group by criterion.
    """
    reached = [
        o for o in outcomes
        if o.criterion is not None and math.isfinite(o.criterion) and o.index in step_lengths
    ]  # fmt: skip
    reached.sort(key=lambda o: (not o.success, o.criterion, o.index))
    groups: list[dict] = []
    for o in reached:
        d = float(step_lengths[o.index])
        for g in groups:
            scale = max(1.0, abs(g["criterion"]))
            same = (
                g["success"] == o.success
                and abs(g["criterion"] - o.criterion) <= SAME_CRITERION * scale
                and abs(g["step_length"] - d) <= SAME_STEP
            )
            if same:
                g["starts"].append(o.index)
                g["origins"].append(o.origin)
                break
        else:
            groups.append({
                "criterion": float(o.criterion), "step_length": d, "success": bool(o.success),
                "reason": o.reason, "starts": [o.index], "origins": [o.origin],
            })  # fmt: skip
    return groups


def best_share(optima: Sequence[dict], outcomes: Sequence) -> float | None:
    """Share of a search's starts that reached its best optimum (None: no success).

    A start screened out as "same screened optimum as start j" counts as having
    reached whatever ``j`` reached on the full grid.
    """
    if not optima or not optima[0]["success"] or not outcomes:
        return None
    best = set(optima[0]["starts"])
    reached = len(best)
    for o in outcomes:
        j = same_screened_as(o.status)
        if o.index not in best and j is not None and j in best:
            reached += 1
    return reached / len(outcomes)


def same_screened_as(status: str) -> int | None:
    """The start a screened-out start duplicates (from its status), or None."""
    prefix = SAME_SCREENED + " "
    if not status.startswith(prefix):
        return None
    tail = status[len(prefix) :]
    return int(tail) if tail.isdigit() else None
