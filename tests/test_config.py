"""Tests of armswing.config: shipped configs, error cases and total-loader properties."""

from __future__ import annotations

import copy
import json
import math
import pickle
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from armswing.config import (
    Config,
    ConfigError,
    Limits,
    apply_overrides,
    config_from_dict,
    load_config,
)
from armswing.model.parameters import BipedParameters

CONFIGS = Path(__file__).resolve().parents[1] / "configs"
SHIPPED = {mode: CONFIGS / f"{mode}_0.8.yaml" for mode in ("swing", "held", "bound")}
PROPERTY = settings(
    max_examples=150,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)


def shipped_dict(mode: str = "swing") -> dict:
    return yaml.safe_load(SHIPPED[mode].read_text(encoding="utf-8"))


def write(tmp_path: Path, text: str | bytes, name: str = "case.yaml") -> Path:
    path = tmp_path / name
    path.write_bytes(text.encode("utf-8") if isinstance(text, str) else text)
    return path


def load_text(tmp_path: Path, text: str | bytes) -> Config:
    return load_config(write(tmp_path, text))


def dump(data: object) -> str:
    return yaml.safe_dump(data, sort_keys=False)


# --------------------------------------------------------------------------- shipped configs


@pytest.mark.parametrize("mode", ["swing", "held", "bound"])
def test_shipped_config_loads_with_defaults(mode: str) -> None:
    cfg = load_config(SHIPPED[mode])
    assert cfg.mode == mode
    assert cfg.name == f"{mode}_0.8"
    assert cfg.speed == 0.8
    assert cfg.n == (6 if mode == "bound" else 8)
    assert cfg.model == BipedParameters()
    # every key written out equals the default of a minimal config
    minimal = config_from_dict({"mode": mode, "speed": 0.8, "name": cfg.name})
    assert cfg == minimal
    assert cfg.limits.friction == 0.7
    assert cfg.limits.knee_range == (0.0, 2.2)
    assert cfg.arms.theta_max == pytest.approx(math.pi / 3)
    assert cfg.arms.held_epsilon == 0.04
    assert cfg.grid.samples == 51 and cfg.grid.quadrature == "simpson"
    assert cfg.solver.tol == 1.0e-8 and cfg.solver.build == "compiled"
    assert dict(cfg.solver.ipopt) == {}
    assert cfg.output.folder == "results" and cfg.output.plots is True


@pytest.mark.parametrize("mode", ["swing", "held", "bound"])
def test_shipped_config_writes_every_key(mode: str) -> None:
    cfg = load_config(SHIPPED[mode])
    assert shipped_dict(mode) == json.loads(json.dumps(cfg.to_dict()))


def test_bound_mode_parameters() -> None:
    cfg = load_config(SHIPPED["bound"])
    trunk = cfg.model.bound_trunk()
    assert cfg.n == 6
    assert trunk.mass == pytest.approx(24.97 + 2 * 2.15)
    assert trunk.length == cfg.model.trunk.length
    assert cfg.model.total_mass == pytest.approx(2 * (0.678 + 2.188 + 5.025) + 24.97 + 2 * 2.15)


@pytest.mark.parametrize("mode", ["swing", "held", "bound"])
def test_to_dict_round_trip(mode: str) -> None:
    cfg = load_config(SHIPPED[mode])
    data = cfg.to_dict()
    json.dumps(data, allow_nan=False)
    assert config_from_dict(data) == cfg
    assert config_from_dict(json.loads(json.dumps(data))) == cfg
    assert pickle.loads(pickle.dumps(cfg)) == cfg
    assert copy.deepcopy(cfg) == cfg
    assert hash(cfg) == hash(config_from_dict(data))


def test_minimal_dict_defaults_and_name() -> None:
    cfg = config_from_dict({"mode": "held", "speed": 1})
    assert cfg.name == "config" and isinstance(cfg.speed, float)
    assert config_from_dict({"mode": "held", "speed": 1}, default_name="abc").name == "abc"


def test_file_stem_is_default_name(tmp_path: Path) -> None:
    path = write(tmp_path, "mode: swing\nspeed: 0.5\n", "my_run.yaml")
    assert load_config(path).name == "my_run"


def test_overrides(tmp_path: Path) -> None:
    path = write(tmp_path, "mode: swing\nspeed: 0.5\nlimits: {friction: 0.6}\n")
    cfg = load_config(
        path,
        {
            "speed": 0.9,
            "limits.friction": 0.5,
            "solver.starts": 2,
            "solver.ipopt.print_level": 0,
            "model.trunk.mass": 30,
            "arms.held_epsilon": None,
        },
    )
    assert cfg.speed == 0.9 and cfg.limits.friction == 0.5 and cfg.solver.starts == 2
    assert cfg.solver.ipopt == {"print_level": 0} and cfg.model.trunk.mass == 30.0
    assert cfg.arms.held_epsilon is None
    again = apply_overrides(cfg, {"grid.samples": 21, "grid.quadrature": "trapezoid"})
    assert again.grid.samples == 21 and again.solver.ipopt == {"print_level": 0}
    assert again.model.trunk.mass == 30.0
    with pytest.raises(ConfigError) as err:
        apply_overrides(cfg, {"limits.frictoin": 1.0})
    assert err.value.key == "limits.frictoin"
    assert "friction" in str(err.value)
    with pytest.raises(ConfigError) as err:
        apply_overrides(cfg, {"speed.x": 1.0})
    assert err.value.key == "speed"
    with pytest.raises(ConfigError) as err:
        load_config(path, {"solver.starts": 0})
    assert err.value.key == "solver.starts" and err.value.source == str(path)


def test_frozen_and_validated_construction() -> None:
    cfg = config_from_dict({"mode": "swing", "speed": 0.8})
    with pytest.raises(AttributeError):
        cfg.speed = 1.0  # type: ignore[misc]
    with pytest.raises(TypeError):
        cfg.solver.ipopt["print_level"] = 0  # type: ignore[index]
    with pytest.raises(ConfigError) as err:
        Limits(friction=0.0)
    assert err.value.key == "limits.friction"


def test_error_message_format(tmp_path: Path) -> None:
    path = write(tmp_path, "mode: swing\nspeed: 0.8\nlimits:\n  friction: -1\n")
    with pytest.raises(ConfigError) as err:
        load_config(path)
    assert str(err.value) == f"{path}: limits.friction: expected a number > 0, got -1"
    assert err.value.source == str(path)
    assert err.value.key == "limits.friction"
    assert err.value.expected == "a number > 0"
    assert pickle.loads(pickle.dumps(err.value)).key == "limits.friction"


# --------------------------------------------------------------------------- bad cases

BASE = "mode: swing\nspeed: 0.8\n"
HUGE_INT = "1" + "0" * 400

BAD_CASES = {
    "unknown top-level key": (BASE + "colour: red\n", "colour"),
    "unknown nested key": (BASE + "limits:\n  frction: 0.5\n", "limits.frction"),
    "unknown model section": (BASE + "model:\n  head: {mass: 1.0}\n", "model.head"),
    "unknown model field": (BASE + "model:\n  trunk: {mas: 1.0}\n", "model.trunk.mas"),
    "model value <= 0": (BASE + "model:\n  trunk: {mass: 0}\n", "model.trunk.mass"),
    "gravity <= 0": (BASE + "model:\n  gravity: -9.81\n", "model.gravity"),
    "wrong type string": (BASE + "limits:\n  torque_max: '150'\n", "limits.torque_max"),
    "wrong type bool": (BASE + "limits:\n  torque_max: true\n", "limits.torque_max"),
    "bool as int": (BASE + "solver:\n  starts: true\n", "solver.starts"),
    "float as int": (BASE + "grid:\n  samples: 51.0\n", "grid.samples"),
    "number as bool": (BASE + "output:\n  plots: 1\n", "output.plots"),
    "negative speed": ("mode: swing\nspeed: -0.8\n", "speed"),
    "speed too high": ("mode: swing\nspeed: 5.5\n", "speed"),
    "speed string": ("mode: swing\nspeed: '0.8'\n", "speed"),
    "friction zero": (BASE + "limits:\n  friction: 0\n", "limits.friction"),
    "friction negative": (BASE + "limits:\n  friction: -0.1\n", "limits.friction"),
    "theta_max zero": (BASE + "arms:\n  theta_max: 0\n", "arms.theta_max"),
    "theta_max 3.5": (BASE + "arms:\n  theta_max: 3.5\n", "arms.theta_max"),
    "held_epsilon zero": (BASE + "arms:\n  held_epsilon: 0.0\n", "arms.held_epsilon"),
    "samples < 5": (BASE + "grid:\n  samples: 3\n", "grid.samples"),
    "even samples simpson": (BASE + "grid:\n  samples: 50\n", "grid.samples"),
    "unknown quadrature": (BASE + "grid:\n  quadrature: gauss\n", "grid.quadrature"),
    "unknown build": (BASE + "solver:\n  build: llvm\n", "solver.build"),
    "unknown mode": ("mode: flap\nspeed: 0.8\n", "mode"),
    "missing mode": ("speed: 0.8\n", "mode"),
    "missing speed": ("mode: held\n", "speed"),
    "nan": (BASE + "limits:\n  friction: .nan\n", "limits.friction"),
    "inf": (BASE + "verify:\n  tube: .inf\n", "verify.tube"),
    "huge float 1e400": (BASE + "solver:\n  tol: 1.0e+400\n", "solver.tol"),
    "huge text 1e400": (BASE + "solver:\n  tol: 1e400\n", "solver.tol"),
    "huge int": (BASE + f"solver:\n  tol: {HUGE_INT}\n", "solver.tol"),
    "list for mapping": (BASE + "limits: [0.7, 150.0]\n", "limits"),
    "mapping for list": (BASE + "limits:\n  knee_range: {lo: 0.0, hi: 2.2}\n", "limits.knee_range"),
    "range of 3": (BASE + "limits:\n  hip_range: [0.0, 1.0, 2.0]\n", "limits.hip_range"),
    "range reversed": (BASE + "limits:\n  ankle_range: [0.7, -0.7]\n", "limits.ankle_range"),
    "range item nan": (BASE + "limits:\n  ankle_range: [.nan, 0.7]\n", "limits.ankle_range[0]"),
    "knee_min_impact pi": (BASE + "limits:\n  knee_min_impact: 3.2\n", "limits.knee_min_impact"),
    "step lengths": (BASE + "limits:\n  step_length_max: 0.01\n", "limits.step_length_max"),
    "ipopt nested": (BASE + "solver:\n  ipopt: {print_level: [1]}\n", "solver.ipopt.print_level"),
    "ipopt list": (BASE + "solver:\n  ipopt: [print_level]\n", "solver.ipopt"),
    "ipopt duplicate tol": (BASE + "solver:\n  ipopt: {tol: 1.0e-3}\n", "solver.ipopt.tol"),
    "name with ..": (BASE + "name: a..b\n", "name"),
    "absolute name": (BASE + "name: /tmp/x\n", "name"),
    "name not a string": (BASE + "name: 12\n", "name"),
    "folder with ..": (BASE + "output:\n  folder: results/../..\n", "output.folder"),
    "absolute folder": (BASE + "output:\n  folder: /tmp/results\n", "output.folder"),
    "non-string key": (BASE + "limits:\n  1: 2\n", "limits"),
    "kp without kd": (BASE + "verify:\n  kp: 900.0\n", "verify.kd"),
    "kd without kp": (BASE + "verify:\n  kp: null\n  kd: 60.0\n", "verify.kp"),
    "kp negative": (BASE + "verify:\n  kp: -1.0\n  kd: 40.0\n", "verify.kp"),
    "time_constants zero": (BASE + "verify:\n  time_constants: 0\n", "verify.time_constants"),
}


@pytest.mark.parametrize("case", list(BAD_CASES), ids=list(BAD_CASES))
def test_bad_case(tmp_path: Path, case: str) -> None:
    text, key = BAD_CASES[case]
    with pytest.raises(ConfigError) as err:
        load_text(tmp_path, text)
    assert err.value.key == key
    message = str(err.value)
    assert "\n" not in message
    assert message.startswith(str(tmp_path / "case.yaml"))
    if key:
        assert f": {key}: expected " in message


def test_one_gain_without_the_other_names_the_missing_key(tmp_path: Path) -> None:
    """The gains are a fixed pair or both scaled to the step (null): one of them alone
    is one line naming the missing key, what goes with it and the alternative."""
    with pytest.raises(ConfigError) as err:
        load_text(tmp_path, BASE + "verify:\n  kp: 900.0\n")
    assert str(err.value) == (
        f"{tmp_path / 'case.yaml'}: verify.kd: expected a number >= 0 with verify.kp "
        "(900.0), or both null (scaled to the step by verify.time_constants), got null"
    )
    fixed = load_text(tmp_path, BASE + "verify:\n  kp: 900.0\n  kd: 60.0\n").verify
    assert (fixed.kp, fixed.kd) == (900.0, 60.0)
    scaled = load_text(tmp_path, BASE).verify
    assert (scaled.kp, scaled.kd, scaled.time_constants) == (None, None, 10.0)


DOCUMENT_ERRORS = {
    "empty file": (b"", "a mapping"),
    "only a comment": (b"# nothing\n", "a mapping"),
    "top-level list": (b"- mode: swing\n", "a mapping"),
    "top-level scalar": (b"swing\n", "a mapping"),
    "non-UTF-8 bytes": (b"mode: swing\nspeed: 0.8\nname: caf\xe9\n", "UTF-8"),
    "python object tag": (b"!!python/object/apply:os.system ['echo hi']\n", "not allowed"),
    "nested python tag": (BASE.encode() + b"name: !!python/name:os.system\n", "not allowed"),
    "custom tag": (BASE.encode() + b"name: !mytag x\n", "not allowed"),
    "syntax error": (b"mode: swing\n  speed: [0.8\n", "line"),
    "two documents": (b"mode: swing\n---\nspeed: 0.8\n", "line"),
    "NUL character": (b"mode: swing\x00\n", "line"),
    "bad date": (BASE.encode() + b"name: 2020-13-45\n", "valid YAML"),
    "deep nesting": (b"[" * 5000 + b"]" * 5000, "nested"),
}


@pytest.mark.parametrize("case", list(DOCUMENT_ERRORS), ids=list(DOCUMENT_ERRORS))
def test_document_error(tmp_path: Path, case: str) -> None:
    raw, fragment = DOCUMENT_ERRORS[case]
    with pytest.raises(ConfigError) as err:
        load_text(tmp_path, raw)
    assert err.value.key == ""
    assert fragment in str(err.value)
    assert "\n" not in str(err.value)


def test_missing_file_and_directory(tmp_path: Path) -> None:
    for path in (tmp_path / "absent.yaml", tmp_path):
        with pytest.raises(ConfigError) as err:
            load_config(path)
        assert err.value.expected == "an existing YAML file"
        assert err.value.source == str(path)


def test_dict_input_errors() -> None:
    for data in ([], None, "mode: swing"):
        with pytest.raises(ConfigError) as err:
            config_from_dict(data)  # type: ignore[arg-type]
        assert err.value.source == "<dict>" and err.value.key == ""
    with pytest.raises(ConfigError) as err:
        config_from_dict({"mode": "swing", "speed": 10**400})
    assert err.value.key == "speed"


# --------------------------------------------------------------------------- properties

scalars = (
    st.none()
    | st.booleans()
    | st.integers()
    | st.integers(min_value=-(10**400), max_value=10**400)
    | st.floats(allow_nan=True, allow_infinity=True)
    | st.text(max_size=12)
    | st.sampled_from(["swing", "held", "bound", "simpson", "sx", "0.8", "1e-8", ""])
)
keys = st.text(max_size=10) | st.sampled_from([*shipped_dict(), "friction", "samples"])
documents = st.recursive(
    scalars,
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(keys, inner, max_size=5),
    max_leaves=20,
)


def assert_total(load) -> None:
    try:
        cfg = load()
    except ConfigError as err:
        assert "\n" not in str(err)
        return
    assert isinstance(cfg, Config)
    data = cfg.to_dict()
    json.dumps(data, allow_nan=False)
    assert config_from_dict(data) == cfg


@pytest.fixture(scope="module")
def scratch(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("config_props")


@PROPERTY
@given(document=documents)
def test_random_documents_are_total(scratch: Path, document: object) -> None:
    path = write(scratch, dump(document))
    assert_total(lambda: load_config(path))
    if isinstance(document, dict):
        assert_total(lambda: config_from_dict(document))


def key_paths(node: object, prefix: tuple = ()) -> list[tuple]:
    paths = [prefix]
    if isinstance(node, dict):
        for key, value in node.items():
            paths += key_paths(value, (*prefix, key))
    return paths


def mutate(data: dict, draw) -> dict:
    data = copy.deepcopy(data)
    for _ in range(draw(st.integers(min_value=1, max_value=3))):
        paths = key_paths(data)
        path = draw(st.sampled_from(paths[1:] or paths))
        parent = data
        for key in path[:-1]:
            parent = parent[key]
        last = path[-1] if path else None
        op = draw(st.sampled_from(["delete", "extra", "replace", "special", "list", "none"]))
        if last is None:
            continue
        if op == "delete":
            del parent[last]
        elif op == "extra":
            target = parent[last] if isinstance(parent[last], dict) else parent
            target[draw(keys)] = draw(scalars)
        elif op == "replace":
            parent[last] = draw(documents)
        elif op == "special":
            parent[last] = draw(
                st.sampled_from([math.nan, math.inf, -math.inf, 1.0e308, 10**400, -(10**400)])
            )
        elif op == "list":
            value = parent[last]
            parent[last] = list(value.values()) if isinstance(value, dict) else [value]
        else:
            parent[last] = None
    return data


@st.composite
def mutated_shipped(draw) -> dict:
    return mutate(shipped_dict(draw(st.sampled_from(list(SHIPPED)))), draw)


@PROPERTY
@given(data=mutated_shipped())
def test_mutated_shipped_configs_are_total(scratch: Path, data: dict) -> None:
    path = write(scratch, dump(data))
    assert_total(lambda: load_config(path))
    assert_total(lambda: config_from_dict(data))


@st.composite
def byte_documents(draw) -> bytes:
    if draw(st.booleans()):
        return draw(st.binary(max_size=200))
    raw = bytearray(SHIPPED[draw(st.sampled_from(list(SHIPPED)))].read_bytes())
    for _ in range(draw(st.integers(min_value=1, max_value=4))):
        index = draw(st.integers(min_value=0, max_value=len(raw) - 1))
        raw[index] = draw(st.integers(min_value=0, max_value=255))
    return bytes(raw)


@PROPERTY
@given(raw=byte_documents())
def test_random_bytes_are_total(scratch: Path, raw: bytes) -> None:
    path = write(scratch, raw)
    assert_total(lambda: load_config(path))
