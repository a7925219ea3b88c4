"""Ctrl-C and SIGTERM that stop a run within seconds, IPOPT or not.

IPOPT runs inside CasADi, which turns Python's ``KeyboardInterrupt`` into a
C++ exception that IPOPT swallows: the start ends (status
``NonIpopt_Exception_Thrown``) and Python carries on with the next one. Inside
:func:`stopping_on_signals`, a signal is recorded as well as raised, and
:func:`check` (called after every IPOPT run) raises it again: the run stops at the
end of the interrupted start.
"""

from __future__ import annotations

import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager

__all__ = ["Interrupted", "check", "stopping_on_signals"]

_received: list[int] = []


class Interrupted(KeyboardInterrupt):
    """A run stopped by a signal (``signum``: SIGINT or SIGTERM)."""

    def __init__(self, signum: int) -> None:
        self.signum = signum
        super().__init__(signal.Signals(signum).name)


def _handler(signum: int, frame: object) -> None:
    _received.append(signum)
    raise Interrupted(signum)


def check() -> None:
    """Raise :class:`Interrupted` when a signal arrived inside :func:`stopping_on_signals`
    (a no-op otherwise)."""
    if _received:
        raise Interrupted(_received[0])


@contextmanager
def stopping_on_signals(
    signals: tuple[int, ...] = (signal.SIGINT, signal.SIGTERM),
) -> Iterator[None]:
    """Within the block, ``signals`` raise :class:`Interrupted` and stay recorded for
    :func:`check`; the previous handlers come back afterwards (main thread only;
    elsewhere the block runs unchanged). A signal ignored on entry (SIG_IGN, e.g.
    SIGINT of a background job) stays ignored."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {s: signal.getsignal(s) for s in signals}
    for s, old in previous.items():
        if old is not signal.SIG_IGN:
            signal.signal(s, _handler)
    _received.clear()
    try:
        yield
    finally:
        for s, old in previous.items():
            signal.signal(s, old)
        _received.clear()
