"""The error of a sweep that cannot run as asked."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

#: how the library names each remedy of a :class:`SweepError` (a command line names
#: them after its own options)
API_NAMES: dict[str, str] = {
    "force": "force=True",
    "resume": "resume=True",
    "out": "another folder",
}


class SweepError(Exception):
    """A sweep that cannot run as asked (output folder state, mismatched resume).

    Attributes
    ----------
    problem : str
        What is wrong, without a remedy.
    remedies : dict
        Remedy key (``"force"``, ``"resume"``, ``"out"``: the :func:`run_sweep`
        argument that would allow it) -> what it would do, e.g. ``{"force":
        "start over"}``.
    """

    def __init__(self, problem: str, remedies: Mapping[str, str] | None = None) -> None:
        self.problem = problem
        self.remedies = dict(remedies or {})
        super().__init__(self.describe(API_NAMES.__getitem__))

    def describe(self, name: Callable[[str], str]) -> str:
        """The message with each remedy key spelled by ``name`` (e.g. as a CLI flag)."""
        if not self.remedies:
            return self.problem
        ways = " or ".join(f"{name(key)} to {what}" for key, what in self.remedies.items())
        return f"{self.problem}; {ways}"

    def __reduce__(self) -> tuple[Any, ...]:
        return (type(self), (self.problem, self.remedies))
