"""Run output: one CF-style netCDF file per run, written atomically and reproducibly, and on
request a JSON record of what the run cost (`write_cost`: wall and CPU seconds, ns per
particle-step, the first step's compile time), which is kept apart because it is not
reproducible.

The file holds the sampled time series and, as global attributes, the scene (`scene_attrs`,
including the full normalised YAML) and the engine's provenance. The first sample is the
initial state at t = 0; each later one ends a sampling interval. Values a t = 0 sample cannot
have (a mean over the interval before it, the temperature measured in a collision) are
missing there (NaN, declared as _FillValue). There are no timestamps: the same inputs give
the same bytes.

Variables are declared once in a small registry (name -> dims, units, long_name), so a new
observable is one ``register_variable`` line. Dimension sizes follow from the scene:
``component`` 3 (x, y, z), ``quaternion_component`` 4, ``y`` Ly bins one cell wide, ``body`` the
number of bodies; ``time`` from ``samples["time"]``; any other dimension from the data.

Units are words in MPC units (a = cell size, m = particle mass, time unit sqrt(m a^2 / kT)).
Simulation time is deliberately *not* written as "X since <date>": CF would read that as a
calendar time.
"""

from __future__ import annotations

import json
import os
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

import numpy as np
import xarray as xr
import yaml

from engine.atomic import atomic_path
from engine.scene import MPCWarning, Scene, scene_from_dict

__all__ = [
    "VariableSpec",
    "VARIABLES",
    "RECORDED",
    "recorded_groups",
    "recorded_samples",
    "register_variable",
    "write_run",
    "read_run",
    "scene_of_run",
    "scene_attrs",
    "labels_of_run",
    "write_cost",
    "read_cost",
]

# The MPC unit of each quantity, in words. Every number in a run file is a multiple of its
# MPC unit, i.e. dimensionless: the CF attribute `units` is "1" (which UDUNITS parses), and
# `mpc_units` names the MPC unit ("a" and "m" would be read by UDUNITS as years and metres).
LENGTH = "a (MPC cell size)"
TIME = "MPC time unit sqrt(m a^2 / kT)"
VELOCITY = "a per MPC time unit"
MOMENTUM = "m a per MPC time unit"
ANGULAR_VELOCITY = "radian per MPC time unit"
ENERGY = "kT units (m a^2 per MPC time unit^2)"
DIMENSIONLESS = "1"
UNIT_SYSTEM = ("MPC units: length a (collision cell size), mass m (fluid particle mass), energy kT, "
               "time sqrt(m a^2 / kT); every number is a multiple of its variable's mpc_units, so "
               "its CF units are 1")


@dataclass(frozen=True)
class VariableSpec:
    dims: tuple[str, ...]
    units: str  # the MPC unit, in words (written as mpc_units)
    long_name: str
    cell_methods: str = ""  # "time: mean" for a mean over the sampling interval
    defined_at_start: bool = True  # False: missing (NaN) in the t = 0 sample


VARIABLES: dict[str, VariableSpec] = {}


def _cf_attrs(units: str, long_name: str, cell_methods: str = "") -> dict[str, str]:
    attrs = {"units": "1", "long_name": long_name}
    if units != DIMENSIONLESS:
        attrs["mpc_units"] = units
    if cell_methods:
        attrs["cell_methods"] = cell_methods
    return attrs


def register_variable(name: str, dims: tuple[str, ...], units: str, long_name: str, cell_methods: str = "",
                      defined_at_start: bool | None = None) -> None:
    """Declare a sampled variable that write_run accepts (first dimension: "time").

    `units`: its MPC unit in words (e.g. io.VELOCITY); `cell_methods`: "time: mean" for a
    mean over the sampling interval (the time coordinate's bounds say which), empty for a
    value at the sampling time; `defined_at_start`: whether the t = 0 sample has a value
    (default: not for interval means).
    """
    if defined_at_start is None:
        defined_at_start = not cell_methods
    spec = VariableSpec(tuple(dims), units, long_name, cell_methods, defined_at_start)
    if not spec.dims or spec.dims[0] != "time":
        raise ValueError(f"variable {name!r}: dims = {spec.dims}: the first dimension must be 'time'")
    if not units or not long_name:
        raise ValueError(f"variable {name!r}: units and long_name must both be given")
    if name in VARIABLES and VARIABLES[name] != spec:
        raise ValueError(f"variable {name!r} is already registered as {VARIABLES[name]}")
    VARIABLES[name] = spec


register_variable("time", ("time",), TIME, "simulation time: 0, then the end of each sampling interval")
register_variable(
    "temperature",
    ("time",),
    ENERGY,
    "fluid temperature, kT units (from fluid velocities relative to the local cell mean after the "
    "sample's collision; missing at t = 0, before any collision)",
    defined_at_start=False,
)
register_variable("momentum", ("time", "component"), MOMENTUM, "total momentum of fluid plus bodies")
register_variable(
    "shear_wave_amplitude",
    ("time",),
    VELOCITY,
    "amplitude 2 <v_x sin(k y)> of the scene's fluid.shear_wave over the fluid particles, after the sample's step",
)
register_variable(
    "mean_square_displacement",
    ("time", "component"),
    "a^2 (MPC cell size squared)",
    "fluid particles' mean-square displacement since t = 0 per component (minimum image step by step)",
)
register_variable(
    "kinetic_temperature",
    ("time",),
    ENERGY,
    "fluid kinetic temperature, kT units: sum |v - u|^2 / (3 (N - n_bins)) over the fluid particles, u "
    "the mean velocity of the particle's layer across y (layers one cell wide) in a slit and the fluid's "
    "mean velocity in a periodic box (one bin), after the sample's step",
)
register_variable(
    "velocity_profile",
    ("time", "y", "component"),
    VELOCITY,
    "fluid velocity averaged over the sampling interval in bins one cell wide along y (missing at "
    "t = 0, which ends no interval)",
    cell_methods="time: mean",
)
register_variable("position", ("time", "body", "component"), LENGTH,
                  "body centre, wrapped into the box along periodic axes (it jumps by the box side "
                  "where the body crosses a periodic face)")
register_variable("orientation", ("time", "body", "component"), DIMENSIONLESS, "body axis unit vector e")
register_variable("velocity", ("time", "body", "component"), VELOCITY, "body centre-of-mass velocity")
register_variable(
    "angular_velocity", ("time", "body", "component"), ANGULAR_VELOCITY, "body angular velocity, lab frame"
)
register_variable(
    "quaternion",
    ("time", "body", "quaternion_component"),
    DIMENSIONLESS,
    "body orientation quaternion (q0, q1, q2, q3); D(q) maps lab to body frame",
)

# the variables each group of the scene's run.record samples (engine.scene.RECORD_GROUPS)
RECORDED = {
    "fluid": ("temperature", "momentum", "velocity_profile"),
    "bodies": ("position", "orientation", "velocity", "angular_velocity", "quaternion"),
    "kinetic_temperature": ("kinetic_temperature",),
    "shear_wave": ("shear_wave_amplitude",),
    "displacement": ("mean_square_displacement",),
}


def recorded_groups(scene: Scene) -> tuple[str, ...]:
    """The groups of RECORDED a run of `scene` samples: those of its run.record, the bodies'
    only where the scene has bodies."""
    return tuple(group for group in scene.run.record if group != "bodies" or scene.has_bodies)


def recorded_samples(scene: Scene) -> tuple[str, ...]:
    """The variables a run of `scene` samples: the time, then those of its recorded groups."""
    return ("time",) + tuple(name for group in recorded_groups(scene) for name in RECORDED[group])


def _dimension_sizes(scene: Scene, n_samples: int) -> dict[str, int]:
    return {
        "time": n_samples,
        "component": 3,
        "quaternion_component": 4,
        "y": scene.box[1],
        "body": len(scene.bodies),
    }


def _coordinate(dim: str, scene: Scene) -> xr.Variable:
    """The coordinate of a scene-defined dimension, with units and long_name."""
    if dim == "component":
        return xr.Variable(dim, np.array(["x", "y", "z"]), _cf_attrs(DIMENSIONLESS, "Cartesian component"))
    if dim == "quaternion_component":
        values = np.array(["q0", "q1", "q2", "q3"])
        return xr.Variable(dim, values, _cf_attrs(DIMENSIONLESS, "quaternion component"))
    if dim == "y":
        centres = np.arange(scene.box[1], dtype=float) + 0.5
        return xr.Variable(dim, centres, _cf_attrs(LENGTH, "bin centre along y"))
    if dim == "body":
        index = np.arange(len(scene.bodies), dtype=np.int64)
        return xr.Variable(dim, index, _cf_attrs(DIMENSIONLESS, "body index in the scene's bodies list"))
    raise KeyError(dim)


def _checked_samples(scene: Scene, samples: Mapping[str, Any]) -> dict[str, np.ndarray]:
    missing = [name for name in recorded_samples(scene) if name not in samples]
    if missing:
        raise ValueError(f"samples lack the variables {missing} that the scene's run.record = "
                         f"{list(scene.run.record)} records")
    unknown = [name for name in samples if name not in VARIABLES]
    if unknown:
        raise ValueError(
            f"unknown samples {unknown}: declare them with engine.io.register_variable(name, dims, units, long_name)"
        )
    arrays = {name: np.asarray(value) for name, value in samples.items()}
    time = arrays["time"]
    if time.ndim != 1:
        raise ValueError(f"samples['time'] has shape {time.shape}; expected one dimension (time)")
    if time.size == 0 or time[0] != 0.0:
        raise ValueError(f"samples['time'] = {time}: the first sample must be the initial state at time 0")
    if np.any(np.diff(time) <= 0):
        raise ValueError(f"samples['time'] = {time}: must increase strictly")
    sizes = _dimension_sizes(scene, len(time))
    for name, array in arrays.items():
        dims = VARIABLES[name].dims
        if "body" in dims and not scene.has_bodies:
            raise ValueError(f"samples[{name!r}] is a body variable but the scene has no bodies")
        if array.dtype.kind not in "biuf":
            raise ValueError(f"samples[{name!r}] has dtype {array.dtype}; expected a numeric array")
        expected = tuple(sizes.get(dim, size) for dim, size in zip(dims, array.shape))
        if array.ndim != len(dims) or array.shape != expected:
            wanted = ", ".join(f"{dim}={sizes.get(dim, '?')}" for dim in dims)
            raise ValueError(f"samples[{name!r}] has shape {array.shape}; expected ({wanted})")
        if not VARIABLES[name].defined_at_start and not np.all(np.isnan(array[0])):
            raise ValueError(f"samples[{name!r}] at time 0 = {array[0]}: it is undefined there and must be NaN")
    return arrays


# the scene's per-body parameters: variables on `body`, read by the analysis
BODY_VARIABLES = {
    "bz": (LENGTH, "semi-axis along the body axis", lambda b: b.bz),
    "bx": (LENGTH, "semi-axis perpendicular to the body axis", lambda b: b.bx),
    "B1": (VELOCITY, "first squirming mode B1 (Eq. 12)", lambda b: b.B1),
    "beta": (DIMENSIONLESS, "squirmer parameter beta = B2 / B1 (Eq. 12)", lambda b: b.beta),
}


def _body_variables(scene: Scene) -> dict[str, xr.Variable]:
    if not scene.bodies:
        return {}
    out = {}
    for name, (units, long_name, get) in BODY_VARIABLES.items():
        values = np.array([get(b) for b in scene.bodies], dtype=np.float64)
        dims = ("body",) if values.ndim == 1 else ("body", "component")
        out[name] = xr.Variable(dims, values, _cf_attrs(units, long_name))
    return out


LABEL_PREFIX = "label_"  # the scene's labels are the run file's attributes label_<name>


def labels_of_run(run: xr.Dataset) -> dict[str, Any]:
    """The scene's labels as a run file holds them: {name: value} (booleans read back as 0/1)."""
    return {key[len(LABEL_PREFIX):]: value for key, value in run.attrs.items() if key.startswith(LABEL_PREFIX)}


def scene_attrs(scene: Scene) -> dict[str, Any]:
    """A scene as flat, netCDF-safe global attributes of its run file (str, int, float, 1-D
    numeric arrays).

    Booleans become 0/1 (netCDF has no boolean attribute); the scene's labels become
    label_<name>. The bodies' parameters are not attributes but variables on the `body`
    dimension (engine.io.BODY_VARIABLES).
    ``scene_yaml`` holds the full normalised scene, so a run can be re-created from its
    output file.
    """
    f = scene.fluid
    return {
        "box": np.array(scene.box, dtype=np.int64),
        "walls": scene.walls,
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
        "run_steps": int(scene.run.steps),
        "run_seed": int(scene.run.seed),
        "run_sample_every": int(scene.run.sample_every),
        "n_bodies": len(scene.bodies),
        "steric_safety_distance": float(scene.steric.safety_distance),
        "steric_walls": int(scene.steric.walls),
        "scene_sha256": scene.fingerprint(),
        "scene_yaml": scene.to_yaml(),
        **{f"{LABEL_PREFIX}{name}": _netcdf_attr(name, value) for name, value in scene.labels},
    }


def _netcdf_attr(key: str, value) -> Any:
    """str, int, float or a 1-D numeric array; booleans become 0/1."""
    if isinstance(value, (bool, np.bool_)):
        return int(value)
    if isinstance(value, (str, int, float, np.integer, np.floating)):
        return value
    array = np.asarray(value)
    if array.ndim == 1 and array.dtype.kind in "biuf":
        return array.astype(np.int64) if array.dtype.kind == "b" else array
    raise ValueError(f"attribute {key!r} = {value!r}: netCDF attributes must be str, int, float or 1-D numeric arrays")


def _flow_field_variables(scene: Scene, blocks) -> tuple[dict[str, xr.Variable], dict[str, xr.Variable]]:
    """The body-frame flow field's block sums (engine.flow_field) as variables on
    (flow_block, flow_rho, flow_z), and their bin-centre coordinates with CF bounds."""
    flow = scene.run.flow_field
    shape = (flow.n_rho, flow.n_z)
    blocks = np.asarray(blocks, dtype=np.float64)
    if blocks.ndim != 4 or blocks.shape[1:] != (3, *shape):
        raise ValueError(f"flow_field has shape {blocks.shape}; expected (blocks, 3, {shape[0]}, {shape[1]})")
    rho_edges = np.arange(flow.n_rho + 1) * flow.spacing
    z_edges = flow.z_min + np.arange(flow.n_z + 1) * flow.spacing
    coords = {}
    for name, edges, what in (("flow_rho", rho_edges, "distance from the body axis"),
                              ("flow_z", z_edges, "position along the body axis from its centre")):
        centres = 0.5 * (edges[1:] + edges[:-1])
        coords[name] = xr.Variable(name, centres, {**_cf_attrs(LENGTH, f"bin centre: {what}"),
                                                   "bounds": f"{name}_bounds"})
    dims = ("flow_block", "flow_rho", "flow_z")
    follows = (f"body {flow.body}, a snapshot every {flow.every} steps from time {flow.after:g}, "
               f"summed over the {flow.block_samples} snapshots of a block")
    data = {
        "flow_count": xr.Variable(dims, blocks[:, 0], _cf_attrs(
            DIMENSIONLESS, f"fluid particles found in the bin; {follows}")),
        "flow_v_rho_sum": xr.Variable(dims, blocks[:, 1], _cf_attrs(
            VELOCITY, f"sum of the particles' velocity component away from the body axis; {follows}")),
        "flow_v_z_sum": xr.Variable(dims, blocks[:, 2], _cf_attrs(
            VELOCITY, f"sum of the particles' velocity component along the body axis; {follows}")),
        "flow_rho_bounds": xr.Variable(("flow_rho", "nv"), np.stack([rho_edges[:-1], rho_edges[1:]], axis=1)),
        "flow_z_bounds": xr.Variable(("flow_z", "nv"), np.stack([z_edges[:-1], z_edges[1:]], axis=1)),
    }
    return data, coords


def _dataset(scene, arrays, engine_version, git_revision, source_hash, extra_attrs, flow_field=None) -> xr.Dataset:
    data_vars = {}
    for name, array in arrays.items():
        spec = VARIABLES[name]
        data_vars[name] = xr.Variable(spec.dims, array, _cf_attrs(spec.units, spec.long_name, spec.cell_methods))
    time = data_vars.pop("time")
    if any(VARIABLES[name].cell_methods for name in data_vars):
        # each sample after the first ends a sampling interval of sample_every steps; the t = 0
        # sample ends none (bounds [0, 0])
        interval = scene.run.sample_every * scene.fluid.dt
        start = np.maximum(time.values - interval, 0.0)
        time.attrs["bounds"] = "time_bounds"
        # no attributes of its own: CF bounds inherit those of their coordinate (CF 7.1)
        data_vars["time_bounds"] = xr.Variable(("time", "nv"), np.stack([start, time.values], axis=1))
    data_vars |= _body_variables(scene)
    flow_coords = {}
    if scene.run.flow_field is not None:
        if flow_field is None:
            raise ValueError("the scene records run.flow_field: write_run needs its blocks (flow_field=...)")
        flow_vars, flow_coords = _flow_field_variables(scene, flow_field)
        data_vars |= flow_vars
    elif flow_field is not None:
        raise ValueError("flow_field given but the scene's run.flow_field is not set")
    used_dims = {dim for var in data_vars.values() for dim in var.dims}
    coords = {"time": time}
    coords |= {dim: _coordinate(dim, scene) for dim in sorted(used_dims & set(_dimension_sizes(scene, 0)) - {"time"})}
    coords |= flow_coords

    walls = "slit" if scene.has_walls else "periodic box"
    attrs = {
        "Conventions": "CF-1.10",
        "title": (
            f"squirmer-mpc run: {walls} {scene.box[0]}x{scene.box[1]}x{scene.box[2]} cells, "
            f"{scene.fluid.collision} fluid, {len(scene.bodies)} bodies"
        ),
        "source": f"squirmer-mpc engine {engine_version}",
        "engine_version": str(engine_version),
        "git_revision": str(git_revision),
        # no date: the same scene and seed give the same bytes
        "history": f"written by squirmer-mpc engine {engine_version} (python -m engine run) from the scene "
                   "in the attribute scene_yaml",
        "mpc_unit_system": UNIT_SYSTEM,
    }
    if source_hash:
        attrs["engine_source_hash"] = str(source_hash)
    attrs |= scene_attrs(scene)
    for key, value in (extra_attrs or {}).items():
        if key in attrs:
            raise ValueError(f"extra_attrs[{key!r}] would override a scene or provenance attribute")
        attrs[key] = _netcdf_attr(key, value)
    return xr.Dataset(data_vars, coords=coords, attrs=attrs)


def write_run(
    path: str | os.PathLike,
    scene: Scene,
    samples: Mapping[str, Any],
    *,
    engine_version: str,
    git_revision: str,
    source_hash: str = "",
    extra_attrs: Mapping[str, Any] | None = None,
    flow_field: np.ndarray | None = None,
) -> None:
    """Write a run's samples and provenance to `path`, atomically (a temporary beside it, then os.replace).

    `samples` maps registered variable names to arrays whose first axis is time, starting with
    the initial state at time 0 (NaN where a variable is not defined_at_start); see VARIABLES
    for their dims; `source_hash` (engine.SOURCE_HASH of the process that ran)
    becomes the attribute engine_source_hash. Raises ValueError for missing, unknown or
    misshapen samples. `flow_field`: the complete blocks of the scene's run.flow_field
    (engine.flow_field.FlowFieldSampler.blocks), written as the variables flow_count,
    flow_v_rho_sum and flow_v_z_sum on (flow_block, flow_rho, flow_z).
    """
    arrays = _checked_samples(scene, samples)
    dataset = _dataset(scene, arrays, engine_version, git_revision, source_hash, extra_attrs, flow_field)
    # a _FillValue only where values are missing (the t = 0 sample of variables undefined there)
    encoding = {name: {"_FillValue": None} for name in dataset.variables}
    for name in arrays:
        if not VARIABLES[name].defined_at_start:
            encoding[name] = {"_FillValue": np.nan}
    with atomic_path(path) as tmp:
        dataset.to_netcdf(tmp, engine="netcdf4", format="NETCDF4", encoding=encoding)


def write_cost(path: str | os.PathLike, record: Mapping[str, Any]) -> None:
    """Write a run's cost record (`runner.Runner.cost_record`) as JSON, atomically.

    The cost lives beside the run file, not in it: the run file's bytes depend only on the
    scene, its seed and the engine, whatever the thread count, the machine or its load."""
    with atomic_path(path) as tmp:
        Path(tmp).write_text(json.dumps(dict(record), indent=1, sort_keys=True) + "\n")


def read_cost(path: str | os.PathLike) -> dict[str, Any]:
    """A cost record written by write_cost (`python -m engine run --cost`)."""
    return json.loads(Path(path).read_text())


def read_run(path: str | os.PathLike) -> xr.Dataset:
    """Open a run file and load it into memory (the file is closed again)."""
    with xr.open_dataset(path, engine="netcdf4") as dataset:
        return dataset.load()


def scene_of_run(run: xr.Dataset | str | os.PathLike) -> Scene:
    """Re-create the Scene of a run from its `scene_yaml` attribute (a dataset or a path).

    The scene's MPCWarnings were shown when the run was set up and are not repeated here.
    """
    dataset = run if isinstance(run, xr.Dataset) else read_run(Path(run))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MPCWarning)
        return scene_from_dict(yaml.safe_load(dataset.attrs["scene_yaml"]))
