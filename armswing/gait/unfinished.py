"""A rung of the ladder's climb stopped in its trust region, kept so that a run can go
on from there (:meth:`armswing.gait.ladder.Rungs.climb`).

A climb's rung whose warm start fails, or comes out above the rung below, is solved
again in boxes around the rung below's point (:mod:`armswing.gait.trust`); on the
ladder's fine grids that takes tens of minutes. After the warm start and after each
box solve the climb hands out an :class:`UnfinishedRung`; given one back, it does
not solve the warm start again and goes on with the box that would have come next,
from the last kept solve.
"""

from __future__ import annotations

from dataclasses import dataclass

from armswing.gait.ladder import ResumeError, Rung, Rungs, restored_rung, saved_rung


@dataclass
class UnfinishedRung:
    """Rung ``knots`` of a climb, stopped in its trust region.

    Attributes
    ----------
    knots : int
        The rung.
    below : float
        The criterion of the rung below it, whose point the trust region starts from.
    warm : Rung
        The warm start's optimum (made feasible between the instants, or not), which
        the trust region's has to beat.
    centre : Rung or None
        The trust region's last kept solve, on its problem (with the constraint-only
        instants found so far); None while none is kept.
    radius : float or None
        Half-width of the next box around ``centre``; None when its trust region has
        ended there (constraint generation comes next).
    solved : int
        Solves that trust region has made.
    time_s : float
        Time spent on the rung so far.
    """

    knots: int
    below: float
    warm: Rung
    centre: Rung | None = None
    radius: float | None = None
    solved: int = 0
    time_s: float = 0.0


def saved_unfinished(rung: UnfinishedRung) -> dict:
    """``rung`` as JSON-able data (:func:`restored_unfinished`)."""
    return {
        "knots": rung.knots,
        "below": rung.below,
        "warm": saved_rung(rung.warm),
        "centre": None if rung.centre is None else saved_rung(rung.centre),
        "radius": rung.radius,
        "solved": rung.solved,
        "time_s": rung.time_s,
    }


def restored_unfinished(data: dict, rungs: Rungs, V: float) -> UnfinishedRung:
    """Inverse of :func:`saved_unfinished` on ``rungs``'s problems at speed ``V``.

    Raises
    ------
    ResumeError
        When a stored solve is not one of this ladder's problems
        (:func:`armswing.gait.ladder.restored_rung`).
    """
    knots = int(data["knots"])
    warm = restored_rung(data["warm"], rungs, V)
    centre = None if data.get("centre") is None else restored_rung(data["centre"], rungs, V)
    for r in (warm, centre):
        if r is not None and r.knots != knots:
            raise ResumeError(f"the stored unfinished rung K = {knots} holds a solve of "
                              f"K = {r.knots}")  # fmt: skip
    radius = data.get("radius")
    return UnfinishedRung(knots, float(data["below"]), warm, centre,
                          None if radius is None else float(radius), int(data.get("solved", 0)),
                          float(data.get("time_s", 0.0)))  # fmt: skip
