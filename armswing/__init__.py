"""armswing: optimal walking gaits of a planar biped with and without arm swing."""

from armswing.threads import limit_openmp_threads

limit_openmp_threads()  # before casadi loads MUMPS (armswing.threads says why)

from armswing.config import Config, ConfigError, load_config  # noqa: E402
from armswing.gait import GaitProblem, GaitResult, load_result, solve  # noqa: E402
from armswing.model import Biped, BipedParameters  # noqa: E402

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
