"""Dense re-check of the configuration's own constraints (``constraints:``).

Each entry's expression is evaluated from numeric model calls on the dense grid
(path constraints) or at ``T⁻`` (impact constraints), over the same named samples
the optimizer used (:mod:`armswing.gait.nlp.user_constraints`); one margin per entry.
"""

from __future__ import annotations

import math

import numpy as np

from armswing.config import Config
from armswing.gait.nlp.user_constraints import (
    compile_spec,
    impact_values_numeric,
    path_values_numeric,
)
from armswing.model.biped import Biped
from armswing.verify.reference import Reference
from armswing.verify.report import Margin


def user_margins(ref: Reference, samples, config: Config, biped: Biped) -> list[Margin]:
    """The worst margin of every user constraint.

    Parameters
    ----------
    ref : Reference
        The gait's polynomials and boundary values.
    samples : armswing.verify.dense.DenseSamples
        The model along the dense grid.
    """
    from armswing.verify.dense import impact_quantities, worst_margin

    if not config.constraints:
        return []
    tol = config.solver.feasibility_tol
    path = path_values_numeric(
        samples.t, samples.q, samples.dq, samples.ddq, samples.tau, samples.R1, samples.zmp,
        biped, ref.d, ref.T, config.speed,
    )  # fmt: skip
    impulse = impact_quantities(biped, ref.q_minus, ref.dq_minus).impulse
    impact = impact_values_numeric(
        ref.q_minus, ref.dq_minus, impulse, biped, ref.d, ref.T, config.speed
    )
    out = []
    for spec in config.constraints:
        expr = compile_spec(spec, biped.n)
        lower = -math.inf if spec.lower is None else spec.lower
        upper = math.inf if spec.upper is None else spec.upper
        if spec.kind == "path":
            values = np.broadcast_to(expr.evaluate(path, "numpy"), samples.t.shape)
            t = samples.t
            if spec.interior:
                values, t = values[1:-1], t[1:-1]
            out.append(worst_margin(spec.name, values, lower, upper, spec.unit, tol, t))
            out[-1].component = "user constraint"
        else:
            value = float(expr.evaluate(impact, "numpy"))
            out.append(worst_margin(spec.name, value, lower, upper, spec.unit, tol))
            out[-1].time, out[-1].component = ref.T, "user constraint"
    return out
