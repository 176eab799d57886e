"""The scene file: the user's description of one MPC run, validated and normalised.

A scene is a YAML mapping (see docs/scene.md and engine/scene.schema.json). Loading goes

    UTF-8 bytes -> YAML nodes (aliases may not expand beyond what a valid scene can hold)
    -> plain dict -> finiteness check -> JSON schema (Draft 2020-12, unknown keys are errors)
    -> frozen dataclasses with defaults filled in -> semantic checks -> warnings

Every error is a ``SceneError`` (a ``ValueError``) whose message names the key path and the
offending value; every warning is an ``MPCWarning`` that says why and names the number.
The defaults live in the schema only, so the schema, the docs and the code cannot disagree.

Units: MPC units, cell size a = 1, particle mass m = 1, time unit sqrt(m a^2 / kT).
"""

from __future__ import annotations

import dataclasses
import difflib
import hashlib
import json
import math
import re
import warnings
from collections.abc import Mapping
from dataclasses import dataclass
from functools import cache
from importlib import resources
from pathlib import Path
from typing import Any

import jsonschema
import numpy as np
import yaml

from .regimes import regime_warnings, srd_viscosity

__all__ = [
    "SceneError",
    "MPCWarning",
    "Fluid",
    "Kolmogorov",
    "Run",
    "Body",
    "Steric",
    "Scene",
    "load_scene",
    "scene_from_dict",
    "scene_schema",
]

AXES = "xyz"


class SceneError(ValueError):
    """A scene that cannot be run; the message names the key path and the value."""


class MPCWarning(UserWarning):
    """A scene that runs but is likely to give poor physics; the message says why."""


# --------------------------------------------------------------------------------------------
# The scene as frozen dataclasses. Build them through scene_from_dict / load_scene, which
# validate and fill in the defaults; the constructors themselves check nothing.
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Kolmogorov:
    """Kolmogorov forcing f_x = amplitude sin(2π mode y / Ly) on every fluid particle."""

    amplitude: float
    mode: int  # wavelengths across the box height

    def wavenumber(self, ly: float) -> float:
        """k = 2π mode / Ly."""
        return 2.0 * math.pi * self.mode / ly


@dataclass(frozen=True)
class Fluid:
    density: float  # mean particles per cell
    collision: str  # "srd" or "srd+a"
    angle: float  # rotation angle alpha in degrees
    dt: float  # collision time step h
    kT: float
    thermostat: str  # "mbs" or "none"
    force: tuple[float, float, float]  # constant body force on every fluid particle
    kolmogorov: Kolmogorov | None = None  # sinusoidal force along x; None: absent

    @property
    def angle_rad(self) -> float:
        return math.radians(self.angle)

    @property
    def mean_free_path(self) -> float:
        """lambda = h sqrt(kT/m), in cells (m = 1)."""
        return self.dt * math.sqrt(self.kT)


@dataclass(frozen=True)
class Run:
    steps: int
    seed: int
    sample_every: int


@dataclass(frozen=True)
class Body:
    bz: float  # semi-axis along the body axis
    bx: float  # semi-axis perpendicular to it (bx <= bz)
    B1: float  # first squirming mode; 0 for a passive body
    beta: float  # B2/B1
    position: tuple[float, float, float]
    orientation: tuple[float, float, float]  # unit vector e along the body axis

    @property
    def B2(self) -> float:
        return self.beta * self.B1

    @property
    def is_sphere(self) -> bool:
        return self.bz == self.bx

    @property
    def is_squirmer(self) -> bool:
        return self.B1 != 0.0

    @property
    def eccentricity(self) -> float:
        """e = sqrt(bz^2 - bx^2)/bz; 0 for a sphere."""
        return math.sqrt(max(self.bz**2 - self.bx**2, 0.0)) / self.bz

    def inverse_shape_matrix(self, enlarge: float = 0.0) -> np.ndarray:
        """A^-1 = bx^2 (1 - e e^T) + bz^2 e e^T (lab frame), semi-axes enlarged by `enlarge`.

        The surface is (x - C)^T A (x - C) = 1; sqrt((A^-1)_kk) is the half-extent along k.
        """
        bx, bz = self.bx + enlarge, self.bz + enlarge
        e = np.asarray(self.orientation)
        return bx**2 * (np.eye(3) - np.outer(e, e)) + bz**2 * np.outer(e, e)


@dataclass(frozen=True)
class Steric:
    safety_distance: float  # dv, added to both semi-axes of the steric shape
    walls: bool  # wall potential at y = 0 and y = Ly


@dataclass(frozen=True)
class Scene:
    box: tuple[int, int, int]
    walls: str  # "none" or "slit"
    fluid: Fluid
    run: Run
    bodies: tuple[Body, ...]
    steric: Steric

    @property
    def has_walls(self) -> bool:
        return self.walls == "slit"

    @property
    def has_bodies(self) -> bool:
        return len(self.bodies) > 0

    def to_dict(self) -> dict[str, Any]:
        """The normalised scene as plain Python data (every key present, defaults filled in).

        ``scene_from_dict(yaml.safe_load(yaml.safe_dump(s.to_dict()))) == s``.
        """
        return {
            "box": list(self.box),
            "walls": self.walls,
            "fluid": {
                "density": self.fluid.density,
                "collision": self.fluid.collision,
                "angle": self.fluid.angle,
                "dt": self.fluid.dt,
                "kT": self.fluid.kT,
                "thermostat": self.fluid.thermostat,
                "force": list(self.fluid.force),
                # only when present, so that the scenes without it keep their fingerprints
                **({"kolmogorov": dataclasses.asdict(self.fluid.kolmogorov)} if self.fluid.kolmogorov else {}),
            },
            "run": dataclasses.asdict(self.run),
            "bodies": [
                {
                    "bz": b.bz,
                    "bx": b.bx,
                    "B1": b.B1,
                    "beta": b.beta,
                    "position": list(b.position),
                    "orientation": list(b.orientation),
                }
                for b in self.bodies
            ],
            "steric": dataclasses.asdict(self.steric),
        }

    def to_yaml(self) -> str:
        """The normalised scene as YAML text (fixed key order: same scene, same text)."""
        return yaml.safe_dump(self.to_dict(), sort_keys=False, default_flow_style=None)

    def fingerprint(self) -> str:
        """sha256 hex digest of the canonical normalised scene (refuses resuming another scene)."""
        canonical = json.dumps(self.to_dict(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(canonical.encode()).hexdigest()

    def attrs(self) -> dict[str, Any]:
        """Flat, netCDF-safe global attributes (str, int, float, 1-D numeric arrays).

        Booleans become 0/1 (netCDF has no boolean attribute). The bodies' parameters are not
        attributes but variables on the `body` dimension (engine.io.BODY_VARIABLES).
        ``scene_yaml`` holds the full normalised scene, so a run can be re-created from its
        output file.
        """
        f = self.fluid
        return {
            "box": np.array(self.box, dtype=np.int64),
            "walls": self.walls,
            "fluid_density": float(f.density),
            "fluid_collision": f.collision,
            "fluid_angle": float(f.angle),
            "fluid_dt": float(f.dt),
            "fluid_kT": float(f.kT),
            "fluid_thermostat": f.thermostat,
            "fluid_force": np.array(f.force, dtype=float),
            # amplitude 0 and mode 0 when there is no Kolmogorov forcing (the keys are always there)
            "fluid_kolmogorov_amplitude": float(f.kolmogorov.amplitude) if f.kolmogorov else 0.0,
            "fluid_kolmogorov_mode": int(f.kolmogorov.mode) if f.kolmogorov else 0,
            "run_steps": int(self.run.steps),
            "run_seed": int(self.run.seed),
            "run_sample_every": int(self.run.sample_every),
            "n_bodies": len(self.bodies),
            "steric_safety_distance": float(self.steric.safety_distance),
            "steric_walls": int(self.steric.walls),
            "scene_sha256": self.fingerprint(),
            "scene_yaml": self.to_yaml(),
        }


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


def _key_path(parts) -> str:
    out = ""
    for p in parts:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
    return out or "scene"


def _show(value) -> str:
    """A value as the user would recognise it: 'text', 190, 0.02, [0, 0, 0]."""
    if isinstance(value, str):
        return repr(value)
    if isinstance(value, (list, dict)):
        return json.dumps(value)
    return str(value)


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


def _kolmogorov(data) -> Kolmogorov | None:
    if data is None:  # absent or an empty key
        return None
    k = {**_defaults("fluid", "kolmogorov"), **data}
    return Kolmogorov(amplitude=float(k["amplitude"]), mode=int(k["mode"]))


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
            kolmogorov=_kolmogorov(fluid.get("kolmogorov")),
        ),
        run=Run(steps=int(run["steps"]), seed=int(run["seed"]), sample_every=int(run["sample_every"])),
        bodies=tuple(bodies),
        steric=Steric(safety_distance=float(steric["safety_distance"]), walls=bool(steric["walls"])),
    )
    _raise_if_any(_semantic_problems(scene))
    for message in _warnings(scene):
        warnings.warn(message, MPCWarning, stacklevel=2)
    return scene


# --------------------------------------------------------------------------------------------
# Semantic checks: what the schema cannot express
# --------------------------------------------------------------------------------------------

# Range of the truncated, shifted LJ potential beyond contact: (2^(1/6) - 1) sigma0, sigma0 = 2 dv.
_LJ_RANGE_PER_DV = 2.0 * (2.0 ** (1.0 / 6.0) - 1.0)


def _wall_confined(scene: Scene) -> bool:
    """Bodies are kept inside (0, Ly) by walls or by the wall potential alone."""
    return scene.has_walls or scene.steric.walls


def _body_periodic_axes(scene: Scene) -> tuple[int, ...]:
    """Directions in which bodies see periodic images (minimum image applies)."""
    return (0, 2) if _wall_confined(scene) else (0, 1, 2)


def _semantic_problems(scene: Scene) -> list[str]:
    problems = []
    box = scene.box
    kolmogorov = scene.fluid.kolmogorov
    if kolmogorov is not None and scene.has_walls:
        problems.append(
            f"fluid.kolmogorov = {_show(dataclasses.asdict(kolmogorov))} with walls: {scene.walls}: "
            "Kolmogorov forcing needs a periodic y direction (walls: none)"
        )
    force = scene.fluid.force
    if force[1] != 0.0 and scene.has_walls:
        problems.append(
            f"fluid.force = {list(force)} with walls: {scene.walls}: the walls are normal to y, and a "
            "force along y is not supported there (fluid.force[1] must be 0)"
        )
    dv = scene.steric.safety_distance
    lj_range = _LJ_RANGE_PER_DV * dv
    partner = _largest_partners(scene.bodies)
    for i, body in enumerate(scene.bodies):
        for k in range(3):
            if not 0.0 <= body.position[k] < box[k]:
                problems.append(
                    f"bodies[{i}].position[{k}] = {body.position[k]}: "
                    f"outside the box, must lie in [0, L{AXES[k]} = {box[k]})"
                )
        if _wall_confined(scene):
            half_height = math.sqrt(body.inverse_shape_matrix()[1, 1])
            y = body.position[1]
            if not (y - half_height - dv > 0.0 and y + half_height + dv < box[1]):
                problems.append(
                    f"bodies[{i}] does not fit between the walls: y = {y} with half-height "
                    f"sqrt((A^-1)_yy) = {half_height:.6g} plus safety distance {dv} "
                    f"must lie inside (0, Ly = {box[1]})"
                )
        for k in _body_periodic_axes(scene):
            problems += _minimum_image_problems(scene, i, partner[i], k, lj_range)
    if problems:
        return problems
    return _overlap_problems(scene)


def _largest_partners(bodies) -> list[int | None]:
    """For each body, the other body with the largest bz (None for a lone body)."""
    if len(bodies) < 2:
        return [None] * len(bodies)
    order = sorted(range(len(bodies)), key=lambda i: -bodies[i].bz)
    first, second = order[0], order[1]
    return [second if i == first else first for i in range(len(bodies))]


def _minimum_image_problems(scene: Scene, i: int, j: int | None, k: int, lj_range: float) -> list[str]:
    """Whether body i, along the periodic axis k, can meet its own image or two images of body j.

    Two bodies interact only at centre distances below (bz_i + dv) + (bz_j + dv) + LJ range,
    whatever their orientations. Minimum image is exact when that is at most half the box
    side; the largest partner j is the strictest. A lone body's only partner is its own image,
    which the steric forces do not see: the box side need only be at least its steric diameter
    plus the LJ range, and 2 bz + 1 cell, so that no cell holds both ends of the body (the
    fluid coupling takes each cell's nearest image of the body).
    """
    body, side, axis = scene.bodies[i], scene.box[k], AXES[k]
    dv = scene.steric.safety_distance
    where = f"the box side L{axis} = {side:g} in the periodic {axis} direction"
    own = 2.0 * (body.bz + dv) + lj_range
    if own > side:
        return [f"bodies[{i}]: steric diameter 2 (bz + dv) + LJ range = {own:.6g} exceeds {where} "
                "(the body would meet its own periodic image)"]
    cells = 2.0 * body.bz + 1.0
    if cells > side:
        return [f"bodies[{i}]: diameter 2 bz + 1 cell = {cells:.6g} exceeds {where} (a cell would hold "
                "both ends of the body, which the fluid coupling's minimum image cannot tell apart)"]
    if j is None:
        return []
    other = scene.bodies[j]
    reach = (body.bz + dv) + (other.bz + dv) + lj_range
    if reach <= side / 2:
        return []
    half = f"half the box side L{axis}/2 = {side / 2:g} in the periodic {axis} direction (minimum image would break)"
    if other.bz == body.bz:
        return [f"bodies[{i}]: steric diameter 2 (bz + dv) + LJ range = {reach:.6g} exceeds {half}"]
    return [f"bodies[{i}] with bodies[{j}]: steric reach (bz + dv) of both + LJ range = {reach:.6g} exceeds {half}"]


# Below this many bodies every pair is listed (a few thousand distances), which spares the
# import of scipy.spatial; from here on a k-d tree finds the near pairs.
_TREE_FROM_BODIES = 100


def _candidate_pairs(scene: Scene) -> np.ndarray:
    """The pairs (i < j, sorted) whose circumscribed steric spheres meet: centre distance
    (minimum image) at most bz_i + bz_j + 2 dv, the only pairs that can overlap.

    Many bodies: a k-d tree finds them in O(N log N). Each pair is searched from its larger
    member, within 2 (bz + dv) of it, so that one large body does not widen the search around
    all the others.
    """
    n = len(scene.bodies)
    if n < 2:
        return np.empty((0, 2), dtype=np.int64)
    dv = scene.steric.safety_distance
    centres = np.array([b.position for b in scene.bodies], dtype=float)
    bz = np.array([b.bz for b in scene.bodies], dtype=float)
    if n < _TREE_FROM_BODIES:
        a, b = np.triu_indices(n, 1)
    else:
        a, b = _near_pairs_from_tree(scene, centres, 2.0 * (bz + dv))
        larger = (bz[b] < bz[a]) | ((bz[b] == bz[a]) & (b < a))  # a is the larger member: keep it once
        a, b = a[larger], b[larger]
    r = centres[b] - centres[a]
    for k in _body_periodic_axes(scene):
        r[:, k] -= scene.box[k] * np.round(r[:, k] / scene.box[k])
    # slightly wider than the bound: the exact test, in _contact_function, decides at the bound
    near = np.linalg.norm(r, axis=1) <= (bz[a] + bz[b] + 2.0 * dv) * (1.0 + 1e-9) + 1e-9
    pairs = np.sort(np.stack([a[near], b[near]], axis=1), axis=1)
    return pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))]


def _near_pairs_from_tree(scene: Scene, centres: np.ndarray, radius: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(a, b): every b within radius[a] of a (minimum image where bodies see images), a != b."""
    from scipy.spatial import cKDTree  # imported here, like minimize_scalar: scipy is slow to import

    boxsize = np.zeros(3)  # 0: not periodic for the tree
    for k in _body_periodic_axes(scene):
        boxsize[k] = scene.box[k]
    tree = cKDTree(centres, boxsize=boxsize)
    # slightly wider, so that the tree's rounding loses no pair at the bound
    found = tree.query_ball_point(centres, radius * (1.0 + 1e-9) + 1e-9, return_sorted=False)
    counts = np.fromiter((len(f) for f in found), dtype=np.int64, count=len(centres))
    a = np.repeat(np.arange(len(centres)), counts)
    b = np.fromiter((j for f in found for j in f), dtype=np.int64, count=int(counts.sum()))
    return a, b


# F(lambda) at these lambdas is a lower bound of max F: above 1 (with a margin far beyond the
# maximiser's tolerance) the pair is apart whatever the maximiser would find.
_SAMPLE_LAMBDAS = (0.1, 0.3, 0.5, 0.7, 0.9)
_SURELY_APART_MARGIN = 1e-9


def _surely_apart(scene: Scene, pairs: np.ndarray) -> np.ndarray:
    """Mask of the candidate pairs that F(lambda) > 1 at some sampled lambda proves apart.

    One batched evaluation for all pairs; it spares the scalar maximisation (about a
    millisecond a pair) for the neighbours of a dense but valid packing.
    """
    apart = np.zeros(len(pairs), dtype=bool)
    if len(pairs) == 0:
        return apart
    dv = scene.steric.safety_distance
    e = np.array([b.orientation for b in scene.bodies], dtype=float)
    bz = np.array([b.bz for b in scene.bodies], dtype=float) + dv
    bx = np.array([b.bx for b in scene.bodies], dtype=float) + dv
    eet = e[:, :, None] * e[:, None, :]
    inverse_shape = bx[:, None, None] ** 2 * (np.eye(3) - eet) + bz[:, None, None] ** 2 * eet
    i, j = pairs[:, 0], pairs[:, 1]
    r = np.array([b.position for b in scene.bodies], dtype=float)
    r = r[j] - r[i]
    for k in _body_periodic_axes(scene):
        r[:, k] -= scene.box[k] * np.round(r[:, k] / scene.box[k])
    for lam in _SAMPLE_LAMBDAS:
        m = (1.0 - lam) * inverse_shape[i] + lam * inverse_shape[j]
        f = lam * (1.0 - lam) * np.einsum("pk,pk->p", r, np.linalg.solve(m, r[:, :, None])[:, :, 0])
        apart |= f > 1.0 + _SURELY_APART_MARGIN
    return apart


def _overlap_problems(scene: Scene) -> list[str]:
    """Every pair of bodies whose steric shapes overlap, in the order (i, j), i < j."""
    dv = scene.steric.safety_distance
    problems = []
    pairs = _candidate_pairs(scene)
    for i, j in pairs[~_surely_apart(scene, pairs)].tolist():
        contact = _contact_function(scene, scene.bodies[i], scene.bodies[j])
        if contact < 1.0:
            problems.append(
                f"bodies[{i}] and bodies[{j}] overlap: Perram-Wertheim contact function "
                f"max F = {contact:.6g} < 1 for the steric shapes (semi-axes + safety distance {dv})"
            )
    return problems


def _separation(scene: Scene, a: Body, b: Body) -> np.ndarray:
    """C_b - C_a, minimum image in the directions where bodies see periodic images."""
    r = np.subtract(b.position, a.position)
    for k in _body_periodic_axes(scene):
        r[k] -= scene.box[k] * round(r[k] / scene.box[k])
    return r


def _contact_function(scene: Scene, a: Body, b: Body) -> float:
    """max over lambda in [0, 1] of the Perram-Wertheim contact function of the steric shapes.

    F(lambda) = lambda (1 - lambda) r^T [(1 - lambda) A_a^-1 + lambda A_b^-1]^-1 r is concave in
    lambda; the shapes overlap iff its maximum is < 1. Far pairs return a bound > 1 unsolved.
    """
    dv = scene.steric.safety_distance
    r = _separation(scene, a, b)
    distance = float(np.linalg.norm(r))
    if distance > a.bz + b.bz + 2 * dv:  # circumscribed spheres apart: F > 1
        return (distance / (a.bz + b.bz + 2 * dv)) ** 2
    from scipy.optimize import minimize_scalar  # imported here: it costs half a second at import

    inv_a, inv_b = a.inverse_shape_matrix(dv), b.inverse_shape_matrix(dv)

    def minus_f(lam: float) -> float:
        return -lam * (1 - lam) * float(r @ np.linalg.solve((1 - lam) * inv_a + lam * inv_b, r))

    best = minimize_scalar(minus_f, bounds=(0.0, 1.0), method="bounded", options={"xatol": 1e-10})
    return -float(best.fun)


# --------------------------------------------------------------------------------------------
# Warnings: rough estimates, only to tell the user that a scene is outside the paper's regime.
# The analysis package has the real theory; these private helpers must not be used for physics.
# --------------------------------------------------------------------------------------------

_SRDA_DENSITY_MIN = 3.0
_REYNOLDS_MAX = 0.5
_BX_MIN_CELLS = 3.0
# Ratio of the paper's SRD+a viscosity (17.8) to the plain-SRD formula (41.17) at the paper's
# parameters (density 10, 130 degrees, h = 0.02). SRD+a has no verified closed form; scaling the
# SRD formula by this ratio elsewhere is a rough estimate, used only to decide on a warning.
_SRDA_OVER_SRD_VISCOSITY = 17.8 / 41.17


def _rough_viscosity(fluid: Fluid) -> float:
    eta = srd_viscosity(fluid)
    return eta * _SRDA_OVER_SRD_VISCOSITY if fluid.collision == "srd+a" else eta


def _swim_speed_per_B1(e: float) -> float:
    """Keller-Wu U0/B1 = tau0 (tau0 - (tau0^2 - 1) coth^-1 tau0), tau0 = 1/e.

    The closed form cancels catastrophically as e -> 0; below e = 0.3 use the series
    U0/B1 = sum_k 2 e^(2k-2)/(4k^2 - 1) (-> 2/3 for a sphere; 40 terms reach 1e-16 there).
    """
    if e < 0.3:
        return sum(2.0 * e ** (2 * k - 2) / (4 * k * k - 1) for k in range(1, 40))
    if e >= 1.0:
        return 1.0
    tau0 = 1.0 / e
    return tau0 * (tau0 - (tau0**2 - 1.0) * math.atanh(e))  # coth^-1(1/e) = atanh(e)


def _reynolds(scene: Scene, body: Body) -> float:
    """Re = rho U0 bz / eta with rho = density (m = 1) and the rough viscosity."""
    u0 = abs(body.B1) * _swim_speed_per_B1(body.eccentricity)
    return scene.fluid.density * u0 * body.bz / _rough_viscosity(scene.fluid)


def _warnings(scene: Scene) -> list[str]:
    fluid = scene.fluid
    out = []
    if fluid.collision == "srd+a" and fluid.density < _SRDA_DENSITY_MIN:
        out.append(
            f"fluid.density = {fluid.density} < {_SRDA_DENSITY_MIN:g} with collision srd+a: "
            "angular-momentum correction ill-conditioned: cell inertia tensors near singular "
            "(many cells hold one to three particles)"
        )
    if fluid.mean_free_path > 1.0:
        out.append(
            f"mean free path dt*sqrt(kT) = {fluid.mean_free_path:.3g} > 1 cell: particles cross "
            "several cells per step, so collisions no longer exchange momentum locally and walls "
            "and bodies are crossed within a single step"
        )
    if any(fluid.force):
        if not scene.has_walls:
            out.append(
                f"fluid.force = {list(fluid.force)} with walls: none: nothing balances the force, "
                "so the whole fluid accelerates without bound"
            )
        if fluid.thermostat == "none":
            out.append(
                f"fluid.force = {list(fluid.force)} with thermostat none: viscous heating raises "
                "the temperature throughout the run"
            )
    if fluid.kolmogorov is not None and fluid.thermostat == "none":
        out.append(
            f"fluid.kolmogorov = {_show(dataclasses.asdict(fluid.kolmogorov))} with thermostat none: "
            "viscous heating raises the temperature throughout the run"
        )
    if scene.has_bodies and fluid.thermostat == "none":
        out.append(
            f"thermostat none with {len(scene.bodies)} bodies: the body coupling (bounce-back, ghost "
            "particles, squirming) feeds energy into the fluid, which heats up without a thermostat"
        )
    if scene.has_bodies and scene.has_walls and not scene.steric.walls:
        out.append("walls: slit with steric.walls: false: nothing keeps the bodies from entering the walls")
    for i, body in enumerate(scene.bodies):
        if body.bx < _BX_MIN_CELLS:
            out.append(
                f"bodies[{i}].bx = {body.bx} < {_BX_MIN_CELLS:g} cells: the body is resolved by too "
                "few cells (equipartition and friction errors grow; the paper uses bx >= 2-4)"
            )
        if body.is_squirmer:
            re_number = _reynolds(scene, body)
            if re_number > _REYNOLDS_MAX:
                out.append(
                    f"bodies[{i}]: Reynolds number rho U0 bz / eta = {re_number:.3g} > {_REYNOLDS_MAX:g} "
                    "(rough estimate of eta): inertia is no longer negligible, the squirmer leaves the "
                    "Stokes regime of the theory (the paper keeps Re <~ 0.1)"
                )
    return out + regime_warnings(scene)
