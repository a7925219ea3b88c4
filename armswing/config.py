"""Run configuration: typed, validated settings of one gait optimization.

A configuration is a YAML mapping whose keys are the field names of :class:`Config`
and of its sections; ``configs/swing_0.8.yaml`` writes out every key with its
default. :func:`load_config` is total: it returns a valid :class:`Config` or raises
:class:`ConfigError`, whose one-line message names the source, the dotted key path,
what was expected and what was found, e.g.
``configs/x.yaml: limits.friction: expected a number > 0, got -1``.

An empty section (``limits:`` with nothing under it) means "all defaults".
"""

from __future__ import annotations

import math
import numbers
import os
import re
from collections.abc import Callable, Mapping
from dataclasses import MISSING, dataclass, field, fields
from difflib import get_close_matches
from pathlib import Path, PurePosixPath, PureWindowsPath
from typing import Any, ClassVar, Literal, NoReturn

import yaml
from yaml.constructor import ConstructorError
from yaml.error import MarkedYAMLError
from yaml.reader import ReaderError

from armswing.model.parameters import BipedParameters

__all__ = [
    "Arms",
    "Config",
    "ConfigError",
    "Grid",
    "IpoptOptions",
    "Limits",
    "Output",
    "Solver",
    "Verify",
    "apply_overrides",
    "config_from_dict",
    "load_config",
]

Mode = Literal["swing", "held", "bound"]
Quadrature = Literal["simpson", "trapezoid"]
Build = Literal["sx", "map", "compiled"]
IpoptValue = str | int | float | bool
Check = Callable[[Any, str], Any]

MODES: tuple[str, ...] = ("swing", "held", "bound")
QUADRATURES: tuple[str, ...] = ("simpson", "trapezoid")
BUILDS: tuple[str, ...] = ("sx", "map", "compiled")
Search = Literal["quick", "thorough"]
SEARCHES: tuple[str, ...] = ("quick", "thorough")

#: largest configuration or sweep file read (the shipped ones are ~5 kB)
MAX_FILE_BYTES = 2**20
#: largest grid (instants per step) and count (starts, refinements, simulated steps):
#: far beyond any use, small enough that nothing is built before the check
MAX_SAMPLES, MAX_COUNT = 2001, 10_000

_INIT = "<init>"  # source of errors raised while constructing dataclasses directly
_NAME_RE = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]*")
_NAME_MAX = 128
_OPTION_RE = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_RESERVED_IPOPT = {
    "tol": "solver.tol",
    "max_iter": "solver.max_iter",
    "max_wall_time": "solver.max_wall_time",
}


# --------------------------------------------------------------------------- errors


class ConfigError(Exception):
    """An invalid configuration: where, what was expected and what was found.

    Attributes
    ----------
    source : str
        File path, or ``"<dict>"``, ``"<overrides>"``, ``"<init>"`` for in-memory input.
    key : str
        Dotted key path such as ``"limits.friction"``; ``""`` for the whole document.
    expected : str
        What a valid value looks like.
    got : str
        What was found (``""`` when not applicable).
    """

    def __init__(self, source: str, key: str, expected: str, got: str = "") -> None:
        self.source = source
        self.key = key
        self.expected = expected
        self.got = got
        parts = [_clip(str(source), 200)]
        if key:
            parts.append(_clip(str(key), 120))
        parts.append(f"expected {expected}" + (f", got {got}" if got else ""))
        super().__init__(_one_line(": ".join(parts)))

    def __reduce__(self) -> tuple[Any, ...]:
        return (type(self), (self.source, self.key, self.expected, self.got))


def _clip(text: str, size: int) -> str:
    return text if len(text) <= size else text[: size - 3] + "..."


def _one_line(text: str) -> str:
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


def _describe(value: object) -> str:
    """Short, safe, one-line description of a configuration value."""
    try:
        if value is None:
            return "null"
        if isinstance(value, bool):
            return ("true" if value else "false") + " (a boolean)"
        if isinstance(value, int):
            bits = abs(value).bit_length()
            if bits > 256:
                return f"an integer of about {int(bits * math.log10(2)) + 1} digits"
            return str(value)
        if isinstance(value, float):
            return repr(value) + ("" if math.isfinite(value) else " (not finite)")
        if isinstance(value, str):
            return repr(value[:40]) + ("..." if len(value) > 40 else "") + " (a string)"
        if isinstance(value, Mapping):
            return "a mapping"
        if isinstance(value, list | tuple):
            return f"a list of length {len(value)}"
        if isinstance(value, set | frozenset):
            return "a set"
        if isinstance(value, bytes | bytearray):
            return "binary data"
        return f"a value of type {type(value).__name__}"
    except Exception:
        return "an unprintable value"


def _fail(key: str, expected: str, value: object) -> NoReturn:
    raise ConfigError(_INIT, key, expected, _describe(value))


def _join(prefix: str, name: object) -> str:
    return f"{prefix}.{name}" if prefix else str(name)


# --------------------------------------------------------------------------- checks


def _finite(value: object) -> float | None:
    """The value as a finite float, or None (bools and strings are not numbers)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        return None
    try:
        x = float(value)
    except Exception:  # OverflowError for huge ints, anything from exotic Real types
        return None
    return x if math.isfinite(x) else None


def _number(expected: str, ok: Callable[[float], bool], *, allow_none: bool = False) -> Check:
    def check(value: object, key: str) -> float | None:
        if value is None and allow_none:
            return None
        x = _finite(value)
        if x is None or not ok(x):
            got = _describe(value)
            if isinstance(value, str) and _finite_text(value):
                got += "; write numbers unquoted"
            raise ConfigError(_INIT, key, expected, got)
        return x

    return check


def _finite_text(text: str) -> bool:
    try:
        return math.isfinite(float(text))
    except (ValueError, OverflowError):
        return False


def _integer(minimum: int, maximum: int) -> Check:
    expected = f"an integer >= {minimum} and <= {maximum}"

    def check(value: object, key: str) -> int:
        if isinstance(value, bool) or not isinstance(value, numbers.Integral):
            _fail(key, expected, value)
        number = int(value)
        if not minimum <= number <= maximum:
            _fail(key, expected, value)
        return number

    return check


def _optional_integer(minimum: int, maximum: int) -> Check:
    expected = f"an integer >= {minimum} and <= {maximum}, or null"

    def check(value: object, key: str) -> int | None:
        if value is None:
            return None
        if (
            isinstance(value, bool)
            or not isinstance(value, numbers.Integral)
            or not minimum <= int(value) <= maximum
        ):
            _fail(key, expected, value)
        return int(value)

    return check


def _choice(options: tuple[str, ...]) -> Check:
    expected = "one of " + ", ".join(repr(o) for o in options)

    def check(value: object, key: str) -> str:
        if not isinstance(value, str) or value not in options:
            _fail(key, expected, value)
        return options[options.index(value)]

    return check


def _boolean(value: object, key: str) -> bool:
    if not isinstance(value, bool):
        _fail(key, "true or false", value)
    return value


def _pair(value: object, key: str) -> tuple[float, float]:
    expected = "a list [lower, upper] of 2 finite numbers with lower < upper"
    if not isinstance(value, list | tuple) or len(value) != 2:
        _fail(key, expected, value)
    bounds = []
    for i, item in enumerate(value):
        x = _finite(item)
        if x is None:
            _fail(f"{key}[{i}]", "a finite number", item)
        bounds.append(x)
    lower, upper = bounds
    if not lower < upper:
        raise ConfigError(_INIT, key, expected, f"[{lower!r}, {upper!r}]")
    return lower, upper


def _name(value: object, key: str) -> str:
    expected = (
        f"a folder name of at most {_NAME_MAX} letters, digits, '.', '_' or '-', "
        "starting with a letter or digit, without '..'"
    )
    if (
        not isinstance(value, str)
        or len(value) > _NAME_MAX
        or _NAME_RE.fullmatch(value) is None
        or ".." in value
    ):
        _fail(key, expected, value)
    return value


def _folder(value: object, key: str) -> str:
    expected = "a relative folder path, not starting with '~', without '..' components"
    if not isinstance(value, str) or not value.strip() or "\x00" in value:
        _fail(key, expected, value)
    windows = PureWindowsPath(value)
    if (
        PurePosixPath(value).is_absolute()
        or windows.is_absolute()
        or windows.drive
        or value.startswith(("/", "\\", "~"))
        or ".." in re.split(r"[\\/]", value)
    ):
        _fail(key, expected, value)
    return value


_positive = _number("a number > 0", lambda x: x > 0)
_non_negative = _number("a number >= 0", lambda x: x >= 0)


# --------------------------------------------------------------------------- sections


class IpoptOptions(dict[str, IpoptValue]):
    """Read-only dict of raw IPOPT options (hashable, picklable, a real ``dict``).

    It can be handed to CasADi as is, e.g. ``{"ipopt": dict(cfg.solver.ipopt)}``.
    """

    __slots__ = ()

    def _read_only(self, *args: object, **kwargs: object) -> NoReturn:
        raise TypeError("IpoptOptions is read-only; build a new configuration instead")

    __setitem__ = __delitem__ = __ior__ = _read_only
    clear = pop = popitem = setdefault = update = _read_only

    def __hash__(self) -> int:  # type: ignore[override]
        return hash(frozenset(self.items()))

    def __reduce__(self) -> tuple[Any, ...]:
        return (type(self), (dict(self),))

    def __repr__(self) -> str:
        return f"IpoptOptions({dict.__repr__(self)})"


def _ipopt(value: object, key: str) -> IpoptOptions:
    if value is None:
        value = {}
    if not isinstance(value, Mapping):
        _fail(key, "a mapping of IPOPT option names to values", value)
    options: dict[str, IpoptValue] = {}
    for name, item in value.items():
        if not isinstance(name, str) or _OPTION_RE.fullmatch(name) is None:
            raise ConfigError(
                _INIT,
                key,
                "IPOPT option names made of letters, digits and '_'",
                _describe(name) + " as a key",
            )
        path = f"{key}.{name}"
        if name in _RESERVED_IPOPT:
            raise ConfigError(
                _INIT, path, f"no {name!r} here (set {_RESERVED_IPOPT[name]} instead)", repr(name)
            )
        if isinstance(item, bool | str):
            options[name] = item
        elif isinstance(item, numbers.Integral):
            options[name] = int(item)
        else:
            x = _finite(item)
            if x is None:
                _fail(path, "a string, an integer, a finite number or a boolean", item)
            options[name] = x
    if options:  # IPOPT's word on names, types and values, before any compile or solve
        from armswing.ipopt_options import IpoptOptionError, check_options

        try:
            options = check_options(options)  # type: ignore[assignment]
        except IpoptOptionError as err:
            where = f"{key}.{err.name}" if err.name in options else key
            raise ConfigError(_INIT, where, err.expected, err.got) from None
    return IpoptOptions(options)


def _model(value: object, key: str) -> BipedParameters:
    """BipedParameters from overrides shaped like ``BipedParameters.to_dict()``."""
    raw = value.to_dict() if isinstance(value, BipedParameters) else value
    if raw is None:
        raw = {}
    if not isinstance(raw, Mapping):
        _fail(key, "a mapping of model parameter sections", raw)
    defaults = BipedParameters().to_dict()
    clean: dict[str, Any] = {}
    for section, entries in raw.items():
        path = _check_key(section, key, defaults)
        if not isinstance(defaults[section], Mapping):  # gravity
            clean[section] = _positive(entries, path)
            continue
        if entries is None:
            entries = {}
        if not isinstance(entries, Mapping):
            _fail(path, f"a mapping of {section} parameters", entries)
        clean[section] = {
            name: _positive(number, _check_key(name, path, defaults[section]))
            for name, number in entries.items()
        }
    try:
        return BipedParameters.from_dict(clean)
    except Exception as err:
        raise ConfigError(_INIT, key, "valid model parameters", _one_line(str(err))) from None


def _check_key(name: object, prefix: str, allowed: Mapping[str, Any] | list[str]) -> str:
    """Dotted path of ``name`` under ``prefix``; ConfigError when it is not allowed."""
    if not isinstance(name, str):
        raise ConfigError(_INIT, prefix, "string keys", _describe(name) + " as a key")
    path = _join(prefix, name)
    if name not in allowed:
        names = list(allowed)
        got = f"unknown key {_clip(name, 40)!r}"
        close = get_close_matches(name[:100], names, n=1)
        if close:
            got += f" (did you mean {close[0]!r}?)"
        raise ConfigError(_INIT, path, "one of the keys " + ", ".join(names), got)
    return path


def _section(cls: type[_Section]) -> Check:
    def check(value: object, key: str) -> _Section:
        if isinstance(value, cls):
            return value
        return _build(cls, value, key)

    return check


def _build(cls: type[_Section], raw: object, key: str) -> Any:
    """An instance of ``cls`` from a mapping, checking keys before values."""
    if raw is None:
        raw = {}
    if not isinstance(raw, Mapping):
        _fail(key, f"a mapping ({cls.__name__} settings)", raw)
    names = [f.name for f in fields(cls)]  # type: ignore[arg-type]
    for name in raw:
        _check_key(name, key, names)
    for f in fields(cls):  # type: ignore[arg-type]
        if f.default is MISSING and f.default_factory is MISSING and f.name not in raw:
            raise ConfigError(
                _INIT, _join(key, f.name), cls._CHECK_TEXT.get(f.name, "a value"), "nothing"
            )
    return cls(**raw)


class _Section:
    """Validation and ``to_dict`` shared by the configuration dataclasses."""

    _KEY: ClassVar[str] = ""
    _CHECKS: ClassVar[dict[str, Check]] = {}
    _CHECK_TEXT: ClassVar[dict[str, str]] = {}

    def __post_init__(self) -> None:
        for f in fields(self):  # type: ignore[arg-type]
            value = getattr(self, f.name)
            checked = self._CHECKS[f.name](value, _join(self._KEY, f.name))
            if checked is not value:
                object.__setattr__(self, f.name, checked)
        self._check_together()

    def _check_together(self) -> None:
        """Checks involving several fields (none by default)."""

    def to_dict(self) -> dict[str, Any]:
        """Plain nested dict with every value filled in (JSON-serializable)."""
        return {f.name: _plain(getattr(self, f.name)) for f in fields(self)}  # type: ignore[arg-type]


def _plain(value: object) -> Any:
    if isinstance(value, _Section | BipedParameters):
        return value.to_dict()
    if isinstance(value, tuple):
        return [_plain(v) for v in value]
    if isinstance(value, Mapping):
        return {k: _plain(v) for k, v in value.items()}
    return value


@dataclass(frozen=True, kw_only=True)
class Limits(_Section):
    """Physical and kinematic limits imposed on the gait."""

    friction: float = 0.7
    """μ (dimensionless), Coulomb friction coefficient between stance foot and ground; > 0."""
    torque_max: float = 150.0
    """N·m, bound on |torque| at every actuated joint, arms included; > 0."""
    velocity_max: float = 10.0
    """rad/s, bound on |relative rate| of joints 1-6; > 0."""
    ankle_range: tuple[float, float] = (-0.7, 0.7)
    """rad, (lower, upper) ankle dorsiflexion, foot angle - tibia angle."""
    knee_range: tuple[float, float] = (0.0, 2.2)
    """rad, (lower, upper) knee flexion, femur angle - tibia angle."""
    hip_range: tuple[float, float] = (-0.8, 1.6)
    """rad, (lower, upper) hip flexion, femur angle - trunk angle."""
    knee_min_impact: float = 0.01
    """rad, κ_min: knee flexion just before impact (T-) must be >= this; in [0, π)."""
    impulse_cop: bool = True
    """Keep the centre of pressure of the impact impulse inside the foot."""
    landing_descent: bool = True
    """Physical validity (docs/model.md, A7): the swing heel and toe come *down*
    onto the ground at ``T-`` (vertical velocity <= 0). Without it the optimum's
    foot rises through the ground just before the planned impact."""
    landing_speed_min: float = 0.01
    """m/s, with ``landing_descent``: the swing heel and toe come down at least this
    fast at ``T-``; >= 0. At 0 the optimum lands one of them tangentially, and the
    touchdown time of a perturbed step then moves like the square root of the
    perturbation (the return map of such a gait is not differentiable)."""
    clearance_tol: float | None = 1.0e-5
    """m, physical validity (A7): a gait is a success only if its swing heel and toe
    stay above ``-clearance_tol`` everywhere strictly inside the step, judged on the
    dense grid; > 0, or None (YAML null) to judge clearance by
    ``solver.feasibility_tol`` like every other constraint."""
    step_length_min: float = 0.05
    """m, least step length; >= 0."""
    step_length_max: float = 1.2
    """m, greatest step length; > step_length_min."""

    _KEY: ClassVar[str] = "limits"
    _CHECKS: ClassVar[dict[str, Check]] = {
        "friction": _positive,
        "torque_max": _positive,
        "velocity_max": _positive,
        "ankle_range": _pair,
        "knee_range": _pair,
        "hip_range": _pair,
        "knee_min_impact": _number("a number in [0, pi)", lambda x: 0 <= x < math.pi),
        "impulse_cop": _boolean,
        "landing_descent": _boolean,
        "landing_speed_min": _non_negative,
        "clearance_tol": _number("a number > 0, or null", lambda x: x > 0, allow_none=True),
        "step_length_min": _non_negative,
        "step_length_max": _positive,
    }

    def _check_together(self) -> None:
        if not self.step_length_max > self.step_length_min:
            raise ConfigError(
                _INIT,
                "limits.step_length_max",
                f"a number > limits.step_length_min ({self.step_length_min!r})",
                repr(self.step_length_max),
            )
        if self.knee_min_impact > self.knee_range[1]:
            raise ConfigError(
                _INIT,
                "limits.knee_min_impact",
                f"a number <= the upper knee_range bound ({self.knee_range[1]!r})",
                repr(self.knee_min_impact),
            )


@dataclass(frozen=True, kw_only=True)
class Arms(_Section):
    """Arm constraints of the swing and held modes (unused in bound mode)."""

    theta_max: float = math.pi / 3
    """rad, swing mode: |q_arm - q_trunk| <= theta_max; in (0, π]. Default 60°."""
    held_epsilon: float | None = 0.04
    """rad/s, held mode: |dq_arm+ - dq_trunk+| <= held_epsilon after impact; > 0, or
    None (YAML null) for no bound."""

    _KEY: ClassVar[str] = "arms"
    _CHECKS: ClassVar[dict[str, Check]] = {
        "theta_max": _number("a number in (0, pi]", lambda x: 0 < x <= math.pi),
        "held_epsilon": _number(
            "a number > 0, or null for no bound", lambda x: x > 0, allow_none=True
        ),
    }


@dataclass(frozen=True, kw_only=True)
class Grid(_Section):
    """Time discretization of the step."""

    samples: int = 51
    """Number of time samples over the step; >= 5, odd for Simpson quadrature."""
    quadrature: Quadrature = "simpson"
    """Integration rule of the cost: ``"simpson"`` or ``"trapezoid"``."""
    clearance_factor: int | None = None
    """The swing sole's clearance is also constrained at ``clearance_factor - 1``
    instants inside every interval (positions only, cheap); >= 1 (1: only at the
    constraint instants, as the paper). None (YAML null): 2 on grids of 41 instants
    or more, else enough for 160 clearance intervals over the step (8 at 21)."""

    _KEY: ClassVar[str] = "grid"
    _CHECKS: ClassVar[dict[str, Check]] = {
        "samples": _integer(5, MAX_SAMPLES),
        "quadrature": _choice(QUADRATURES),
        "clearance_factor": _optional_integer(1, 100),
    }

    def _check_together(self) -> None:
        if self.quadrature == "simpson" and self.samples % 2 == 0:
            raise ConfigError(
                _INIT,
                "grid.samples",
                "an odd integer >= 5 (simpson quadrature needs an even number of intervals)",
                str(self.samples),
            )


@dataclass(frozen=True, kw_only=True)
class Solver(_Section):
    """IPOPT and multi-start settings."""

    starts: int = 8
    """Number of multi-start initial guesses; >= 1."""
    seed: int = 0
    """Seed of the random start perturbations; >= 0."""
    spread: float = 0.1
    """Scale of the random start perturbations (rad, rad/s, m as applicable); >= 0."""
    max_iter: int = 1000
    """IPOPT max_iter per start; >= 1."""
    tol: float = 1.0e-8
    """IPOPT tol; > 0."""
    max_wall_time: float = 120.0
    """s, IPOPT max_wall_time per start; > 0."""
    feasibility_tol: float = 1.0e-3
    """Largest constraint violation, in each constraint's own unit (N, m, rad, …),
    on the grid ten times denser than the optimized one, of a result still called
    feasible; > 0. Between the optimized instants a binding constraint overshoots by
    ~1e-4 at 51 instants."""
    screen_samples: int | None = 11
    """Instants of the screening grid. Every generated start is first solved on
    this coarser grid (a few times cheaper per iteration), and only the ``refine``
    best distinct optima found there are solved again on the full grid, starting
    where they ended; warm starts go to the full grid directly. ``None`` (YAML
    null), or a value >= ``grid.samples``, solves every start on the full grid only.
    >= 5, odd for Simpson quadrature."""
    refine: int = 2
    """Number of the best distinct screened optima re-solved on the full grid; >= 1."""
    search: Search = "quick"
    """How hard to look for the best gait (docs/usage.md, "The search"): ``"quick"``
    (``starts`` starts, ``refine`` refinements) or ``"thorough"`` (4 x ``starts``,
    at least 4 refinements, and the other arm modes' optima as extra starts)."""
    build: Build = "compiled"
    """NLP construction: ``"sx"`` (every instant inlined into one SX graph),
    ``"map"`` (one per-instant kernel mapped over the instants, MX graph) or
    ``"compiled"`` (the mapped NLP compiled to C once and cached on disk; the
    fastest per solve; falls back to ``"sx"`` with a warning without a C compiler)."""
    ipopt: IpoptOptions = field(default_factory=IpoptOptions)
    """Raw IPOPT options (name -> str/int/float/bool), checked against IPOPT's own
    option table (name, type, range) and tried on a tiny problem when the
    configuration is read (:mod:`armswing.ipopt_options`); options that read or write
    files or load libraries are refused; tol, max_iter and max_wall_time belong to
    the fields above instead."""

    _KEY: ClassVar[str] = "solver"
    _CHECKS: ClassVar[dict[str, Check]] = {
        "starts": _integer(1, MAX_COUNT),
        "seed": _integer(0, 2**63 - 1),
        "spread": _non_negative,
        "max_iter": _integer(1, 2**31 - 1),
        "tol": _positive,
        "max_wall_time": _positive,
        "feasibility_tol": _positive,
        "screen_samples": _optional_integer(5, MAX_SAMPLES),
        "refine": _integer(1, MAX_COUNT),
        "search": _choice(SEARCHES),
        "build": _choice(BUILDS),
        "ipopt": _ipopt,
    }


@dataclass(frozen=True, kw_only=True)
class Paths(_Section):
    """The family of joint paths (docs/parametrization.md, :mod:`armswing.gait.paths`)."""

    family: str | None = None
    """``"quartic"`` (the paper's 4th-order polynomials) or ``"bspline"`` (the
    quartic plus B-spline corrections that keep its five boundary values). None
    (YAML null, the default): the quartic when ``knots`` is 0 and ``degree`` 4,
    else ``"bspline"``."""
    knots: int = 0
    """Evenly spaced interior knots ``K`` of the B-spline corrections; 0 to 63."""
    degree: int = 4
    """Degree of the B-spline corrections; 4 to 7 (``K + degree - 4`` corrections
    per joint)."""
    span_intervals: int = 8
    """At least this many grid intervals per knot span: ``grid.samples`` is raised
    to ``span_intervals (K + 1) + 1`` (made odd) when it is smaller; 1 to 100."""
    ladder: bool = False
    """Solve up the ladder: the quartic first, then K = 1, 3, 7, … (each knot set
    holding the previous one) and finally ``knots``, each from the previous optimum."""

    _KEY: ClassVar[str] = "paths"
    _CHECKS: ClassVar[dict[str, Check]] = {
        "family": lambda v, k: None if v is None else _choice(("quartic", "bspline"))(v, k),
        "knots": _integer(0, 63),
        "degree": _integer(4, 7),
        "span_intervals": _integer(1, 100),
        "ladder": _boolean,
    }

    def _check_together(self) -> None:
        plain = self.knots == 0 and self.degree == 4
        if self.family == "quartic" and not plain:
            raise ConfigError(
                _INIT,
                "paths.family",
                "'bspline' or null (the quartic has no knots and degree 4)",
                f"'quartic' with knots {self.knots}, degree {self.degree}",
            )


@dataclass(frozen=True, kw_only=True)
class Verify(_Section):
    """Closed-loop simulation check of an optimized gait."""

    steps: int = 10
    """Number of steps simulated; >= 1."""
    kp: float = 400.0
    """1/s², proportional gain of the computed-torque controller; >= 0."""
    kd: float = 40.0
    """1/s, derivative gain; >= 0."""
    dense_factor: int = 20
    """Simulation output samples per optimization sample; >= 1."""
    tube: float = 0.05
    """Allowed state error (rad, rad/s scaled) around the optimized trajectory; > 0."""
    rtol: float = 1.0e-9
    """Relative tolerance of the integrator; > 0."""
    atol: float = 1.0e-9
    """Absolute tolerance of the integrator; > 0."""
    early_contact_tol: float = 0.005
    """Fraction of the period by which a simulated step's first contact of the swing
    heel or toe may come before the planned impact and still pass; >= 0."""

    _KEY: ClassVar[str] = "verify"
    _CHECKS: ClassVar[dict[str, Check]] = {
        "steps": _integer(1, MAX_COUNT),
        "kp": _non_negative,
        "kd": _non_negative,
        "dense_factor": _integer(1, 1000),
        "tube": _positive,
        "rtol": _positive,
        "atol": _positive,
        "early_contact_tol": _non_negative,
    }


@dataclass(frozen=True, kw_only=True)
class Output(_Section):
    """Where and what to write."""

    folder: str = "results"
    """Relative folder of the results (a run goes to ``folder/name``); no ``..``."""
    plots: bool = True
    """Write plots next to the numerical results."""

    _KEY: ClassVar[str] = "output"
    _CHECKS: ClassVar[dict[str, Check]] = {"folder": _folder, "plots": _boolean}


_MODE_CHECK = _choice(MODES)


@dataclass(frozen=True, kw_only=True)
class Config(_Section):
    """One gait optimization: mode, speed, model and every numerical setting."""

    name: str = "config"
    """Run name (a folder name): letters, digits, '.', '_', '-'; defaults to the file stem."""
    mode: Mode
    """``"swing"`` (free arms), ``"held"`` (arms held to the trunk) or ``"bound"``
    (arms merged into the trunk)."""
    speed: float
    """m/s, average walking speed; in (0, 5]."""
    model: BipedParameters = field(default_factory=BipedParameters)
    """Physical parameters (Table 1), overridden section by section."""
    limits: Limits = field(default_factory=Limits)
    """Physical and kinematic limits."""
    arms: Arms = field(default_factory=Arms)
    """Arm constraints (swing and held modes)."""
    grid: Grid = field(default_factory=Grid)
    """Time discretization."""
    solver: Solver = field(default_factory=Solver)
    """IPOPT and multi-start settings."""
    verify: Verify = field(default_factory=Verify)
    """Simulation check settings."""
    paths: Paths = field(default_factory=Paths)
    """Family of joint paths (the paper's quartic by default)."""
    output: Output = field(default_factory=Output)
    """Output settings."""

    _KEY: ClassVar[str] = ""
    _CHECKS: ClassVar[dict[str, Check]] = {
        "name": _name,
        "mode": _MODE_CHECK,
        "speed": _number("a number in (0, 5]", lambda x: 0 < x <= 5),
        "model": _model,
        "limits": _section(Limits),
        "arms": _section(Arms),
        "grid": _section(Grid),
        "solver": _section(Solver),
        "verify": _section(Verify),
        "paths": _section(Paths),
        "output": _section(Output),
    }
    _CHECK_TEXT: ClassVar[dict[str, str]] = {
        "mode": "one of 'swing', 'held', 'bound' (required)",
        "speed": "a number in (0, 5] (required)",
    }

    def _check_together(self) -> None:
        screen = self.solver.screen_samples
        if (
            screen is not None
            and screen < self.grid.samples
            and self.grid.quadrature == "simpson"
            and screen % 2 == 0
        ):
            raise ConfigError(
                _INIT,
                "solver.screen_samples",
                "an odd integer >= 5, or null (the screening grid uses the simpson "
                "quadrature of grid.quadrature)",
                str(screen),
            )

    @property
    def n(self) -> int:
        """Number of generalized coordinates: 6 in bound mode, 8 otherwise."""
        return 6 if self.mode == "bound" else 8


# --------------------------------------------------------------------------- loading


def config_from_dict(
    data: Mapping[str, Any], source: str = "<dict>", default_name: str = "config"
) -> Config:
    """Validate a nested mapping (shaped like the YAML file) into a :class:`Config`.

    Parameters
    ----------
    data : Mapping
        Top-level configuration; ``name`` defaults to ``default_name``.
    source : str
        Named in error messages.
    default_name : str
        Run name used when ``data`` has no ``name``.

    Raises
    ------
    ConfigError
        On any invalid, unknown or missing entry.
    """
    try:
        if not isinstance(data, Mapping):
            _fail("", "a mapping", data)
        if "name" not in data:
            data = {"name": default_name, **data}
        return _build(Config, data, "")
    except ConfigError as err:
        raise ConfigError(source, err.key, err.expected, err.got) from None
    except RecursionError:
        raise ConfigError(source, "", "a less deeply nested document", "") from None


def load_config(
    path: str | os.PathLike[str], overrides: Mapping[str, object] | None = None
) -> Config:
    """Read, parse (``yaml.safe_load``) and validate a YAML configuration file.

    Parameters
    ----------
    path : str or os.PathLike
        The YAML file; its stem is the default ``name``.
    overrides : Mapping, optional
        Dotted key paths to values, e.g. ``{"speed": 0.9, "solver.starts": 2}``,
        set before validation.

    Raises
    ------
    ConfigError
        For a missing or unreadable file, non-UTF-8 bytes, invalid YAML, tags such as
        ``!!python/object``, or invalid content. No other exception escapes.
    """
    source, data = read_yaml_mapping(path)
    if overrides:
        data = _with_overrides(data, overrides, source)
    return config_from_dict(data, source, Path(source).stem)


def read_yaml_mapping(path: str | os.PathLike[str]) -> tuple[str, dict[str, Any]]:
    """``(source, mapping)`` of a YAML file read with the safe loader.

    Raises
    ------
    ConfigError
        For a missing or unreadable file, non-UTF-8 bytes, invalid YAML, tags such as
        ``!!python/object``, or a document that is not a mapping.
    """
    if not isinstance(path, str | os.PathLike):
        raise ConfigError("<path>", "", "a file path", _describe(path))
    try:
        source = os.fspath(path)
    except Exception:
        source = None
    if not isinstance(source, str):
        raise ConfigError("<path>", "", "a file path (str)", _describe(source))
    file = Path(source)
    try:
        exists, is_dir = file.is_file(), file.is_dir()
    except (OSError, ValueError):
        exists, is_dir = False, False
    if not exists:
        raise ConfigError(
            source, "", "an existing YAML file", "a directory" if is_dir else "no such file"
        )
    try:
        size = file.stat().st_size
        if size > MAX_FILE_BYTES:  # YAML is parsed in Python: about 10 s per MB
            raise ConfigError(
                source, "", f"a file under {MAX_FILE_BYTES >> 20} MB", f"{size} bytes"
            )
        raw = file.read_bytes()
    except OSError as err:
        raise ConfigError(
            source, "", "a readable file", err.strerror or type(err).__name__
        ) from None
    data = _parse_yaml(raw, source)
    if data is None:
        raise ConfigError(source, "", "a mapping", "an empty document")
    if not isinstance(data, Mapping):
        raise ConfigError(source, "", "a mapping", _describe(data))
    return source, dict(data)


def apply_overrides(config: Config, overrides: Mapping[str, object]) -> Config:
    """A re-validated copy of ``config`` with dotted key paths set.

    Example: ``apply_overrides(cfg, {"limits.friction": 0.5, "solver.ipopt.print_level": 0})``.
    A value replaces the whole entry (a mapping given for a section replaces it).

    Raises
    ------
    ConfigError
        On an unknown key path or an invalid value (source ``"<overrides>"``).
    """
    data = _with_overrides(config.to_dict(), overrides, "<overrides>")
    return config_from_dict(data, "<overrides>", config.name)


class _SafeLoader(yaml.SafeLoader):
    """PyYAML's safe loader, reading ``1e-8`` as a number as YAML 1.2 does."""


_SafeLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"),
)


def _parse_yaml(raw: bytes, source: str) -> object:
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as err:
        raise ConfigError(
            source, "", "UTF-8 text", f"an invalid byte at offset {err.start}"
        ) from None
    try:
        return yaml.load(text, Loader=_SafeLoader)  # a SafeLoader: no Python objects
    except ConstructorError as err:
        problem = str(err.problem or "")
        where = _where(err)
        if "could not determine a constructor" in problem:
            kind = "python object" if "python/" in problem else "custom"
            raise ConfigError(
                source,
                "",
                f"plain YAML data ({kind} tags such as !!python/object are not allowed)",
                _clip(problem.replace("could not determine a constructor for ", ""), 120) + where,
            ) from None
        raise ConfigError(source, "", "valid YAML", _clip(problem, 120) + where) from None
    except yaml.YAMLError as err:
        raise ConfigError(source, "", "valid YAML", _yaml_problem(err, text)) from None
    except RecursionError:
        raise ConfigError(source, "", "YAML nested less deeply", "too deep nesting") from None
    except Exception as err:  # constructors raise e.g. ValueError for a bad date or a huge int
        got = _clip(f"{type(err).__name__}: {err}", 160)
        raise ConfigError(source, "", "valid YAML values", got) from None


def _where(err: MarkedYAMLError) -> str:
    mark = err.problem_mark or err.context_mark
    return f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""


def _yaml_problem(err: yaml.YAMLError, text: str) -> str:
    if isinstance(err, MarkedYAMLError):
        return _clip(str(err.problem or err.context or "a syntax error"), 120) + _where(err)
    if isinstance(err, ReaderError):
        line = text.count("\n", 0, err.position) + 1
        return f"{_clip(str(err.reason), 80)} (character {err.character!r}) at line {line}"
    return _clip(str(err), 160)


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
