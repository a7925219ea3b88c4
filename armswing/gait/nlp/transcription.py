"""The NLP as IPOPT receives it: its symbols and bounds (:class:`Transcription`), the
index of its constraint families (:class:`GroupInfo`), and its parameters."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import casadi as ca
import numpy as np


@dataclass(frozen=True)
class GroupInfo:
    """Where one constraint family sits in the NLP's constraint vector."""

    name: str
    lower: float
    upper: float
    unit: str
    kind: str  # "impact" or "path"
    interior: bool = False
    size: int = 1


@dataclass(frozen=True)
class RowLayout:
    """Where each block of the NLP's constraint rows starts, as
    :meth:`GaitProblem.transcription` lays them out (what the structured derivatives,
    :mod:`armswing.gait.backend.hessian` and :mod:`armswing.gait.backend.jacobian`, need to
    know)."""

    grid: np.ndarray
    """Normalized instants of the grid (every path family there)."""
    weights: np.ndarray
    """Quadrature weights of the criterion on ``grid``."""
    grid_all: int
    """First row of the families enforced at every grid instant; the rows before it
    are the impact families'."""
    grid_interior: int
    """First row of the interior families (at the grid's interior instants)."""
    sole: np.ndarray
    """Normalized instants of the clearance rows (heel and toe at each)."""
    sole_start: int
    extra: np.ndarray
    """Constraint-only instants (every path family, no weight)."""
    extra_all: int
    extra_interior: int
    rows: int
    """Number of rows."""


#: the NLP parameters after the speed, in the order of the parameter vector
PARAMETERS = ("friction", "reach_limit")


@dataclass
class Transcription:
    """The NLP: symbols, expressions, bounds and the index of constraint families.

    ``p`` is the parameter vector ``(V, *PARAMETERS)``; ``p_fixed`` holds the values
    of :data:`PARAMETERS` from the problem's configuration; ``rows`` names each row of
    ``g`` (:data:`armswing.gait.nlp.duals.RowKey`), so that multipliers can be carried
    from one problem to another; ``row_layout`` says where each block of rows starts.
    """

    x: ca.SX
    p: ca.SX
    f: ca.SX
    g: ca.SX
    lbg: np.ndarray
    ubg: np.ndarray
    lbx: np.ndarray
    ubx: np.ndarray
    p_fixed: np.ndarray = dataclasses.field(default_factory=lambda: np.empty(0))
    rows: tuple = ()
    row_layout: RowLayout | None = None
    """Where each block of rows starts, when the Lagrangian Hessian and the constraint
    Jacobian can be assembled instant by instant (the quartic), else None (CasADi's
    own)."""

    def parameters(self, V: float) -> np.ndarray:
        """The NLP's parameter vector at speed ``V``."""
        return np.concatenate([[float(V)], self.p_fixed])
