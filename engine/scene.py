"""The scene file: the user's description of one MPC run, validated and normalised.

A scene is a YAML mapping (see docs/scene.md and engine/scene.schema.json). Loading goes

    UTF-8 bytes -> YAML nodes (aliases may not expand beyond what a valid scene can hold)
    -> plain dict -> finiteness check -> JSON schema (Draft 2020-12, unknown keys are errors)
    -> frozen dataclasses with defaults filled in -> semantic checks -> warnings

One concern per module: this one is the data model (the frozen dataclasses, the errors and
warnings they raise); `scene_loading` reads YAML and the schema and builds the model
(`load_scene`, `scene_from_dict`, `scene_schema`, re-exported here); `scene_checks` holds the
semantic checks the schema cannot express; `regimes` the warnings; the netCDF attribute
layout of a scene is `io.scene_attrs`.

Every error is a ``SceneError`` (a ``ValueError``) whose message names the key path and the
offending value; every warning is an ``MPCWarning`` that says why and names the number.

>>> from engine.scene import scene_from_dict
>>> scene = scene_from_dict({"box": [10, 10, 10], "run": {"steps": 100}})  # the paper's fluid by default
>>> scene.walls, scene.fluid.collision, scene.fluid.density, scene.run.sample_every
('none', 'srd+a', 10.0, 100)
>>> scene_from_dict({"box": [10, 10, 10], "run": {"steps": 100, "sampel_every": 10}})
Traceback (most recent call last):
    ...
engine.scene.SceneError: unknown key 'run.sampel_every' (did you mean 'run.sample_every'?)

The defaults live in the schema only, so the schema, the docs and the code cannot disagree.

Units: MPC units, cell size a = 1, particle mass m = 1, time unit sqrt(m a^2 / kT).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import yaml

__all__ = [
    "SceneError",
    "MPCWarning",
    "Fluid",
    "Kolmogorov",
    "ShearWave",
    "Run",
    "FlowField",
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


# How messages quote keys and values (scene_loading, scene_checks and regimes share them)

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
class ShearWave(Kolmogorov):
    """An initial shear wave v_x = amplitude sin(2π mode y / Ly) added to the drawn velocities."""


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
    shear_wave: ShearWave | None = None  # sinusoidal initial velocity along x; None: absent

    @property
    def angle_rad(self) -> float:
        return math.radians(self.angle)

    @property
    def mean_free_path(self) -> float:
        """lambda = h sqrt(kT/m), in cells (m = 1)."""
        return self.dt * math.sqrt(self.kT)


RECORD_ALL = ("fluid", "bodies")  # what a sample records by default (schema run.record)
RECORD_GROUPS = ("fluid", "bodies", "kinetic_temperature", "shear_wave", "displacement")  # in the canonical order


@dataclass(frozen=True)
class FlowField:
    """The fluid's velocity around body `body` in its frame, φ-averaged on a (ρ, z) grid of
    bins of side `spacing` covering ρ ∈ [0, extent), z ∈ [−extent, extent): a snapshot every
    `every` steps from time `after` on, summed per block of `block_samples` snapshots
    (engine.flow_field)."""

    body: int
    extent: float
    spacing: float
    every: int
    after: float
    block_samples: int

    @property
    def n_rho(self) -> int:
        return int(round(self.extent / self.spacing))

    @property
    def n_z(self) -> int:
        return int(round(2.0 * self.extent / self.spacing))

    @property
    def z_min(self) -> float:
        """The lower edge of the first z bin (the grid is symmetric about the body's centre)."""
        return -0.5 * self.n_z * self.spacing


@dataclass(frozen=True)
class Run:
    steps: int
    seed: int
    sample_every: int
    record: tuple[str, ...] = RECORD_ALL  # sample groups of RECORD_GROUPS
    flow_field: FlowField | None = None  # the body-frame flow field; None: not recorded

    def records(self, group: str) -> bool:
        """Whether a sample records `group` (one of RECORD_GROUPS)."""
        if group not in RECORD_GROUPS:
            raise ValueError(f"record group {group!r}: must be one of {RECORD_GROUPS}")
        return group in self.record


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
    # (name, value) pairs that change nothing in the run; written to the run file as label_<name>
    labels: tuple[tuple[str, str | int | float | bool], ...] = ()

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
                **({"shear_wave": dataclasses.asdict(self.fluid.shear_wave)} if self.fluid.shear_wave else {}),
            },
            "run": {"steps": self.run.steps, "seed": self.run.seed, "sample_every": self.run.sample_every,
                    # only when not the default, so that the scenes without it keep their fingerprints
                    **({"record": list(self.run.record)} if self.run.record != RECORD_ALL else {}),
                    **({"flow_field": dataclasses.asdict(self.run.flow_field)} if self.run.flow_field else {})},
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
            # only when present, so that the scenes without them keep their fingerprints
            **({"labels": dict(self.labels)} if self.labels else {}),
        }

    def to_yaml(self) -> str:
        """The normalised scene as YAML text (fixed key order: same scene, same text)."""
        return yaml.safe_dump(self.to_dict(), sort_keys=False, default_flow_style=None)

    def fingerprint(self) -> str:
        """sha256 hex digest of the canonical normalised scene (refuses resuming another scene)."""
        canonical = json.dumps(self.to_dict(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(canonical.encode()).hexdigest()


# the entry points that build a Scene live beside the model (imported last: they use it)
from .scene_loading import load_scene, scene_from_dict, scene_schema  # noqa: E402,F401
