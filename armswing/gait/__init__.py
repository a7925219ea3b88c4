"""The gait optimization: decision layout, paths, constraints, modes, solver, results."""

from armswing.gait.problem import GaitProblem
from armswing.gait.result import GaitResult, load_result
from armswing.gait.samples import ImpactSample, PathSample
from armswing.gait.solve import solve

__all__ = ["GaitProblem", "GaitResult", "ImpactSample", "PathSample", "load_result", "solve"]
