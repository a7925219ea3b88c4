"""Suite-wide settings.

A compiled-build test compiles in the foreground (``ARMSWING_BACKGROUND_COMPILE=0``,
inherited by the CLIs the tests run): no compiler outlives the suite. The library
cache is a temporary folder of the session (``ARMSWING_CACHE_DIR``, inherited by the
subprocesses too), removed at its end: the suite never writes into the user's own
cache (each xdist worker has its own).
"""

import atexit
import os
import shutil
import tempfile
from pathlib import Path

import pytest

os.environ["ARMSWING_BACKGROUND_COMPILE"] = "0"
_CACHE = tempfile.mkdtemp(prefix="armswing-test-cache-")
os.environ["ARMSWING_CACHE_DIR"] = _CACHE
atexit.register(shutil.rmtree, _CACHE, ignore_errors=True)

#: the shipped configurations
SHIPPED = Path(__file__).resolve().parents[1] / "configs"

#: a small, quick problem: 21 instants, the sx build, one start, no screening, no atlas
SMALL = {
    "grid.samples": 21,
    "solver.build": "sx",
    "solver.starts": 1,
    "solver.screen_samples": None,
    "solver.atlas": "none",
    "solver.ipopt": {"print_level": 0},
}


@pytest.fixture(scope="module")
def small():
    """The swing configuration at 0.8 m/s with :data:`SMALL`'s settings."""
    from armswing.config import load_config

    return load_config(SHIPPED / "swing_0.8.yaml", SMALL)


@pytest.fixture
def every_row_problem():
    """``make(mode, extra=()) → GaitProblem``: the 7-instant problem at 0.8 m/s with every
    kind of constraint row (impact, every-instant and interior families, clearance
    instants between the grid's, a user's path and impact constraints, and the
    constraint-only instants ``extra``), for checking the structured derivatives."""
    from armswing import GaitProblem
    from armswing.config import load_config

    def make(mode: str, extra: tuple = ()) -> GaitProblem:
        cfg = load_config(SHIPPED / f"{mode}_0.8.yaml", {"grid.samples": 7, "solver.starts": 1})
        problem = GaitProblem(cfg, constraint_instants=extra)
        problem.add_path_constraint(lambda s: s.hip[1] * s.dq[0] ** 2, upper=5.0, name="mine")
        problem.add_impact_constraint(lambda s: s.dq_minus[1] * s.d**2, upper=9.0, name="mine_T")
        layout = problem.transcription("sx").row_layout
        assert layout.sole.size > 0 and layout.extra.size == len(extra)
        return problem

    return make
