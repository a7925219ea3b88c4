"""Sweeps: many gait optimizations over a grid of configuration values.

A sweep file is a normal configuration (``mode``/``speed`` may be left out when
they are axes) plus a ``sweep`` section::

    sweep:
      axes:
        mode: [swing, held, bound]
        speed: [0.2, 0.3, 0.4]
        arms.theta_max: [0.7, 1.05]      # any dotted configuration key
      continuation: true

The cases are the Cartesian product of the axes. With ``continuation``, the cases
that differ only by speed form a *chain*, solved in speed order: each case also
starts from the optimum of its nearest successful slower neighbour (a start with
origin ``"warm"``); once the chain is through, a backward pass starts each case from
its faster neighbour's final optimum and keeps that solution when it is better.
When the sweep has more than one arm mode, a *cross-mode pass* follows: each case
starts again from the other modes' optima at the same speed and other values
(mapped by :func:`armswing.gait.search.optima.convert_params`) and keeps the better
gait, and the summary's ``nesting`` column checks that swing is no dearer than
held wherever held's arms stay within ``θ_max`` of the trunk.
Chains run in parallel on any :class:`concurrent.futures.Executor`; every input of a
task depends only on its own chain, so the results do not depend on the number of
workers. A case folder ``<out>/cases/<case-id>/`` (``result.json``,
``trajectory.csv``, ``case.json``) is written atomically by the worker as soon as
the case is solved; ``summary.csv`` and ``summary.json`` are rewritten after each
task. See docs/sweep.md.

The package's modules, one job each: :mod:`~armswing.sweep.plan` (the cases of a
sweep file), :mod:`~armswing.sweep.schedule` (the case state machine: which task is
ready), :mod:`~armswing.sweep.worker` (one task: solve one case, write its folder),
:mod:`~armswing.sweep.executors` (process pools and their workers),
:mod:`~armswing.sweep.run` (:func:`run_sweep`: the folder and the submit loop),
:mod:`~armswing.sweep.summary` (summary rows and files) and
:mod:`~armswing.sweep.merge` (the best of several searches of one sweep).
"""

from __future__ import annotations

from armswing.sweep.errors import SweepError
from armswing.sweep.executors import InlineExecutor, default_workers, init_worker, process_pool
from armswing.sweep.plan import (
    MAX_CASES,
    Case,
    SweepPlan,
    TooManyCasesError,
    case_id,
    load_sweep,
    sweep_from_dict,
)
from armswing.sweep.run import SweepEvent, SweepOutcome, run_sweep
from armswing.sweep.summary import SUMMARY_FIELDS, case_counts, case_row, load_summary, summary_csv
from armswing.sweep.worker import (
    cached_problem,
    merge_refinement,
    problem_key,
    read_case_meta,
    run_case,
    write_case,
)

__all__ = [
    "MAX_CASES",
    "SUMMARY_FIELDS",
    "Case",
    "InlineExecutor",
    "SweepError",
    "SweepEvent",
    "SweepOutcome",
    "SweepPlan",
    "TooManyCasesError",
    "cached_problem",
    "case_counts",
    "case_id",
    "case_row",
    "default_workers",
    "init_worker",
    "load_summary",
    "load_sweep",
    "merge_refinement",
    "problem_key",
    "process_pool",
    "read_case_meta",
    "run_case",
    "run_sweep",
    "summary_csv",
    "sweep_from_dict",
    "write_case",
]
