"""The gait optimization: decision layout, paths, constraints, modes, solver, results."""

from armswing.gait.nlp.problem import GaitProblem
from armswing.gait.nlp.samples import ImpactSample, PathSample
from armswing.gait.results.result import GaitResult, load_result
from armswing.gait.search.solve import solve

__all__ = ["GaitProblem", "GaitResult", "ImpactSample", "PathSample", "load_result", "solve"]
