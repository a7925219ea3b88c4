"""A rung of the ladder stopped on the way, kept so that a run can go on from there:
a climb's rung in its trust region (:meth:`armswing.gait.ladder.ladder.Rungs.climb`), and a
common phase's rung among its starts (:func:`armswing.gait.ladder.ladder.common_phase`).

A climb's rung whose warm start fails, or comes out above the rung below, is solved
again in boxes around the rung below's point (:mod:`armswing.gait.ladder.trust`); on the
ladder's fine grids that takes tens of minutes. After the warm start and after each
box solve the climb hands out an :class:`UnfinishedRung`; given one back, it does
not solve the warm start again and goes on with the box that would have come next,
from the last kept solve. A rung of the common phase keeps each start it has made
(:class:`CommonStarts`) and its rescue's trust region the same way.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from armswing.gait.ladder.ladder import ResumeError, Rung, Rungs, restored_rung, saved_rung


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
    return {"knots": rung.knots, "below": rung.below, "warm": saved_rung(rung.warm),
            **_saved_trust(rung)}  # fmt: skip


def restored_unfinished(data: dict, rungs: Rungs, V: float) -> UnfinishedRung:
    """Inverse of :func:`saved_unfinished` on ``rungs``'s problems at speed ``V``.

    Raises
    ------
    ResumeError
        When a stored solve is not one of this ladder's problems
        (:func:`armswing.gait.ladder.ladder.restored_rung`).
    """
    knots = int(data["knots"])
    warm = restored_rung(data["warm"], rungs, V)
    centre, radius, solved, time_s = _restored_trust(data, rungs, V)
    _of_rung(knots, [warm, centre], "unfinished rung")
    return UnfinishedRung(knots, float(data["below"]), warm, centre, radius, solved, time_s)


def _saved_trust(rung) -> dict:
    """A stopped rung's trust region (``centre``, ``radius``, ``solved``) and time."""
    return {
        "centre": None if rung.centre is None else saved_rung(rung.centre),
        "radius": rung.radius,
        "solved": rung.solved,
        "time_s": rung.time_s,
    }


def _restored_trust(data: dict, rungs: Rungs, V: float) -> tuple:
    """Inverse of :func:`_saved_trust`: ``(centre, radius, solved, time_s)``."""
    centre = None if data.get("centre") is None else restored_rung(data["centre"], rungs, V)
    radius = data.get("radius")
    return (centre, None if radius is None else float(radius), int(data.get("solved", 0)),
            float(data.get("time_s", 0.0)))  # fmt: skip


def _of_rung(knots: int, solves: list, what: str) -> None:
    """Refuse stored ``solves`` (None: absent) of another rung than ``knots``."""
    for r in solves:
        if r is not None and r.knots != knots:
            raise ResumeError(f"the stored {what} K = {knots} holds a solve of K = {r.knots}")


@dataclass
class UnfinishedCommonRung:
    """Rung ``knots`` of the common phase, stopped among its starts
    (:func:`armswing.gait.ladder.ladder.common_phase`).

    Attributes
    ----------
    knots : int
        The rung.
    below : float
        The criterion of the reported rung below it (for the first rung, of its own
        climb optimum): the rescue's anchor.
    samples : int
        Instants of the phase's problem.
    instants : tuple of float
        Constraint-only instants of the phase's problem.
    starts : list of (str, Rung)
        The starts made so far, by name, each on the problem it solves.
    centre, radius, solved
        The rescue's trust region, as :class:`UnfinishedRung`'s (``centre`` None while
        none is kept, or when no trust region is under way).
    time_s : float
        Time spent on the rung so far.
    """

    knots: int
    below: float
    samples: int
    instants: tuple[float, ...]
    starts: list[tuple[str, Rung]] = field(default_factory=list)
    centre: Rung | None = None
    radius: float | None = None
    solved: int = 0
    time_s: float = 0.0

    def on(self, knots: int, below: float, problem) -> bool:
        """Whether this is rung ``knots`` from a rung below of criterion ``below`` on
        ``problem`` (its grid and constraint-only instants)."""
        return (self.knots == knots and self.below == below and self.samples == problem.samples
                and np.array_equal(self.instants, problem.constraint_instants))  # fmt: skip


class CommonStarts:
    """The starts of one rung of the common phase, each kept as it is made.

    Every start goes through :meth:`made` (or :meth:`boxed`, for a trust region) under
    a name unique within the rung; after each, and after each of a trust region's kept
    box solves, ``handed`` (when given) is called with the
    :class:`UnfinishedCommonRung` so far. Given such a rung of a run stopped on the way
    (``stored``, when it is this rung on this problem from the same rung below), a
    start it holds is not made again and its trust region goes on from its last kept
    solve.
    """

    def __init__(self, knots: int, below: float, problem, handed: Callable | None = None,
                 stored: UnfinishedCommonRung | None = None) -> None:  # fmt: skip
        self.knots = knots
        self.handed = handed
        self.resumed = stored is not None and stored.on(knots, below, problem)
        if self.resumed:
            self.state = stored
        elif handed is not None:
            instants = tuple(problem.constraint_instants.tolist())
            self.state = UnfinishedCommonRung(knots, below, int(problem.samples), instants)
        else:  # (nothing kept: the problem's grid is never asked for)
            self.state = UnfinishedCommonRung(knots, below, 0, ())
        self._spent = self.state.time_s
        self._tic = time.perf_counter()

    def _stored(self, name: str) -> Rung | None:
        return next((r for n, r in self.state.starts if n == name), None)

    def made(self, name: str, solve: Callable, problem, *args):
        """The result of start ``name``: ``solve(problem, *args)``, a solve of
        ``problem`` (e.g. :meth:`armswing.gait.ladder.ladder.Rungs.from_rung`)."""
        stored = self._stored(name)
        if stored is not None:
            return stored.result
        result = solve(problem, *args)
        self._keep(name, Rung(self.knots, result, problem))
        return result

    def boxed(self, name: str, solve: Callable, problem, *args) -> tuple[object, object]:
        """``(result, problem it solves)`` of the trust region ``name``:
        ``solve(problem, *args, made=…, resumed=…)``, with
        :meth:`armswing.gait.ladder.ladder.Rungs.boxed`'s ``made`` and ``resumed``."""
        stored = self._stored(name)
        if stored is not None:
            return stored.result, stored.problem

        def made(box, on, radius, solved) -> None:
            self.state.centre = Rung(self.knots, box, on)
            self.state.radius, self.state.solved = radius, solved
            self._hand()

        resumed = self.state if self.state.centre is not None else None
        result, settled = solve(problem, *args, made=made, resumed=resumed)
        self._keep(name, Rung(self.knots, result, settled))
        return result, settled

    def _keep(self, name: str, rung: Rung) -> None:
        self.state.starts.append((name, rung))
        self.state.centre, self.state.radius, self.state.solved = None, None, 0
        self._hand()

    def _hand(self) -> None:
        self.state.time_s = self._spent + time.perf_counter() - self._tic
        if self.handed is not None:
            self.handed(self.state)

    @property
    def time_s(self) -> float:
        """Time spent on the rung, with that of a run stopped on the way."""
        return self._spent + time.perf_counter() - self._tic


def saved_common(rung: UnfinishedCommonRung) -> dict:
    """``rung`` as JSON-able data (:func:`restored_common`)."""
    return {
        "knots": rung.knots,
        "below": rung.below,
        "samples": rung.samples,
        "instants": list(rung.instants),
        "starts": [{"name": n, "rung": saved_rung(r)} for n, r in rung.starts],
        **_saved_trust(rung),
    }


def restored_common(data: dict, rungs: Rungs, V: float) -> UnfinishedCommonRung:
    """Inverse of :func:`saved_common` on ``rungs``'s problems at speed ``V``.

    Raises
    ------
    ResumeError
        When a stored solve is not one of this ladder's problems, or not of this rung.
    """
    knots = int(data["knots"])
    starts = [(str(s["name"]), restored_rung(s["rung"], rungs, V)) for s in data["starts"]]
    centre, radius, solved, time_s = _restored_trust(data, rungs, V)
    _of_rung(knots, [r for _, r in starts] + [centre], "unfinished common rung")
    instants = tuple(float(s) for s in data["instants"])
    return UnfinishedCommonRung(knots, float(data["below"]), int(data["samples"]), instants,
                                starts, centre, radius, solved, time_s)  # fmt: skip
