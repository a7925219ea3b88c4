"""What the command-line tools share: exit codes, the parser, argparse types, error lines.

Every tool (``armswing-opt``, ``armswing-sweep``, ``armswing-verify``,
``armswing-plot``, ``armswing-animate``) reports bad input as one line
``<prog>: error: <message>`` on stderr and exits with :data:`EXIT_BAD_INPUT` (2).
"""

from __future__ import annotations

import argparse
import sys
from typing import NoReturn

__all__ = [
    "EXIT_BAD_INPUT",
    "EXIT_FAILED_CHECK",
    "EXIT_INTERRUPTED",
    "EXIT_NO_OPTIMUM",
    "EXIT_OK",
    "OneLineParser",
    "fail",
    "nonnegative_int",
    "positive_float",
    "positive_int",
]

EXIT_OK, EXIT_FAILED_CHECK, EXIT_BAD_INPUT, EXIT_NO_OPTIMUM, EXIT_INTERRUPTED = 0, 1, 2, 3, 130


def fail(prog: str, message: str, code: int = EXIT_BAD_INPUT) -> int:
    """Print ``<prog>: error: <message>`` to stderr as one line and return ``code``.

    Runs of whitespace in ``message`` (newlines included) become single spaces.
    """
    print(f"{prog}: error: {' '.join(str(message).split())}", file=sys.stderr)
    return code


class OneLineParser(argparse.ArgumentParser):
    """An argument parser whose errors are one line on stderr and exit code 2."""

    def error(self, message: str) -> NoReturn:
        """Print ``<prog>: error: <message>`` and exit with code 2 (``SystemExit``)."""
        self.exit(fail(self.prog, message))


def positive_float(text: str) -> float:
    """argparse type: a finite number > 0."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number > 0, got {text!r}") from None
    if not (value > 0 and value < float("inf")):
        raise argparse.ArgumentTypeError(f"expected a number > 0, got {text!r}")
    return value


def positive_int(text: str) -> int:
    """argparse type: an integer ≥ 1."""
    return _int_at_least(text, 1)


def nonnegative_int(text: str) -> int:
    """argparse type: an integer ≥ 0."""
    return _int_at_least(text, 0)


def _int_at_least(text: str, low: int) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer >= {low}, got {text!r}") from None
    if value < low:
        raise argparse.ArgumentTypeError(f"expected an integer >= {low}, got {text!r}")
    return value
