"""Dotted key paths (``"limits.friction"``) set in copies of nested mappings."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from armswing.config.errors import ConfigError, _describe

__all__ = ["with_dotted"]


def _with_overrides(
    data: Mapping[Any, Any], overrides: Mapping[str, object], source: str
) -> dict[Any, Any]:
    """Copy of ``data`` with each dotted key path of ``overrides`` set to its value."""
    if not isinstance(overrides, Mapping):
        raise ConfigError(source, "", "overrides as a mapping of dotted keys", _describe(overrides))
    result = dict(data)
    for dotted, value in overrides.items():
        result = with_dotted(result, dotted, value, source)
    return result


def with_dotted(
    data: Mapping[Any, Any], dotted: str, value: object, source: str, where: str | None = None
) -> dict[Any, Any]:
    """Copy of ``data`` with the dotted key path ``dotted`` set to ``value``.

    Mappings along the path are copied, never changed in place; missing (or null)
    ones are created. ``with_dotted(d, "limits.friction", 0.5, src)`` sets
    ``d["limits"]["friction"]`` in the copy.

    Raises
    ------
    ConfigError
        From ``source``, naming ``where`` (or else the key path at fault) when
        ``dotted`` is no key path (not a string, or an empty part) or when an entry
        on the path holds something other than a mapping.
    """
    parts = dotted.split(".") if isinstance(dotted, str) else []
    if not parts or not all(parts):
        raise ConfigError(
            source,
            where or (dotted if isinstance(dotted, str) else ""),
            "an override key path such as 'limits.friction'",
            _describe(dotted),
        )
    result = dict(data)
    node = result
    for depth, part in enumerate(parts[:-1], start=1):
        child = node.get(part)
        if child is None:
            child = {}
        elif isinstance(child, Mapping):
            child = dict(child)
        else:
            key = ".".join(parts[:depth])
            raise ConfigError(
                source, where or key, f"a mapping to set {dotted!r}", _describe(child)
            )
        node[part] = child
        node = child
    node[parts[-1]] = value
    return result
