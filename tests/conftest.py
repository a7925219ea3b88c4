"""Suite-wide settings.

A compiled-build test compiles in the foreground (``ARMSWING_BACKGROUND_COMPILE=0``,
inherited by the CLIs the tests run): no compiler outlives the suite.
"""

import os
from pathlib import Path

import pytest

os.environ["ARMSWING_BACKGROUND_COMPILE"] = "0"

#: the shipped configurations
SHIPPED = Path(__file__).resolve().parents[1] / "configs"

#: a small, quick problem: 21 instants, the sx build, one start, no screening
SMALL = {
    "grid.samples": 21,
    "solver.build": "sx",
    "solver.starts": 1,
    "solver.screen_samples": None,
    "solver.ipopt": {"print_level": 0},
}


@pytest.fixture(scope="module")
def small():
    """The swing configuration at 0.8 m/s with :data:`SMALL`'s settings."""
    from armswing.config import load_config

    return load_config(SHIPPED / "swing_0.8.yaml", SMALL)
