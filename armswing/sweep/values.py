"""How sweep values are shown in messages and stored in JSON."""

from __future__ import annotations

import json
from collections.abc import Mapping
from typing import Any


def kind(value: object) -> str:
    """A short description of ``value`` for an error message (``got ...``)."""
    if value is None:
        return "null"
    if isinstance(value, Mapping):
        return "a mapping"
    if isinstance(value, list):
        return f"a list of length {len(value)}"
    if isinstance(value, str | int | float | bool):
        text = repr(value[:60] if isinstance(value, str) else value)
        return text if len(text) <= 60 else text[:57] + "..."
    return f"a value of type {type(value).__name__}"


def jsonable(value: object) -> Any:
    """``value`` as JSON would give it back (tuples as lists, unknown types as text)."""
    return json.loads(json.dumps(value, default=str))


def one_line(text: str) -> str:
    """``text`` on one line, at most 300 characters."""
    return " ".join(text.split())[:300]
