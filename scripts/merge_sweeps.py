"""Best of several searches of one sweep: per case, the lowest feasible criterion.

    python scripts/merge_sweeps.py OUT SWEEP_DIR [SWEEP_DIR ...] [--verified] [--force]

The sweep folders must hold the same cases of the same problem (the same plan
searched differently, e.g. with and without screening: their ``sweep.json`` may
differ only in ``solver``, ``output`` and ``name``). For each case the successful row with the
lowest criterion is kept (a case no search solved keeps the first folder's row),
its case folder is copied into ``OUT/cases/``, and the row gains a ``search``
column naming the folder it came from. With ``--verified``, a gait whose
``armswing-verify`` report (``verify.json`` in its case folder) passes every check
but the return map (a property of the tracking controller, reported apart) is
preferred to a cheaper one that fails some, or has no report; the row's
``rechecked`` column says which (true, false, or empty without a report). ``OUT``
is written complete or not at all; ``scripts/make_reproduction.py --paper OUT``
reads it like any sweep folder.

A thin wrapper: the merge is :mod:`armswing.sweep.merge`, the command line
:mod:`armswing.merge_cli`.
"""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
try:
    import armswing  # noqa: F401
except ImportError:  # run from a checkout without installing the package
    sys.path.insert(0, str(ROOT))

from armswing.merge_cli import main  # noqa: E402
from armswing.sweep.merge import NOT_REQUIRED, best_rows, merge, rechecked  # noqa: E402

__all__ = ["NOT_REQUIRED", "best_rows", "main", "merge", "rechecked"]

if __name__ == "__main__":
    sys.exit(main())
