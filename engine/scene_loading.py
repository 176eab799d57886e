"""Reading a scene: YAML with bounded aliases, the JSON schema with messages that name the key
path and the value, and the frozen dataclasses of `engine.scene` built from the result.

`scene_from_dict` runs the whole road: plain data -> schema -> dataclasses -> semantic checks
(`engine.scene_checks`) -> warnings (`engine.regimes.scene_warnings`).
"""

from __future__ import annotations

import difflib
import json
import math
import re
import warnings
from collections.abc import Mapping
from functools import cache
from importlib import resources
from pathlib import Path
from typing import Any

import jsonschema
import numpy as np
import yaml

from .regimes import scene_warnings
from .scene import (RECORD_GROUPS, Body, FlowField, Fluid, Kolmogorov, MPCWarning, Run, Scene, SceneError,
                    ShearWave, Steric, _key_path, _show)
from .scene_checks import semantic_problems


# --------------------------------------------------------------------------------------------
# Reading YAML
# --------------------------------------------------------------------------------------------


class _SceneLoader(yaml.SafeLoader):
    """SafeLoader that rejects duplicate keys and reads 1e-3 as a float.

    PyYAML follows YAML 1.1, where a float needs a dot ("1e-3" would be the string '1e-3')
    and a repeated key silently overwrites the first one; both surprise users.
    """


def _mapping_without_duplicates(loader, node, deep=False):
    seen = set()
    for key_node, _ in node.value:
        if key_node.tag == "tag:yaml.org,2002:merge":
            continue  # "<<: *anchor" takes the keys of another mapping; keys written here override them
        key = loader.construct_object(key_node, deep=deep)
        if key in seen:
            raise SceneError(f"duplicate key {key!r} (line {key_node.start_mark.line + 1})")
        seen.add(key)
    return loader.construct_mapping(node, deep=deep)


_SceneLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _mapping_without_duplicates)
_SceneLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"),
)


def _max_yaml_values() -> int:
    """The most values (scalars, lists, mappings, keys included) a valid scene can hold.

    A body is at most 19 values (6 keys, 4 numbers, 2 vectors of 3); the rest of a scene is
    well under 1000. Aliases share one node, so a few lines can stand for billions of values
    ("billion laughs"); a document that expands beyond this is refused before it is built.
    """
    return 1000 + 25 * scene_schema()["properties"]["bodies"]["maxItems"]


def _expanded_size(root: yaml.Node) -> int:
    """Number of values the node graph stands for once every alias is written out.

    Each node is counted once and its size remembered, so the cost is linear in the text.
    A node that contains itself (an anchor used inside its own value) raises SceneError.
    """
    size: dict[int, int] = {}
    stack = [(root, False)]
    on_path: set[int] = set()
    while stack:
        node, children_done = stack.pop()
        key = id(node)
        if children_done:
            on_path.discard(key)
            size[key] = 1 + sum(size[id(child)] for child in _children(node))
            continue
        if key in size:
            continue
        on_path.add(key)
        stack.append((node, True))
        for child in _children(node):
            if id(child) in on_path:
                raise SceneError(
                    f"line {child.start_mark.line + 1}: the value anchored here contains an alias to "
                    "itself (a scene cannot be infinite)"
                )
            if id(child) not in size:
                stack.append((child, False))
    return size[id(root)]


def _children(node: yaml.Node) -> list[yaml.Node]:
    if isinstance(node, yaml.SequenceNode):
        return node.value
    if isinstance(node, yaml.MappingNode):
        return [part for pair in node.value for part in pair]
    return []


def _parse_yaml(text: str):
    loader = _SceneLoader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        values = _expanded_size(node)
        if values > _max_yaml_values():
            raise SceneError(
                f"aliases expand the document to {values} values, more than any scene can hold "
                f"({_max_yaml_values()}): refused before building it"
            )
        return loader.construct_document(node)
    finally:
        loader.dispose()


def _decode(data: bytes) -> str:
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as err:
        line = data.count(b"\n", 0, err.start) + 1
        column = err.start - (data.rfind(b"\n", 0, err.start) + 1) + 1
        raise SceneError(
            f"not UTF-8 text: byte 0x{data[err.start]:02x} at line {line}, column {column} "
            "cannot be decoded (save the scene file as UTF-8)"
        ) from None


def load_scene(path: str | Path) -> Scene:
    """Read, validate and normalise the scene file at `path` (errors name the file)."""
    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as err:
        raise SceneError(f"{path}: cannot read scene file ({err.strerror})") from err
    try:
        # UTF-8 whatever the locale: a scene file must mean the same on every machine
        data = _parse_yaml(_decode(raw))
        return scene_from_dict(data)
    except SceneError as err:
        raise SceneError(f"{path}: {err}") from err
    except yaml.YAMLError as err:
        raise SceneError(f"{path}: not valid YAML: {err}") from err
    except RecursionError:
        raise SceneError(f"{path}: not a scene: lists or mappings nested too deeply") from None


# --------------------------------------------------------------------------------------------
# Schema validation, with messages that name the key path and the value
# --------------------------------------------------------------------------------------------


@cache
def scene_schema() -> dict:
    """The JSON schema of a scene (engine/scene.schema.json)."""
    text = resources.files("engine").joinpath("scene.schema.json").read_text()
    schema = json.loads(text)
    jsonschema.Draft202012Validator.check_schema(schema)
    return schema


_TYPE_WORDS = {
    "number": "a number",
    "integer": "an integer",
    "array": "a list",
    "object": "a mapping",
    "boolean": "true or false",
    "string": "a string",
    "null": "empty",
}


def _bounds_text(schema: Mapping) -> str:
    lo = schema.get("minimum", schema.get("exclusiveMinimum"))
    hi = schema.get("maximum", schema.get("exclusiveMaximum"))
    units = f" {schema['x-units']}" if "x-units" in schema else ""
    if lo is not None and hi is not None:
        left = "(" if "exclusiveMinimum" in schema else "["
        right = ")" if "exclusiveMaximum" in schema else "]"
        return f"must lie in {left}{lo}, {hi}{right}{units}"
    if lo is not None:
        return f"must be {'>' if 'exclusiveMinimum' in schema else '>='} {lo}{units}"
    return f"must be {'<' if 'exclusiveMaximum' in schema else '<='} {hi}{units}"


def _did_you_mean(word, choices, prefix: str = "") -> str:
    choices = [str(c) for c in choices]
    close = [c for c in choices if c.startswith(str(word))] or difflib.get_close_matches(str(word), choices, n=1)
    return f" (did you mean '{prefix}{close[0]}'?)" if close else ""


def _schema_error_messages(err: jsonschema.ValidationError) -> list[str]:
    where = _key_path(err.absolute_path)
    value, kind, schema = err.instance, err.validator, err.schema
    if kind == "additionalProperties":
        known = list(schema.get("properties", {}))
        prefix = "" if where == "scene" else where + "."
        return [f"unknown key '{prefix}{key}'" + _did_you_mean(key, known, prefix) for key in value if key not in known]
    if kind == "required":
        prefix = "" if where == "scene" else where + "."
        return [f"missing required key '{prefix}{key}'" for key in err.validator_value if key not in value]
    if kind == "type":
        wanted = err.validator_value if isinstance(err.validator_value, list) else [err.validator_value]
        return [f"{where} = {_show(value)}: must be " + " or ".join(_TYPE_WORDS.get(t, t) for t in wanted)]
    if kind == "enum":
        allowed = ", ".join(_show(v) for v in err.validator_value)
        return [f"{where} = {_show(value)}: must be one of {allowed}" + _did_you_mean(value, err.validator_value)]
    if kind in ("minimum", "exclusiveMinimum", "maximum", "exclusiveMaximum"):
        return [f"{where} = {_show(value)}: {_bounds_text(schema)}"]
    if kind in ("minItems", "maxItems") and schema.get("minItems") == schema.get("maxItems"):
        return [f"{where} = {_show(value)}: must have {schema['minItems']} entries"]
    if kind == "pattern" and "propertyNames" in err.schema_path:  # a key's name
        return [f"{where}: the name {_show(value)} must be letters, digits and '_', not starting with a digit"]
    if kind == "minItems":
        return [f"{where} = {_show(value)}: must have at least {schema['minItems']} "
                f"entr{'y' if schema['minItems'] == 1 else 'ies'}"]
    if kind == "uniqueItems":
        return [f"{where} = {_show(value)}: names an entry twice"]
    if kind == "maxItems":  # a long list is not shown
        return [f"{where} has {len(value)} entries: at most {schema['maxItems']} allowed"]
    return [f"{where} = {_show(value)}: {err.message}"]


def _raise_if_any(problems: list[str]) -> None:
    if len(problems) == 1:
        raise SceneError(problems[0])
    if problems:
        raise SceneError(f"{len(problems)} problems in the scene:\n  " + "\n  ".join(problems))


def _plain_data(value, parts=()):
    """The scene as JSON-like data: numpy scalars -> Python numbers, tuples -> lists.

    Also rejects NaN and inf, which would pass a JSON schema's bounds (every comparison with
    NaN is false).
    """
    if isinstance(value, Mapping):
        return {key: _plain_data(item, (*parts, key)) for key, item in value.items()}
    if isinstance(value, (list, tuple, np.ndarray)):
        return [_plain_data(item, (*parts, i)) for i, item in enumerate(value)]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        raise SceneError(f"{_key_path(parts)} = {value}: must be a finite number")
    return value


def _validate_against_schema(data) -> None:
    validator = jsonschema.Draft202012Validator(scene_schema())
    errors = sorted(validator.iter_errors(data), key=lambda e: [str(p) for p in e.absolute_path])
    _raise_if_any([msg for err in errors for msg in _schema_error_messages(err)])


# --------------------------------------------------------------------------------------------
# From a validated dict to the dataclasses
# --------------------------------------------------------------------------------------------


def _defaults(*where: str) -> dict[str, Any]:
    """The `default` of every property of the schema object at `where` (e.g. "fluid")."""
    schema = scene_schema()
    node = schema
    for name in where:
        node = node["properties"][name] if name in node.get("properties", {}) else schema["$defs"][name]
    return {k: p["default"] for k, p in node["properties"].items() if "default" in p}


def _unit_vector(v) -> tuple[float, float, float]:
    a = np.asarray(v, dtype=float)
    # a vector that is already unit to rounding keeps its bits, so to_dict round-trips exactly
    if abs(float(np.linalg.norm(a)) - 1.0) > 4 * np.finfo(float).eps:
        a = a / np.max(np.abs(a))  # scale first so that tiny vectors do not underflow
        a = a / np.linalg.norm(a)
    return tuple(float(x) for x in a)


def _floats(v) -> tuple[float, ...]:
    return tuple(float(x) for x in v)


def _sine_along_y(data, key, kind):
    """fluid.kolmogorov or fluid.shear_wave (`kind`) from its mapping; None where absent."""
    if data is None:  # absent or an empty key
        return None
    k = {**_defaults("fluid", key), **data}
    return kind(amplitude=float(k["amplitude"]), mode=int(k["mode"]))


def _flow_field(data) -> FlowField | None:
    if data is None:  # absent or an empty key
        return None
    f = {**_defaults("run", "flow_field"), **data}
    return FlowField(body=int(f["body"]), extent=float(f["extent"]), spacing=float(f["spacing"]),
                     every=int(f["every"]), after=float(f["after"]), block_samples=int(f["block_samples"]))


def scene_from_dict(data: Mapping[str, Any]) -> Scene:
    """Validate a scene given as plain data (e.g. parsed YAML) and return it normalised.

    Raises SceneError naming the key path and the value; warns MPCWarning for scenes that
    run but are likely to give poor physics.
    """
    if not isinstance(data, Mapping):
        raise SceneError(f"a scene must be a mapping of keys to values, got {_show(data)}")
    data = _plain_data(data)
    _validate_against_schema(data)

    walls = data.get("walls", _defaults()["walls"])
    fluid = {**_defaults("fluid"), **data.get("fluid", {})}
    run = {**_defaults("run"), **data["run"]}
    steric = {**_defaults("steric"), **(data.get("steric") or {})}
    steric.setdefault("walls", walls == "slit")
    bodies_data = data.get("bodies") or []

    problems = []
    if run["sample_every"] > run["steps"]:
        default = "" if "sample_every" in data["run"] else " (the default; set run.sample_every)"
        problems.append(f"run.sample_every = {run['sample_every']}{default}: must lie in [1, run.steps = {run['steps']}]")
    record = tuple(name for name in RECORD_GROUPS if name in run["record"])  # in the canonical order
    if record == ("bodies",) and not bodies_data:
        problems.append(f"run.record = {_show(run['record'])}: the scene has no bodies to record "
                        "(record 'fluid', or add bodies)")
    bodies = []
    for i, raw in enumerate(bodies_data):
        b = {**_defaults("body"), **raw}
        if b["bz"] < b["bx"]:
            problems.append(
                f"bodies[{i}].bz = {_show(b['bz'])} < bx = {_show(b['bx'])}: "
                "bz is the semi-axis along the body axis and must be >= bx"
            )
        if not any(b["orientation"]):
            problems.append(f"bodies[{i}].orientation = {_show(b['orientation'])}: the zero vector has no direction")
            continue
        bodies.append(
            Body(
                bz=float(b["bz"]),
                bx=float(b["bx"]),
                B1=float(b["B1"]),
                beta=float(b["beta"]),
                position=_floats(b["position"]),
                orientation=_unit_vector(b["orientation"]),
            )
        )
    _raise_if_any(problems)

    scene = Scene(
        box=tuple(int(n) for n in data["box"]),
        walls=walls,
        fluid=Fluid(
            density=float(fluid["density"]),
            collision=fluid["collision"],
            angle=float(fluid["angle"]),
            dt=float(fluid["dt"]),
            kT=float(fluid["kT"]),
            thermostat=fluid["thermostat"],
            force=_floats(fluid["force"]),
            kolmogorov=_sine_along_y(fluid.get("kolmogorov"), "kolmogorov", Kolmogorov),
            shear_wave=_sine_along_y(fluid.get("shear_wave"), "shear_wave", ShearWave),
        ),
        run=Run(steps=int(run["steps"]), seed=int(run["seed"]), sample_every=int(run["sample_every"]), record=record,
                flow_field=_flow_field(run.get("flow_field"))),
        bodies=tuple(bodies),
        steric=Steric(safety_distance=float(steric["safety_distance"]), walls=bool(steric["walls"])),
        labels=tuple((data.get("labels") or {}).items()),
    )
    _raise_if_any(semantic_problems(scene))
    for message in scene_warnings(scene):
        warnings.warn(message, MPCWarning, stacklevel=2)
    return scene
