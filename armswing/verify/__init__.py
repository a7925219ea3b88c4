"""Independent verification of an optimized gait (``armswing-verify``).

Everything here is recomputed from the result's decision vector and boundary
values with numeric model calls; nothing is read back from the NLP's own
constraint vector. Four parts:

1. **Dense re-check** (:func:`dense_check`): every path constraint on a grid
   ``verify.dense_factor`` times denser than the optimized one, the impact
   constraints, the mode rules, cyclicity (:func:`cyclicity_check`), the
   consistency of the stored record (:func:`record_check`) and the criterion by
   adaptive quadrature (:func:`criterion_check`).
2. **Hybrid simulation** (:class:`HybridSimulator`): forward dynamics from the
   optimized initial state under feed-forward plus computed-torque feedback, a
   touchdown event, the impact map and the relabelling, step after step; the
   gains scaled to the step's duration unless fixed (:func:`feedback_gains`).
3. **Feed-forward alone**: the same without feedback, until the state leaves the
   tube around the orbit (reported, never pass/fail).
4. **Linearized return map** (:func:`return_map`): the Jacobian of the step map
   at the fixed point by central differences, with and without feedback.

Distances to the orbit use the *scaled state norm* (:func:`state_distance`):
``max(‖q - q_ref‖∞, T ‖q̇ - q̇_ref‖∞)`` in rad, a rate error counting for the
angle it would make over one period ``T``.

Modules
-------
``reference``
    The step rebuilt from the result (:func:`reference_from_result`).
``dense``
    Constraint margins: the dense re-check (:func:`dense_check`).
``consistency``
    Cyclicity, the stored record and the criterion.
``simulation``
    :class:`HybridSimulator`, its gains (:func:`feedback_gains`) and
    :func:`state_distance`.
``poincare``
    The linearized return map (:func:`return_map`).
``report``
    The check records and :class:`VerifyReport`.

This package holds :func:`verify`, which runs them all.
"""

from __future__ import annotations

import time
from collections.abc import Callable

from armswing.gait.results.reference import (
    Reference,
    VerifyInputError,
    reference_from_result,
    result_config,
)
from armswing.gait.results.result import GaitResult
from armswing.model.biped import Biped
from armswing.verify.consistency import (
    EXACT_TOL,
    criterion_check,
    cyclicity_check,
    objective_check,
    record_check,
)
from armswing.verify.dense import (
    DenseSamples,
    ImpactQuantities,
    contact_impact_margins,
    dense_check,
    dense_samples,
    impact_margins,
    impact_quantities,
    path_margins,
    worst_margin,
)
from armswing.verify.poincare import (
    FD_AGREEMENT,
    FD_FLOOR,
    FD_STEPS_FEEDBACK,
    FD_STEPS_OPEN,
    return_map,
)
from armswing.verify.report import (
    CRITERION_RTOL,
    INF,
    Agreement,
    CriterionCheck,
    Margin,
    ReturnMap,
    SimulationSummary,
    StepOutcome,
    VerifyReport,
)
from armswing.verify.simulation import (
    TOUCHDOWN_AFTER,
    TOUCHDOWN_BEFORE,
    HybridSimulator,
    feedback_gains,
    gains_rule,
    state_distance,
)

__all__ = [
    "CRITERION_RTOL",
    "EXACT_TOL",
    "FD_AGREEMENT",
    "FD_FLOOR",
    "FD_STEPS_FEEDBACK",
    "FD_STEPS_OPEN",
    "INF",
    "TOUCHDOWN_AFTER",
    "TOUCHDOWN_BEFORE",
    "Agreement",
    "CriterionCheck",
    "DenseSamples",
    "HybridSimulator",
    "ImpactQuantities",
    "Margin",
    "Reference",
    "ReturnMap",
    "SimulationSummary",
    "StepOutcome",
    "VerifyInputError",
    "VerifyReport",
    "contact_impact_margins",
    "criterion_check",
    "cyclicity_check",
    "dense_check",
    "dense_samples",
    "feedback_gains",
    "gains_rule",
    "impact_margins",
    "impact_quantities",
    "path_margins",
    "record_check",
    "reference_from_result",
    "result_config",
    "return_map",
    "state_distance",
    "verify",
    "worst_margin",
]


def verify(
    result: GaitResult,
    steps: int | None = None,
    simulate: bool = True,
    progress: Callable[[str], None] | None = None,
) -> VerifyReport:
    """Run every check on ``result``.

    Parameters
    ----------
    result : GaitResult
        A loaded result (``load_result``).
    steps : int, optional
        Steps to simulate; ``config.verify.steps`` by default.
    simulate : bool
        False: the dense re-check, cyclicity, record and criterion only.
    progress : callable, optional
        Called with a short message before each part.

    Raises
    ------
    VerifyInputError
        When the result cannot be verified at all.
    """
    from armswing.gait.paths.families import family_of

    say = progress or (lambda _msg: None)
    config = result_config(result)
    steps = config.verify.steps if steps is None else int(steps)
    if steps < 1:
        raise VerifyInputError(f"steps: expected an integer >= 1, got {steps}")
    timings: dict[str, float] = {}
    clock = time.perf_counter()
    biped = Biped(config.n, config.model)
    ref = reference_from_result(result, biped, family_of(config))
    say("dense re-check")
    dense, count = dense_check(ref, config, biped)
    cyc = cyclicity_check(ref, biped)
    rec = record_check(ref, result, biped) + objective_check(ref, result, biped, config)
    crit = criterion_check(ref, result, biped)
    timings["dense"] = time.perf_counter() - clock
    report = VerifyReport(result, config, ref, dense, count, cyc, rec, crit, timings=timings)
    if not simulate:
        return report
    sim = HybridSimulator(ref, biped, config)
    tube, T = config.verify.tube, ref.T
    clock = time.perf_counter()
    say(f"closed-loop simulation, {steps} steps")
    gains = {"kp": sim.kp, "kd": sim.kd, "gains": gains_rule(config.verify, T)}
    report.closed_loop = SimulationSummary(True, sim.run(steps, True), steps, tube, T, **gains)
    say("feed-forward simulation")
    report.open_loop = SimulationSummary(False, sim.run(steps, False, tube), steps, tube, T)
    timings["simulation"] = time.perf_counter() - clock
    clock = time.perf_counter()
    say("return map with feedback")
    report.map_feedback = return_map(sim, True)
    say("return map without feedback")
    report.map_open = return_map(sim, False)
    timings["return_map"] = time.perf_counter() - clock
    return report
