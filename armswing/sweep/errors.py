"""The error of a sweep that cannot run as asked."""

from __future__ import annotations


class SweepError(Exception):
    """A sweep that cannot run as asked (output folder state, mismatched resume)."""
