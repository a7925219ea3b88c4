"""armswing: optimal walking gaits of a planar biped with and without arm swing."""

import os

# IPOPT's bundled MUMPS/BLAS threads spin on a small machine and fight between
# parallel workers; one thread each is faster (set before casadi loads them).
os.environ.setdefault("OMP_NUM_THREADS", "1")

from armswing.config import Config, ConfigError, load_config
from armswing.gait import GaitProblem, GaitResult, load_result, solve
from armswing.model import Biped, BipedParameters

__all__ = [
    "Biped",
    "BipedParameters",
    "Config",
    "ConfigError",
    "GaitProblem",
    "GaitResult",
    "load_config",
    "load_result",
    "solve",
]
