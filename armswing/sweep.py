"""Sweeps: many gait optimizations over a grid of configuration values.

A sweep file is a normal configuration (``mode``/``speed`` may be left out when
they are axes) plus a ``sweep`` section::

    sweep:
      axes:
        mode: [swing, held, bound]
        speed: [0.2, 0.3, 0.4]
        arms.theta_max: [0.7, 1.05]      # any dotted configuration key
      continuation: true

The cases are the Cartesian product of the axes. With ``continuation``, the cases
that differ only by speed form a *chain*, solved in speed order: each case also
starts from the optimum of its nearest successful slower neighbour (a start with
origin ``"warm"``); once the chain is through, a backward pass starts each case from
its faster neighbour's final optimum and keeps that solution when it is better.
When the sweep has more than one arm mode, a *cross-mode pass* follows: each case
starts again from the other modes' optima at the same speed and other values
(mapped by :func:`armswing.gait.search.convert_params`) and keeps the better
gait, and the summary's ``nesting`` column checks that swing is no dearer than
held wherever held's arms stay within ``θ_max`` of the trunk.
Chains run in parallel on any :class:`concurrent.futures.Executor`; every input of a
task depends only on its own chain, so the results do not depend on the number of
workers. A case folder ``<out>/cases/<case-id>/`` (``result.json``,
``trajectory.csv``, ``case.json``) is written atomically by the worker as soon as
the case is solved; ``summary.csv`` and ``summary.json`` are rewritten after each
task. See docs/sweep.md.
"""

from __future__ import annotations

import csv
import io
import itertools
import json
import math
import multiprocessing
import os
import re
import select
import shutil
import signal
import sys
import threading
import time
import traceback
from collections import OrderedDict
from collections.abc import Callable, Iterable, Mapping, Sequence
from concurrent.futures import (
    FIRST_COMPLETED,
    BrokenExecutor,
    Executor,
    Future,
    ProcessPoolExecutor,
    wait,
)
from dataclasses import dataclass, field, replace
from difflib import get_close_matches
from pathlib import Path
from typing import Any

import numpy as np

from armswing.config import (
    Config,
    ConfigError,
    config_from_dict,
    read_yaml_mapping,
    with_dotted,
)
from armswing.io import (
    OutputFolderError,
    atomic_write_folder,
    atomic_write_json,
    atomic_write_text,
    check_output_path,
)

__all__ = [
    "MAX_CASES",
    "SUMMARY_FIELDS",
    "Case",
    "InlineExecutor",
    "SweepError",
    "SweepEvent",
    "SweepOutcome",
    "SweepPlan",
    "TooManyCasesError",
    "cached_problem",
    "case_id",
    "case_row",
    "default_workers",
    "init_worker",
    "load_summary",
    "load_sweep",
    "merge_refinement",
    "problem_key",
    "process_pool",
    "read_case_meta",
    "run_case",
    "run_sweep",
    "summary_csv",
    "sweep_from_dict",
    "write_case",
]

#: Summary columns before and after the non-mode, non-speed axis columns.
SUMMARY_HEAD: tuple[str, ...] = ("case_id", "mode", "speed")
SUMMARY_FIELDS: tuple[str, ...] = (
    "criterion",
    "criterion_arms",
    "arms_share_pct",
    "step_length",
    "period",
    "success",
    "max_violation",
    "solve_time_total_s",
    "starts",
    "best_origin",
    "warm_from",
    "improved_by_continuation",
    "improved_from",
    "improved_by_cross_mode",
    "distinct_optima",
    "best_share",
    "arm_excursion",
    "nesting",
    "status",
    "error",
)

_SWEEP_KEYS = ("axes", "continuation", "cross_mode")
_FORBIDDEN_AXES = ("name", "sweep")
_ID_CHARS = re.compile(r"[^A-Za-z0-9.,+_-]")
_RELATIVE_GAIN = 1e-6  # a warm start must beat the incumbent by this fraction to count


class SweepError(Exception):
    """A sweep that cannot run as asked (output folder state, mismatched resume)."""


#: the most cases a sweep may have unless asked for more (``max_cases``)
MAX_CASES = 1000
#: the most entries (counting nested ones, shared YAML aliases each time) of one axis value
MAX_VALUE_SIZE = 1000


class TooManyCasesError(ConfigError):
    """A sweep of more cases than allowed (``count`` against ``limit``)."""

    def __init__(self, source: str, count: int, limit: int) -> None:
        super().__init__(source, "sweep.axes", f"at most {limit} cases", f"{count} cases")
        self.count, self.limit = count, limit

    def __reduce__(self) -> tuple[Any, ...]:
        return (type(self), (self.source, self.count, self.limit))


# --------------------------------------------------------------------------- plan


@dataclass(frozen=True)
class Case:
    """One gait optimization of a sweep."""

    index: int
    """Position in the plan (the Cartesian product order)."""
    case_id: str
    """Folder name, e.g. ``swing_v0.80`` or ``held_v0.80_held_epsilon0.04``."""
    values: dict[str, Any]
    """Axis key -> value of this case, in axis order."""
    config: Config
    """The validated configuration (named after the sweep)."""


@dataclass(frozen=True)
class SweepPlan:
    """A validated sweep: its cases and their continuation chains."""

    name: str
    source: str
    base: dict[str, Any]
    """The configuration document without its ``sweep`` section."""
    axes: dict[str, tuple[Any, ...]]
    continuation: bool
    cases: tuple[Case, ...]
    chains: tuple[tuple[int, ...], ...]
    """Case indices of each chain (same values on every axis but speed), slowest first."""
    cross_mode: bool = True
    """Run the cross-mode pass (``sweep.cross_mode``; only where the sweep has
    several arm modes)."""

    @property
    def extra_axes(self) -> list[str]:
        """Axis keys other than ``mode`` and ``speed`` (extra summary columns)."""
        return [k for k in self.axes if k not in ("mode", "speed")]

    def columns(self) -> list[str]:
        """Columns of ``summary.csv``."""
        return [*SUMMARY_HEAD, *self.extra_axes, *SUMMARY_FIELDS]

    def to_dict(self) -> dict[str, Any]:
        """JSON document of the plan (``sweep.json``)."""
        return {
            "name": self.name,
            "source": self.source,
            "axes": {k: list(v) for k, v in self.axes.items()},
            "continuation": self.continuation,
            "cross_mode": self.cross_mode,
            "base": _jsonable(self.base),
            "cases": [{"case_id": c.case_id, "values": c.values} for c in self.cases],
        }


def load_sweep(
    path: str | os.PathLike[str],
    overrides: Mapping[str, object] | None = None,
    max_cases: int | None = MAX_CASES,
) -> SweepPlan:
    """Read and validate a sweep file.

    Parameters
    ----------
    path : str or os.PathLike
        YAML file; its stem is the default sweep name.
    overrides : Mapping, optional
        Dotted key paths of the document set before validation, e.g.
        ``{"solver.starts": 1, "sweep.axes.speed": [0.6, 0.8]}``.
    max_cases : int or None
        The most cases accepted (:data:`MAX_CASES` by default; None: no limit).

    Raises
    ------
    ConfigError
        For an unreadable file, invalid YAML, an invalid ``sweep`` section, or any
        case whose configuration is invalid (an axis value is named as
        ``sweep.axes.<key>[i]``); :class:`TooManyCasesError` over ``max_cases``.
    """
    source, data = read_yaml_mapping(path)
    for dotted, value in (overrides or {}).items():
        data = with_dotted(data, str(dotted), value, source)
    return sweep_from_dict(data, source, Path(source).stem, max_cases)


def sweep_from_dict(
    data: Mapping[str, Any],
    source: str = "<dict>",
    default_name: str = "sweep",
    max_cases: int | None = MAX_CASES,
) -> SweepPlan:
    """Validate a sweep document (a configuration plus a ``sweep`` section).

    Raises
    ------
    ConfigError
        As :func:`load_sweep`.
    """
    if not isinstance(data, Mapping):
        raise ConfigError(source, "", "a mapping", type(data).__name__)
    base = {k: v for k, v in data.items() if k != "sweep"}
    base.setdefault("name", default_name)
    axes, continuation = _sweep_section(data.get("sweep"), source)
    cross_mode = data["sweep"].get("cross_mode", True)
    if not isinstance(cross_mode, bool):
        raise ConfigError(source, "sweep.cross_mode", "true or false", _kind(cross_mode))
    name = base["name"]
    keys = list(axes)
    count = math.prod(len(v) for v in axes.values())
    if max_cases is not None and count > max_cases:
        raise TooManyCasesError(source, count, max_cases)
    for key in keys:
        _check_axis_key(key, axes[key][0], source)
    cases: list[Case] = []
    for index, combo in enumerate(itertools.product(*(range(len(axes[k])) for k in keys))):
        values = {k: axes[k][i] for k, i in zip(keys, combo, strict=True)}
        doc = dict(base)
        for key, value in values.items():
            doc = with_dotted(doc, key, value, source, f"sweep.axes.{key}")
        try:
            config = config_from_dict(doc, source, str(name))
        except ConfigError as err:
            raise _case_error(err, values, combo, keys) from None
        cases.append(Case(index, "", values, config))
    cases = _with_ids(cases, keys)
    return SweepPlan(
        name=cases[0].config.name,
        source=source,
        base=base,
        axes=axes,
        continuation=continuation,
        cases=tuple(cases),
        chains=_chains(cases, keys),
        cross_mode=cross_mode,
    )


def _sweep_section(section: object, source: str) -> tuple[dict[str, tuple[Any, ...]], bool]:
    if section is None:
        raise ConfigError(source, "sweep", "a mapping with 'axes' (the sweep section)", "nothing")
    if not isinstance(section, Mapping):
        raise ConfigError(source, "sweep", "a mapping with 'axes'", _kind(section))
    for key in section:
        if key not in _SWEEP_KEYS:
            got = f"unknown key {key!r}"
            close = get_close_matches(str(key), _SWEEP_KEYS, n=1)
            if close:
                got += f" (did you mean {close[0]!r}?)"
            expected = f"one of the keys {', '.join(_SWEEP_KEYS)}"
            raise ConfigError(source, f"sweep.{key}", expected, got)
    continuation = section.get("continuation", True)
    if not isinstance(continuation, bool):
        raise ConfigError(source, "sweep.continuation", "true or false", _kind(continuation))
    raw_axes = section.get("axes")
    if not isinstance(raw_axes, Mapping) or not raw_axes:
        got = "nothing" if raw_axes is None else _kind(raw_axes)
        raise ConfigError(source, "sweep.axes", "a non-empty mapping of key -> list", got)
    axes: dict[str, tuple[Any, ...]] = {}
    for key, values in raw_axes.items():
        path = f"sweep.axes.{key}"
        if not isinstance(key, str) or not key or not all(key.split(".")):
            raise ConfigError(source, "sweep.axes", "dotted configuration keys", repr(key))
        if key.split(".")[0] in _FORBIDDEN_AXES:
            raise ConfigError(source, path, "a configuration key other than name", repr(key))
        if not isinstance(values, list) or not values:
            raise ConfigError(source, path, "a non-empty list of values", _kind(values))
        seen: dict[object, int] = {}
        for i, value in enumerate(values):
            if _too_big(value, MAX_VALUE_SIZE):
                expected = f"a value of at most {MAX_VALUE_SIZE} entries, 20 levels deep"
                raise ConfigError(source, f"{path}[{i}]", expected, "a larger nested value")
            identity = _identity(value)
            if identity in seen:
                got = f"{_kind(value)} again (as [{seen[identity]}])"
                raise ConfigError(source, f"{path}[{i}]", "distinct values", got)
            seen[identity] = i
        axes[key] = tuple(values)
    return axes, continuation


def _too_big(value: object, budget: int, depth: int = 20) -> bool:
    """Whether ``value`` has more than ``budget`` entries, nested ones included (shared
    YAML aliases count each time they appear; stops as soon as the budget is spent),
    or is nested more than ``depth`` levels deep."""
    todo = [(value, 0)]
    while todo:
        item, level = todo.pop()
        budget -= 1
        if budget < 0 or level > depth:
            return True
        if isinstance(item, Mapping):
            todo.extend((v, level + 1) for v in [*item.keys(), *item.values()])
        elif isinstance(item, list | tuple):
            todo.extend((v, level + 1) for v in item)
    return False


def _identity(value: object) -> object:
    """A hashable stand-in of an axis value; equal values (``1 == 1.0``) get equal ones."""
    if isinstance(value, Mapping):
        items = sorted(((repr(k), _identity(v)) for k, v in value.items()), key=repr)
        return ("mapping", tuple(items))
    if isinstance(value, list | tuple):
        return ("list", tuple(_identity(v) for v in value))
    try:
        hash(value)
    except TypeError:
        return ("other", repr(value)[:200])
    return value


def _check_axis_key(key: str, value: object, source: str) -> None:
    """ConfigError naming ``sweep.axes.<key>`` when ``key`` is no configuration key."""
    probe = with_dotted({"mode": "swing", "speed": 1.0}, key, value, source, f"sweep.axes.{key}")
    try:
        config_from_dict(probe, source)
    except ConfigError as err:
        if err.got.startswith("unknown key") and (key + ".").startswith(err.key + "."):
            raise ConfigError(source, f"sweep.axes.{key}", err.expected, err.got) from None


def _case_error(
    err: ConfigError, values: dict[str, Any], combo: Sequence[int], keys: list[str]
) -> ConfigError:
    """The error of one case, named after the axis value that caused it if any."""
    unknown = err.got.startswith("unknown key")
    for key, i in zip(keys, combo, strict=True):
        if err.key == key:  # the value itself, or an unknown axis key
            where = f"sweep.axes.{key}" if unknown else f"sweep.axes.{key}[{i}]"
        elif err.key.startswith(key + "."):  # inside a mapping given as axis value
            where = f"sweep.axes.{key}[{i}]{err.key[len(key) :]}"
        elif key.startswith(err.key + ".") and unknown:  # an unknown section on the path
            where = f"sweep.axes.{key}"
        else:
            continue
        return ConfigError(err.source, where, err.expected, err.got)
    case = ", ".join(f"{k}={_text(v)[:40]}" for k, v in values.items())[:200]
    return ConfigError(err.source, err.key, err.expected, f"{err.got} (in the case {case})")


def _with_ids(cases: list[Case], keys: list[str]) -> list[Case]:
    """Cases with readable, unique, stable ids."""
    extra = [k for k in keys if k not in ("mode", "speed")]
    tails = [k.split(".")[-1] for k in extra]
    labels = {
        k: (t if tails.count(t) == 1 else k.replace(".", "-"))
        for k, t in zip(extra, tails, strict=True)
    }
    ids = [case_id(c.config.mode, c.config.speed, c.values, labels) for c in cases]
    seen: dict[str, int] = {}
    for i, name in enumerate(ids):
        seen[name] = seen.get(name, 0) + 1
        if ids.count(name) > 1:
            ids[i] = f"{name}_c{i}"
    return [replace(c, case_id=name) for c, name in zip(cases, ids, strict=True)]


def case_id(mode: str, speed: float, values: Mapping[str, Any], labels: Mapping[str, str]) -> str:
    """``<mode>_v<speed>`` then ``_<label><value>`` for each other axis."""
    parts = [f"{mode}_v{_speed_text(speed)}"]
    for key, label in labels.items():
        value = values[key]
        number = isinstance(value, int | float) and not isinstance(value, bool)
        parts.append(f"{label}{_text(value)}" if number else f"{label}-{_text(value)}")
    return _ID_CHARS.sub("-", "_".join(parts))[:200]


def _speed_text(speed: float) -> str:
    return f"{speed:.2f}" if round(speed, 2) == speed else repr(float(speed))


def _text(value: object) -> str:
    if value is None:
        return "none"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        short = format(value, "g")
        return short if float(short) == value else repr(value)
    if isinstance(value, list | tuple):
        return ",".join(_text(v) for v in value)
    return str(value)


def _kind(value: object) -> str:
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


def _chains(cases: list[Case], keys: list[str]) -> tuple[tuple[int, ...], ...]:
    others = [k for k in keys if k != "speed"]
    groups: dict[str, list[Case]] = {}
    for case in cases:
        label = json.dumps([case.config.mode, *(_jsonable(case.values[k]) for k in others)])
        groups.setdefault(label, []).append(case)
    return tuple(
        tuple(c.index for c in sorted(group, key=lambda c: c.config.speed))
        for group in groups.values()
    )


def _jsonable(value: object) -> Any:
    return json.loads(json.dumps(value, default=str))


# --------------------------------------------------------------------------- worker

_PROBLEMS: OrderedDict[str, Any] = OrderedDict()
_PROBLEM_CACHE_SIZE = 6


def problem_key(config: Config) -> str:
    """Cache key of the NLP of ``config``: everything but the speed (an NLP parameter)."""
    data = config.to_dict()
    data.pop("speed")
    return json.dumps(data, sort_keys=True)


def cached_problem(config: Config) -> Any:
    """The :class:`~armswing.gait.problem.GaitProblem` of ``config``, built once per process."""
    key = problem_key(config)
    if key in _PROBLEMS:
        _PROBLEMS.move_to_end(key)
        return _PROBLEMS[key]
    os.environ.setdefault("OMP_NUM_THREADS", "1")  # before casadi loads MUMPS
    from armswing.gait.problem import GaitProblem

    problem = GaitProblem(config)
    _PROBLEMS[key] = problem
    while len(_PROBLEMS) > _PROBLEM_CACHE_SIZE:
        _PROBLEMS.popitem(last=False)
    return problem


def run_case(spec: Mapping[str, Any]) -> dict[str, Any]:
    """Solve (or refine) one case, write its folder atomically, return its summary row.

    Parameters
    ----------
    spec : Mapping
        ``case_id``, ``values`` (axis values), ``config`` (``Config.to_dict()``),
        ``folder`` (absolute path of the case folder), ``action`` (``"solve"``: the
        configured multi-start plus the warm starts; ``"refine"``: only the warm
        starts, kept when better than the case's existing result) and ``warm`` (list
        of ``{"case_id", "params"}`` neighbour optima).

    Returns
    -------
    dict
        The summary row, plus ``params``: the case's decision vector (or None).
    """
    from armswing.gait.result import load_result
    from armswing.gait.solve import solve

    config = config_from_dict(spec["config"], f"<case {spec['case_id']}>")
    problem = cached_problem(config)
    notice = _compile_notice(spec["case_id"])
    folder = Path(spec["folder"])
    warm = list(spec.get("warm") or [])
    guesses = [w["params"] for w in warm]
    sources = [w["case_id"] for w in warm]
    if spec["action"] == "solve":
        cross = False if spec.get("cross_pass") else None  # the sweep seeds across modes
        result = solve(
            problem, speed=config.speed, initial_guesses=guesses, log=notice, cross_mode=cross
        )
        improved = _warm_won(result)
        meta = {
            "case_id": spec["case_id"],
            "values": spec["values"],
            "warm_from": sources,
            "improved_by_continuation": improved,
            "improved_from": sources[0] if improved and sources else None,
            "refined": False,
        }
    elif spec["action"] == "refine":
        old = load_result(folder)
        meta = read_case_meta(folder, spec["case_id"], spec["values"])
        new = solve(problem, speed=config.speed, starts=0, initial_guesses=guesses, log=notice)
        result, improved = merge_refinement(old, new, sources)
        meta["warm_from"] = [*meta.get("warm_from", []), *sources]
        meta["refined"] = True
        if improved:
            meta["improved_by_continuation"] = True
            meta["improved_from"] = sources[0] if sources else None
    elif spec["action"] == "cross":
        from armswing.gait.search import convert_params

        old = load_result(folder)
        meta = read_case_meta(folder, spec["case_id"], spec["values"])
        seeds = [
            (convert_params(w["params"], w["mode"], config.mode), f"seed:{w['mode']}") for w in warm
        ]
        new = solve(
            problem, speed=config.speed, starts=0, seeds=seeds, cross_mode=False, log=notice
        )
        result, improved = merge_refinement(old, new, sources)
        meta["cross_from"] = sources
        meta["improved_by_cross_mode"] = improved
    else:
        raise ValueError(
            f"unknown action {spec['action']!r}; expected 'solve', 'refine' or 'cross'"
        )
    write_case(folder, result, meta)
    row = case_row(result, meta)
    row["params"] = list(result.params) if result.params else None
    return row


def _compile_notice(case_id: str) -> Callable[[str], None]:
    """A ``log`` for :func:`solve` that prints only the compiled build's notices (a
    library compiling), on stderr, naming the case."""

    def log(line: str) -> None:
        if line.startswith(("compiling", "another process is compiling")):
            print(f"{case_id}: {line}", file=sys.stderr, flush=True)

    return log


def _warm_won(result: Any) -> bool:
    """Whether a warm start gave the result and beat every generated start."""
    if not result.success or result.best_start < 0:
        return False
    if result.starts[result.best_start].origin != "warm":
        return False
    cold = [s.criterion for s in result.starts if s.origin != "warm" and s.success]
    return not cold or _better(result.criterion, min(cold))


def _better(new: float, old: float) -> bool:
    return new < old - _RELATIVE_GAIN * abs(old)


def merge_refinement(old: Any, new: Any, sources: Sequence[str]) -> tuple[Any, bool]:
    """``old`` with the starts of ``new`` appended; ``new``'s gait if it is better."""
    offset = len(old.starts)
    starts = [*old.starts, *(replace(s, index=offset + s.index) for s in new.starts)]
    total = old.solve_time_total_s + new.solve_time_total_s
    if old.success:
        improved = new.success and _better(new.criterion, old.criterion)
    elif new.success:
        improved = True
    else:
        improved = bool(new.params) and new.max_violation < old.max_violation
    good = sum(s.success for s in starts)
    counted = f"best of {good} feasible starts (of {len(starts)})"
    if not improved:
        message = counted if old.success else old.message
        return replace(old, starts=starts, solve_time_total_s=total, message=message), False
    message = counted if new.success else new.message
    message += f"; the warm start from {', '.join(sources)} improved on {old.criterion:.6g}"
    merged = replace(
        new,
        starts=starts,
        best_start=offset + new.best_start,
        solve_time_total_s=total,
        message=message,
    )
    return merged, True


def write_case(folder: Path, result: Any, meta: Mapping[str, Any]) -> None:
    """Write ``result.json``, ``trajectory.csv`` and ``case.json`` into ``folder`` atomically."""

    def fill(tmp: Path) -> None:
        atomic_write_json(tmp / "result.json", result.to_dict())
        atomic_write_text(tmp / "trajectory.csv", result.csv_text())
        atomic_write_json(tmp / "case.json", _jsonable(dict(meta)))

    atomic_write_folder(folder, fill, force=True)


def read_case_meta(folder: Path, case_id: str, values: Mapping[str, Any]) -> dict[str, Any]:
    """``case.json`` of a case folder; a finished case's defaults when it is missing."""
    path = Path(folder) / "case.json"
    if path.is_file():
        return _checked_meta(path)
    return {
        "case_id": case_id,
        "values": dict(values),
        "warm_from": [],
        "improved_by_continuation": False,
        "improved_from": None,
        "refined": True,
    }


#: the entries of case.json and their types
_META_TYPES: dict[str, tuple[type, ...]] = {
    "case_id": (str,),
    "values": (dict,),
    "warm_from": (list,),
    "improved_by_continuation": (bool,),
    "improved_from": (str, type(None)),
    "refined": (bool,),
}


def _checked_meta(path: Path) -> dict[str, Any]:
    """``case.json`` read and checked (ResultFileError, a ValueError, when malformed)."""
    from armswing.gait.result_file import ResultFileError, describe, read_result_document

    meta = read_result_document(path)
    if "case_id" not in meta:
        raise ResultFileError(str(path), "case_id", "a case id (the key is required)", "nothing")
    for key, kinds in _META_TYPES.items():
        if key in meta and not isinstance(meta[key], kinds):
            expected = " or ".join("null" if k is type(None) else k.__name__ for k in kinds)
            raise ResultFileError(str(path), key, expected, describe(meta[key]))
    if not all(isinstance(w, str) for w in meta.get("warm_from", [])):
        raise ResultFileError(str(path), "warm_from", "a list of case ids")
    return meta


def case_row(result: Any, meta: Mapping[str, Any]) -> dict[str, Any]:
    """Summary row of a solved case (extra axis values come from ``meta["values"]``)."""
    values = dict(meta.get("values", {}))
    best = result.starts[result.best_start] if 0 <= result.best_start < len(result.starts) else None
    criterion, arms = _finite(result.criterion), _finite(result.criterion_arms)
    share = 100.0 * arms / criterion if criterion and arms is not None else None
    row = {"case_id": meta["case_id"], "mode": result.mode, "speed": float(result.speed)}
    row.update({k: v for k, v in values.items() if k not in ("mode", "speed")})
    row.update(
        criterion=criterion,
        criterion_arms=arms,
        arms_share_pct=share,
        step_length=_finite(result.step_length),
        period=_finite(result.period),
        success=bool(result.success),
        max_violation=_finite(result.max_violation),
        solve_time_total_s=_finite(result.solve_time_total_s),
        starts=len(result.starts),
        best_origin=best.origin if best else None,
        warm_from=list(meta.get("warm_from", [])),
        improved_by_continuation=bool(meta.get("improved_by_continuation", False)),
        improved_from=meta.get("improved_from"),
        improved_by_cross_mode=bool(meta.get("improved_by_cross_mode", False)),
        distinct_optima=len(result.optima) if result.optima else None,
        best_share=(result.search or {}).get("best_share"),
        arm_excursion=arm_excursion(result),
        status=result.status,
        error=None if result.success else result.message,
    )
    return row


def arm_excursion(result: Any) -> float | None:
    """rad, the largest ``|q_arm - q_trunk|`` along a 9-link gait's optimized instants
    (None for bound or without a trajectory)."""
    traj = np.asarray(result.trajectory, dtype=float)
    if result.n != 8 or traj.ndim != 2 or traj.shape[0] == 0:
        return None
    return float(np.max(np.abs(traj[:, 6:8] - traj[:, [2]])))


def _finite(value: object) -> float | None:
    if value is None:
        return None
    x = float(value)  # type: ignore[arg-type]
    return x if math.isfinite(x) else None


# --------------------------------------------------------------------------- executors


def default_workers() -> int:
    """The number of cores this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


def init_worker(parent: int | None = None) -> None:
    """Process-pool initializer: one OpenMP thread, Ctrl-C left to the parent, and no
    life after the sweep: the worker ends at once when the process ``parent`` (the
    sweep's) is gone, killed or not, so it never writes a case for a dead sweep."""
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    if parent is not None:
        threading.Thread(target=_end_with, args=(parent,), daemon=True).start()


def _end_with(parent: int) -> None:
    """Wait for process ``parent`` to end, then end this process (no cleanup, no writes)."""
    try:
        fd = os.pidfd_open(parent)
    except (AttributeError, OSError):  # no pidfd here: poll
        fd = None
    if fd is not None:
        select.select([fd], [], [])
    else:
        while True:
            try:
                os.kill(parent, 0)
            except ProcessLookupError:
                break
            except PermissionError:
                pass
            time.sleep(0.5)
    os._exit(EXIT_PARENT_GONE)


#: exit status of a worker whose sweep process ended before it
EXIT_PARENT_GONE = 143


def process_pool(workers: int | None = None) -> ProcessPoolExecutor:
    """A process pool of ``workers`` fresh processes (forkserver where available)."""
    methods = multiprocessing.get_all_start_methods()
    context = multiprocessing.get_context("forkserver" if "forkserver" in methods else "spawn")
    return ProcessPoolExecutor(
        max_workers=workers or default_workers(),
        mp_context=context,
        initializer=init_worker,
        initargs=(os.getpid(),),
    )


class InlineExecutor(Executor):
    """Runs each task in the calling process at submission (debugging, tests)."""

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> Future:
        future: Future = Future()
        try:
            future.set_result(fn(*args, **kwargs))
        except Exception as exc:
            future.set_exception(exc)
        return future


def _terminate(executor: Executor) -> None:
    """Stop a process pool now: its workers are killed, its queue dropped."""
    # ProcessPoolExecutor has no public way to stop running tasks before Python 3.14
    processes = dict(getattr(executor, "_processes", None) or {})
    for process in processes.values():
        if process.is_alive():
            process.terminate()
    executor.shutdown(wait=False, cancel_futures=True)
    for process in processes.values():
        process.join(timeout=5)


# --------------------------------------------------------------------------- run


@dataclass(frozen=True)
class SweepEvent:
    """Progress of a sweep: ``begin``, one ``task`` per finished task, ``end``."""

    kind: str
    done: int
    total: int
    case_id: str = ""
    action: str = ""
    row: dict[str, Any] | None = None
    message: str = ""


@dataclass
class SweepOutcome:
    """What a sweep run left in its folder."""

    folder: Path
    rows: list[dict[str, Any]]
    complete: bool
    resumed: list[str] = field(default_factory=list)

    @property
    def failed(self) -> list[dict[str, Any]]:
        """Rows of the cases without a feasible optimum (crashed ones included)."""
        return [r for r in self.rows if r.get("status") != "pending" and not r.get("success")]

    @property
    def pending(self) -> list[dict[str, Any]]:
        """Rows of the cases not run yet."""
        return [r for r in self.rows if r.get("status") == "pending"]

    @property
    def all_succeeded(self) -> bool:
        """Every case finished with a feasible optimum."""
        return self.complete and not self.failed and not self.pending


@dataclass
class _Task:
    index: int
    action: str  # "solve", "refine" or "cross"
    spec: dict[str, Any]


# case states: todo -> solving -> forward -> refining -> final (-> crossing -> final in the
# cross-mode pass); crashed when a solve raised
_BUSY = ("solving", "refining", "crossing")


class _Run:
    """The state of one sweep run: case states, rows, optima; the summary files."""

    def __init__(self, plan: SweepPlan, out: Path) -> None:
        self.plan = plan
        self.out = out
        n = len(plan.cases)
        self.state = ["todo"] * n
        self.rows: list[dict[str, Any]] = [self._pending_row(c) for c in plan.cases]
        self.params: list[list[float] | None] = [None] * n
        self.refined = [False] * n
        self.resumed: list[str] = []
        self.last = {ch[-1] for ch in plan.chains}
        self.cross_groups = _cross_groups(plan)
        self.crossed = [not any(i in g for g in self.cross_groups) for i in range(n)]

    # ---------------------------------------------------------------- rows
    def _pending_row(self, case: Case) -> dict[str, Any]:
        row: dict[str, Any] = dict.fromkeys(self.plan.columns())
        row.update(case_id=case.case_id, mode=case.config.mode, speed=case.config.speed)
        row.update({k: case.values[k] for k in self.plan.extra_axes})
        row.update(status="pending", warm_from=[], improved_by_continuation=False)
        return row

    def _row(self, case: Case, row: Mapping[str, Any]) -> dict[str, Any]:
        full = self._pending_row(case)
        full.update({k: row[k] for k in self.plan.columns() if k in row})
        return full

    def folder(self, case: Case) -> Path:
        return self.out / "cases" / case.case_id

    # ---------------------------------------------------------------- resume
    def load_existing(self) -> None:
        """Take every case whose folder holds a ``result.json`` as solved."""
        from armswing.gait.result_file import (
            ResultFileError,
            read_result_document,
            result_from_document,
        )

        for case in self.plan.cases:
            folder = self.folder(case)
            path = folder / "result.json"
            if not path.is_file():
                continue
            try:
                data = read_result_document(path)
                result = result_from_document(data, str(path))
                meta = read_case_meta(folder, case.case_id, case.values)
            except ResultFileError as err:
                raise SweepError(f"{err}; remove that case folder or use --force") from None
            _check_same_config(path, data.get("config") or {}, case.config)
            i = case.index
            self.rows[i] = self._row(case, case_row(result, meta))
            self.params[i] = list(result.params) if result.params else None
            self.refined[i] = bool(meta.get("refined", True))
            self.crossed[i] = self.crossed[i] or "cross_from" in meta
            done = self.refined[i] or not self.plan.continuation
            self.state[i] = "final" if done else "forward"
            self.resumed.append(case.case_id)

    # ---------------------------------------------------------------- scheduling
    def ready(self) -> list[_Task]:
        """Tasks whose inputs are all known (at most one per chain with continuation)."""
        tasks: list[_Task] = []
        for chain in self.plan.chains:
            if not self.plan.continuation:
                tasks += [self._task(i, "solve", None) for i in chain if self.state[i] == "todo"]
                continue
            if any(self.state[i] in _BUSY for i in chain):
                continue
            todo = [p for p, i in enumerate(chain) if self.state[i] == "todo"]
            if todo:  # forward pass: from the nearest feasible slower case
                pos = todo[0]
                tasks.append(self._task(chain[pos], "solve", self._warm(chain[:pos][::-1])))
                continue
            for pos in reversed(range(len(chain))):  # backward pass, fastest first
                i = chain[pos]
                if self.state[i] != "forward":
                    continue
                upper = self._warm(chain[pos + 1 :])
                if upper is None:
                    self.state[i] = "final"
                    continue
                tasks.append(self._task(i, "refine", upper))
                break
        if not tasks and all(s in ("final", "crashed") for s in self.state):
            tasks = self._cross_tasks()
        return tasks

    def _cross_tasks(self) -> list[_Task]:
        """The cross-mode pass: once every chain is through, each case not yet
        crossed starts from the other modes' optima of its group."""
        tasks = []
        for group in self.cross_groups:
            for i in group:
                if self.crossed[i] or self.state[i] != "final":
                    continue
                others = [j for j in group if j != i and self._warm([j]) is not None]
                if not others:
                    self.crossed[i] = True
                    continue
                task = self._task(i, "cross", None)
                task.spec["warm"] = [
                    {"case_id": self.plan.cases[j].case_id, "params": self.params[j],
                     "mode": self.plan.cases[j].config.mode}
                    for j in others
                ]  # fmt: skip
                tasks.append(task)
        return tasks

    def _warm(self, candidates: Iterable[int]) -> int | None:
        """The first of ``candidates`` with a feasible optimum."""
        for j in candidates:
            if self.params[j] is not None and self.rows[j].get("success"):
                return j
        return None

    def _task(self, i: int, action: str, warm: int | None) -> _Task:
        case = self.plan.cases[i]
        spec = {
            "case_id": case.case_id,
            "values": _jsonable(case.values),
            "config": case.config.to_dict(),
            "folder": str(self.folder(case)),
            "action": action,
            "cross_pass": bool(self.cross_groups),
            "warm": []
            if warm is None
            else [{"case_id": self.plan.cases[warm].case_id, "params": self.params[warm]}],
        }
        return _Task(i, action, spec)

    def start(self, task: _Task) -> None:
        busy = {"solve": "solving", "refine": "refining", "cross": "crossing"}
        self.state[task.index] = busy[task.action]

    def unstart(self, task: _Task) -> None:
        """Back to the state before ``start`` (a task cancelled or to be retried)."""
        if self.state[task.index] in _BUSY:
            before = {"solve": "todo", "refine": "forward", "cross": "final"}
            self.state[task.index] = before[task.action]

    def remaining(self) -> int:
        """Tasks still to run (an upper estimate: a refinement may turn out unneeded)."""
        count = sum(s in ("todo", *_BUSY) for s in self.state)
        if self.plan.continuation:
            count += sum(
                s in ("todo", "solving", "forward") and i not in self.last and not self.refined[i]
                for i, s in enumerate(self.state)
            )
        count += sum(not c for c in self.crossed) - sum(s == "crossing" for s in self.state)
        return count

    # ---------------------------------------------------------------- outcomes
    def finished(self, task: _Task, row: dict[str, Any]) -> dict[str, Any]:
        i = task.index
        self.params[i] = row.pop("params", None)
        self.rows[i] = self._row(self.plan.cases[i], row)
        if task.action == "refine":
            self.refined[i] = True
        if task.action == "cross":
            self.crossed[i] = True
        done = task.action in ("refine", "cross") or not self.plan.continuation
        self.state[i] = "final" if done else "forward"
        return self.rows[i]

    def crashed(self, task: _Task, exc: BaseException) -> dict[str, Any]:
        i = task.index
        case = self.plan.cases[i]
        reason = _one_line(f"{type(exc).__name__}: {exc}")
        text = "".join(traceback.format_exception(type(exc), exc, exc.__traceback__))
        atomic_write_text(self.out / "errors" / f"{case.case_id}.{task.action}.txt", text)
        if task.action == "cross":  # the case's result stays
            self.state[i], self.crossed[i] = "final", True
            self.rows[i]["error"] = f"cross-mode pass failed: {reason}"
        elif task.action == "refine":  # the forward result stays
            self.state[i] = "final"
            self.rows[i]["error"] = f"continuation pass failed: {reason}"
        else:
            self.state[i] = "crashed"
            self.rows[i] = self._pending_row(case)
            self.rows[i].update(success=False, status="crashed", error=reason)
        return self.rows[i]

    def complete(self) -> bool:
        return all(s in ("final", "crashed") for s in self.state) and all(self.crossed)

    def write_summary(self) -> None:
        """``summary.csv`` and ``summary.json``, atomically."""
        rows = self.rows
        for group in self.cross_groups:
            _mark_nesting([rows[i] for i in group], self.plan.cases[group[0]].config)
        document = {
            "name": self.plan.name,
            "source": self.plan.source,
            "axes": {k: list(v) for k, v in self.plan.axes.items()},
            "extra_axes": self.plan.extra_axes,
            "continuation": self.plan.continuation,
            "cross_mode": bool(self.cross_groups),
            "complete": self.complete(),
            "counts": case_counts(rows),
            "columns": self.plan.columns(),
            "cases": rows,
        }
        atomic_write_json(self.out / "summary.json", _jsonable(document))
        atomic_write_text(self.out / "summary.csv", summary_csv(rows, self.plan.columns()))


class _Loop:
    """Submits ready tasks, collects outcomes, replaces a broken executor."""

    def __init__(
        self,
        run: _Run,
        executor: Executor,
        own: bool,
        make_executor: Callable[[], Executor] | None,
        runner: Callable[[dict[str, Any]], dict[str, Any]],
        notify: Callable[[SweepEvent], None],
        max_tasks: int | None,
    ) -> None:
        self.run, self.executor, self.own = run, executor, own
        self.make_executor, self.runner, self.notify = make_executor, runner, notify
        self.max_tasks = max_tasks
        self.running: dict[Future, _Task] = {}
        self.suspects: list[_Task] = []  # in flight when a pool broke: re-run one at a time
        self.submitted = 0
        self.done = 0
        self.stopped = False

    def go(self) -> None:
        while True:
            refused = self._submit()
            if not self.running and not refused:
                return
            broken: list[_Task] = []
            if self.running and not refused:
                finished, _ = wait(list(self.running), return_when=FIRST_COMPLETED)
                broken = self._collect(finished)
            if broken or refused:
                self._recover(broken, refused)

    def _submit(self) -> list[_Task]:
        """Submit the ready tasks; those refused by a broken executor are returned."""
        if self.stopped:
            return []
        if self.suspects:
            tasks = [self.suspects.pop(0)] if not self.running else []
        else:
            tasks = self.run.ready()
        for k, task in enumerate(tasks):
            if self.max_tasks is not None and self.submitted >= self.max_tasks:
                self.stopped = True
                return []
            self.run.start(task)
            try:
                future = self.executor.submit(self.runner, task.spec)
            except BrokenExecutor:
                return tasks[k:]
            self.running[future] = task
            self.submitted += 1
        return []

    def _collect(self, futures: Iterable[Future]) -> list[_Task]:
        """Record finished futures; the tasks whose executor broke are returned."""
        broken: list[_Task] = []
        for future in sorted(futures, key=lambda f: self.running[f].index):
            task = self.running.pop(future)
            try:
                row = future.result()
            except BrokenExecutor:
                broken.append(task)
                continue
            except Exception as exc:
                row = self.run.crashed(task, exc)
            else:
                row = self.run.finished(task, dict(row))
            self._report(task, row)
        return broken

    def _report(self, task: _Task, row: dict[str, Any]) -> None:
        self.run.write_summary()
        self.done += 1
        case = self.run.plan.cases[task.index]
        total = self.done + self.run.remaining()
        self.notify(SweepEvent("task", self.done, total, case.case_id, task.action, row))

    def _recover(self, broken: list[_Task], refused: list[_Task]) -> None:
        """After a broken pool: its one task failed, or its several tasks re-run alone.

        ``broken`` were running when the executor broke, ``refused`` never started
        (they are simply handed out again).
        """
        wait(list(self.running), timeout=60)  # the other futures of a broken pool fail too
        broken += self._collect([f for f in self.running if f.done()])
        broken += list(self.running.values())  # never finished: retried as well
        self.running.clear()
        for task in refused:
            self.run.unstart(task)
        if len(broken) == 1 or (broken and self.make_executor is None):
            reason = "the worker process died" if len(broken) == 1 else "the executor broke"
            for task in broken:
                self._report(task, self.run.crashed(task, BrokenExecutor(reason)))
        else:
            self.suspects.extend(broken)  # still busy: ready() does not hand them out
        if self.own:
            self.executor.shutdown(wait=False, cancel_futures=True)
        if self.make_executor is None:
            self.stopped = True
            return
        self.executor = self.make_executor()
        self.own = True

    def interrupt(self) -> None:
        """Ctrl-C: keep what finished, drop the queue, stop owned workers."""
        self._collect([f for f in self.running if f.done() and not f.cancelled()])
        for future in self.running:
            future.cancel()
        if self.own:
            _terminate(self.executor)
        for task in [*self.running.values(), *self.suspects]:
            self.run.unstart(task)

    def close(self) -> None:
        if self.own:
            self.executor.shutdown(wait=True)
        for task in self.suspects:
            self.run.unstart(task)


def _cross_groups(plan: SweepPlan) -> list[tuple[int, ...]]:
    """Cases that differ only by arm mode (empty when the sweep has one mode or
    ``sweep.cross_mode`` is false)."""
    if not plan.cross_mode:
        return []
    others = [k for k in plan.axes if k != "mode"]
    groups: dict[str, list[int]] = {}
    for case in plan.cases:
        label = json.dumps([_jsonable(case.values.get(k)) for k in others], default=str)
        groups.setdefault(label, []).append(case.index)
    return [tuple(g) for g in groups.values() if len(g) > 1]


#: relative slack of the nesting check (swing no dearer than held)
NESTING_SLACK = 1e-6


def _mark_nesting(rows: Sequence[dict[str, Any]], config: Config) -> None:
    """Set the ``nesting`` column of a group's swing row: ``"holds"``, ``"fails"``
    (swing dearer than a held gait whose arms stay within θ_max), or None where it
    does not apply (no successful held gait within θ_max, or no swing gait)."""
    by_mode = {r.get("mode"): r for r in rows}
    swing, held = by_mode.get("swing"), by_mode.get("held")
    if swing is None:
        return
    swing["nesting"] = None
    if held is None or not held.get("success") or not swing.get("success"):
        return
    excursion = held.get("arm_excursion")
    if excursion is None or excursion > config.arms.theta_max:
        return
    dearer = swing["criterion"] > held["criterion"] * (1 + NESTING_SLACK)
    swing["nesting"] = "fails" if dearer else "holds"


def case_counts(rows: Sequence[Mapping[str, Any]]) -> dict[str, int]:
    """``cases``, ``succeeded``, ``failed`` and ``pending`` of summary rows."""
    pending = sum(r.get("status") == "pending" for r in rows)
    succeeded = sum(bool(r.get("success")) for r in rows)
    return {
        "cases": len(rows),
        "succeeded": succeeded,
        "failed": len(rows) - succeeded - pending,
        "pending": pending,
    }


def summary_csv(rows: Sequence[Mapping[str, Any]], columns: Sequence[str]) -> str:
    """The summary table as CSV (empty cells for missing values, lists joined by ';')."""
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(columns)
    for row in rows:
        writer.writerow([_cell(row.get(c)) for c in columns])
    return buf.getvalue()


def _cell(value: object) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, list | tuple):
        return ";".join(_cell(v) for v in value)
    return str(value)


def _one_line(text: str) -> str:
    return " ".join(text.split())[:300]


def _check_same_config(path: Path, stored: Mapping[str, Any], config: Config) -> None:
    """SweepError when a stored case was computed with other settings than planned."""
    ignored = ("name", "output")
    planned = {k: v for k, v in _jsonable(config.to_dict()).items() if k not in ignored}
    found = {k: v for k, v in stored.items() if k not in ignored}
    difference = _first_difference(planned, found, "")
    if difference is not None:
        raise SweepError(
            f"{path} was computed with other settings ({difference}); "
            "use --force to start over or --out for another folder"
        )


def _first_difference(a: object, b: object, prefix: str) -> str | None:
    if isinstance(a, Mapping) and isinstance(b, Mapping):
        for key in sorted(set(a) | set(b)):
            path = f"{prefix}.{key}" if prefix else str(key)
            if key not in a or key not in b:
                return f"{path} only in one of them"
            found = _first_difference(a[key], b[key], path)
            if found is not None:
                return found
        return None
    return None if a == b else f"{prefix}: planned {a!r}, found {b!r}"


def _prepare_folder(out: Path, plan: SweepPlan, resume: bool, force: bool) -> None:
    if resume and force:
        raise SweepError("--resume and --force exclude each other")
    try:
        check_output_path(out, whole=False)
    except OutputFolderError as err:
        raise SweepError(str(err)) from None
    if out.exists() and not out.is_dir():
        raise SweepError(f"{out} exists and is not a folder")
    used = out.is_dir() and any(out.iterdir())
    sweep_folder = (out / "sweep.json").is_file() or (out / "cases").is_dir()
    if used and not sweep_folder:
        raise SweepError(f"{out} is not empty and holds no sweep; choose another --out")
    if used and not (resume or force):
        raise SweepError(f"{out} exists; use --resume to continue it or --force to start over")
    if used and force:
        for name in ("cases", "errors", "figures"):
            shutil.rmtree(out / name, ignore_errors=True)
        for name in ("summary.csv", "summary.json", "sweep.json"):
            (out / name).unlink(missing_ok=True)
    cases = out / "cases"
    if cases.is_dir():  # temporary folders of writes cut short
        for stale in cases.glob(".*"):
            shutil.rmtree(stale, ignore_errors=True)
    atomic_write_json(out / "sweep.json", plan.to_dict())


def run_sweep(
    plan: SweepPlan,
    out: str | os.PathLike[str],
    *,
    executor: Executor | None = None,
    make_executor: Callable[[], Executor] | None = None,
    workers: int | None = None,
    resume: bool = False,
    force: bool = False,
    progress: Callable[[SweepEvent], None] | None = None,
    max_tasks: int | None = None,
    runner: Callable[[dict[str, Any]], dict[str, Any]] = run_case,
) -> SweepOutcome:
    """Run the cases of ``plan`` and write the sweep folder ``out``.

    Parameters
    ----------
    plan : SweepPlan
        The validated sweep.
    out : path
        Sweep folder: ``sweep.json``, ``summary.csv``, ``summary.json``, ``cases/``,
        ``errors/`` (tracebacks of crashed tasks).
    executor : Executor, optional
        Where the tasks run, e.g. a Dask ``Client.get_executor()``; not shut down here.
    make_executor : callable, optional
        Makes an executor: the one used when ``executor`` is None (then owned and shut
        down here), and the replacement of a broken one. Default: a
        :func:`process_pool` of ``workers`` processes when ``executor`` is None.
    workers : int, optional
        Size of the default process pool (default: the core count).
    resume : bool
        Keep the cases whose folder already holds a ``result.json``.
    force : bool
        Clear an existing sweep folder first.
    progress : callable, optional
        Called with each :class:`SweepEvent`.
    max_tasks : int, optional
        Submit at most this many tasks, then stop (the rest stay pending).
    runner : callable
        The task function (:func:`run_case`); picklable for process pools.

    Raises
    ------
    SweepError
        When the folder exists without ``resume``/``force``, or a stored case was
        computed with other settings.
    KeyboardInterrupt
        Re-raised after the summary of the finished cases is written.
    """
    out = Path(out).absolute()
    _prepare_folder(out, plan, resume, force)
    run = _Run(plan, out)
    if resume:
        run.load_existing()
    run.write_summary()
    if executor is None and make_executor is None:

        def make_executor() -> Executor:
            return process_pool(workers)

    own = executor is None
    current = make_executor() if executor is None else executor  # type: ignore[misc]
    notify = progress or (lambda event: None)
    begin = f"{len(run.resumed)} of {len(plan.cases)} cases already done"
    notify(SweepEvent("begin", 0, run.remaining(), message=begin))
    loop = _Loop(run, current, own, make_executor, runner, notify, max_tasks)
    try:
        loop.go()
    except KeyboardInterrupt:
        loop.interrupt()
        run.write_summary()
        raise
    loop.close()
    run.write_summary()
    notify(SweepEvent("end", loop.done, loop.done + run.remaining()))
    return SweepOutcome(out, list(run.rows), run.complete(), list(run.resumed))


# --------------------------------------------------------------------------- reading


def load_summary(folder: str | os.PathLike[str]) -> dict[str, Any]:
    """The ``summary.json`` document of a sweep folder.

    Raises
    ------
    SweepError
        When the folder holds no readable ``summary.json``.
    """
    path = Path(folder) / "summary.json"
    try:
        data = json.loads(path.read_text("utf-8"))
    except FileNotFoundError:
        raise SweepError(f"{folder} is not a sweep folder (no summary.json)") from None
    except (OSError, ValueError, RecursionError) as err:
        raise SweepError(f"{path}: unreadable ({_one_line(str(err))[:120]})") from None
    if not isinstance(data, dict) or not isinstance(data.get("cases"), list):
        raise SweepError(f"{path}: not a sweep summary")
    for i, row in enumerate(data["cases"]):
        if not isinstance(row, dict) or not isinstance(row.get("case_id"), str):
            raise SweepError(f"{path}: cases[{i}]: expected a row with a case_id")
        problem = _row_problem(row)
        if problem:
            raise SweepError(f"{path}: cases[{i}].{problem}")
    if not isinstance(data.get("columns", []), list):
        raise SweepError(f"{path}: columns: expected a list of column names")
    extra = data.get("extra_axes", [])
    if not isinstance(extra, list) or not all(isinstance(k, str) for k in extra):
        raise SweepError(f"{path}: extra_axes: expected a list of axis keys")
    if not isinstance(data.get("axes", {}), dict):
        raise SweepError(f"{path}: axes: expected a mapping of axis values")
    return data


#: summary columns holding numbers (or null)
_NUMBER_COLUMNS = ("criterion", "criterion_arms", "arms_share_pct", "step_length", "period",
                   "max_violation", "solve_time_total_s")  # fmt: skip


def _row_problem(row: Mapping[str, Any]) -> str:
    """What is wrong with a summary row ("" when nothing)."""
    if not isinstance(row.get("mode"), str):
        return f"mode: expected a mode name, got {_kind(row.get('mode'))}"
    speed = row.get("speed")
    if isinstance(speed, bool) or not isinstance(speed, int | float) or not math.isfinite(speed):
        return f"speed: expected a number, got {_kind(speed)}"
    if not isinstance(row.get("success"), bool | type(None)):
        return f"success: expected true, false or null, got {_kind(row.get('success'))}"
    for key in _NUMBER_COLUMNS:
        value = row.get(key)
        if value is not None and (isinstance(value, bool) or not isinstance(value, int | float)):
            return f"{key}: expected a number or null, got {_kind(value)}"
    return ""
