"""Aggregation of the sweep: per-run observables, then statistics over seeds on tU0/sigma.

Two steps, each a Snakemake rule:

1. ``reduce_run(run, label)``: one engine run file (whose labels name its grid point and
   seed index) -> a small observables dataset: the alignment cos theta = e1.e2, the
   surface-to-surface distance d_s and the swimming speed e.U of each body in units of U0,
   against the reduced time tau = t U0/sigma (sigma = 2 bz, U0 the analytic swimming speed,
   Eq. 29), with the grid point as attributes.
2. ``aggregate_timeseries(observables, samples_per_time_unit)``: all runs -> one dataset whose
   dimensions are the grid parameters, ``seed`` and ``tau`` (the common time axis): the per-seed
   series and their mean, standard deviation and count over seeds.

A sweep is usually sparse (one study varies beta, another theta0, ...): the dataset spans the
full product of the values each parameter takes, and the combinations no study asked for are
NaN with count 0.
"""

from __future__ import annotations

import collections
import os

import numpy as np
import xarray as xr

from engine.atomic import atomic_path
from engine.io import labels_of_run
from analysis.sweep import BOOLEAN_PARAMETERS, GRID_PARAMETERS, SweepError, point_of_run, rounded
from analysis.theory import swim_speed

OBSERVABLES = ("cos_theta", "surface_distance", "swimming_speed")
TAU_ATTRS = {"units": "1", "long_name": "reduced time t U0 / sigma (sigma = 2 bz)"}
OBSERVABLE_ATTRS = {
    "cos_theta": {"units": "1", "long_name": "alignment cos theta = e1 . e2"},
    "surface_distance": {"units": "a (MPC cell size)", "long_name": "surface-to-surface distance d_s of the two bodies"},
    "swimming_speed": {"units": "U0", "long_name": "swimming speed e . U in units of the analytic U0"},
}


class AggregationError(ValueError):
    """Run files that do not fit together; the message names the file and the value."""


# --------------------------------------------------------------------------------------------
# 1. One run -> its observables


def reduce_run(run: xr.Dataset, label: str) -> xr.Dataset:
    """The observables of one engine run (contract layout) on tau = t U0/sigma.

    The run's grid point and realisation come from the run file itself, from the labels the
    sweep gave its scene (analysis.sweep.run_labels); `label` names the run in messages and
    attributes. The time axis starts with the initial state at tau = 0 (the run file's first
    sample). Raises AggregationError if the file has no such labels, if its bodies are not
    those of its grid point, or if it has no t = 0 sample (an older engine's file: rerun it)."""
    from analysis import observables

    try:
        point, seed_index = point_of_run(labels_of_run(run))
    except SweepError as error:
        raise AggregationError(f"run {label}: {error}") from None
    bz, bx, B1, beta = (float(run[k].values[0]) for k in ("bz", "bx", "B1", "beta"))
    expected = {"bz": rounded(point["aspect"] * point["bx"]), "bx": point["bx"], "B1": point["B1"], "beta": point["beta"]}
    found = {"bz": bz, "bx": bx, "B1": B1, "beta": beta}
    for key in expected:
        if not np.isclose(found[key], expected[key], rtol=1e-9, atol=1e-12):
            raise AggregationError(f"run {label}: the run file has {key} = {found[key]}, its grid point says "
                                   f"{expected[key]}")
    if float(run.time[0]) != 0.0:
        raise AggregationError(f"run {label}: its first sample is at t = {float(run.time[0])}, not the initial "
                               "state at t = 0 (a run file from an older engine): rerun it")
    sigma = 2.0 * bz
    U0 = float(swim_speed(bz, bx, B1))
    tau = run["time"].values * U0 / sigma
    values = {
        "cos_theta": observables.cos_theta(run),
        "surface_distance": observables.surface_distance(run),
        "swimming_speed": observables.swimming_speed(run) / U0,
    }
    data = {}
    for name, array in values.items():
        dims = tuple("tau" if d == "time" else d for d in array.dims)
        data[name] = (dims, np.asarray(array.values, dtype=float), OBSERVABLE_ATTRS[name])
    attrs = {name: (int(point[name]) if name in BOOLEAN_PARAMETERS else point[name]) for name in GRID_PARAMETERS}
    attrs |= {
        "run": label,
        "seed_index": int(seed_index),
        "engine_seed": int(run.attrs.get("run_seed", -1)),
        "bz": bz,
        "sigma": sigma,
        "U0": U0,
        "engine_version": str(run.attrs.get("engine_version", "unknown")),
        "git_revision": str(run.attrs.get("git_revision", "unknown")),
    }
    return xr.Dataset(data, coords={"tau": ("tau", tau, TAU_ATTRS)}, attrs=attrs)


# --------------------------------------------------------------------------------------------
# 2. All runs -> statistics over seeds


def common_axis(duration: float, samples_per_time_unit: float) -> np.ndarray:
    """tau = 0, 1/n, 2/n, ... up to the duration (n samples per sigma/U0), rounded so that
    equal axes compare equal."""
    count = int(np.floor(duration * samples_per_time_unit + 1e-9))
    return np.round(np.arange(count + 1) / samples_per_time_unit, 10)


def on_common_axis(run: xr.Dataset, tau: np.ndarray) -> xr.Dataset:
    """A run's observables interpolated linearly onto tau; NaN outside the sampled range."""
    return run.interp(tau=tau, method="linear", kwargs={"fill_value": np.nan})


def _grid_coordinates(run: xr.Dataset) -> dict:
    coords = {}
    for name in GRID_PARAMETERS:
        value = run.attrs[name]
        coords[name] = bool(value) if name in BOOLEAN_PARAMETERS else value
    coords["seed"] = int(run.attrs["seed_index"])
    return coords


def per_seed_series(runs: list[xr.Dataset], tau: np.ndarray) -> xr.Dataset:
    """The runs on the common axis, with dims (*GRID_PARAMETERS, seed, tau); the swimming
    speed is the mean of both bodies. Combinations that no run has are NaN."""
    if not runs:
        raise AggregationError("no runs to aggregate")
    stacked = []
    seen = {}
    for run in runs:
        coords = _grid_coordinates(run)
        key = tuple(coords.values())
        if key in seen:
            raise AggregationError(f"runs {seen[key]} and {run.attrs['run']} are the same grid point and seed")
        seen[key] = run.attrs["run"]
        series = on_common_axis(run[list(OBSERVABLES)], tau)
        series["swimming_speed"] = series["swimming_speed"].mean("body", skipna=False)
        stacked.append(series.expand_dims("run").assign_coords({k: ("run", [v]) for k, v in coords.items()}))
    combined = xr.concat(stacked, dim="run", data_vars="all", coords="different", compat="equals", join="exact")
    combined = combined.set_index(run=[*GRID_PARAMETERS, "seed"]).unstack("run")
    combined = combined.transpose(*GRID_PARAMETERS, "seed", "tau")
    for name in OBSERVABLES:
        combined[name].attrs = dict(OBSERVABLE_ATTRS[name])
    combined["seed"].attrs = {"long_name": "seed index of the realisation (the engine seed is a hash of point and index)"}
    return combined


def seed_statistics(series: xr.DataArray) -> dict[str, xr.DataArray]:
    """Mean, sample standard deviation (ddof = 1; NaN below two seeds) and count over seeds."""
    count = series.notnull().sum("seed")
    mean = series.mean("seed", skipna=True)
    std = series.std("seed", ddof=1, skipna=True).where(count >= 2)
    return {"mean": mean.where(count > 0), "std": std, "count": count.astype(np.int32)}


def aggregate_timeseries(runs: list[xr.Dataset], samples_per_time_unit: float) -> xr.Dataset:
    """The aggregate dataset of a sweep: per-seed series and seed statistics on tU0/sigma."""
    duration = max(float(run.attrs["duration"]) for run in runs)
    tau = common_axis(duration, samples_per_time_unit)
    per_seed = per_seed_series(runs, tau)
    out = per_seed.copy()
    for name in OBSERVABLES:
        for statistic, values in seed_statistics(per_seed[name]).items():
            attrs = dict(OBSERVABLE_ATTRS[name])
            attrs["long_name"] = f"{statistic} over seeds of the {attrs['long_name']}"
            if statistic == "count":
                attrs["units"] = "1"
            out[f"{name}_{statistic}"] = values.assign_attrs(attrs)
    out["tau"].attrs = dict(TAU_ATTRS)
    out.attrs = {
        "title": "two squirmers in a slit: seed statistics on the common time axis",
        "samples_per_time_unit": float(samples_per_time_unit),
        "grid_parameters": " ".join(GRID_PARAMETERS),
        "runs": len(runs),
        "engine_versions": " ".join(sorted({str(r.attrs["engine_version"]) for r in runs})),
    }
    return out


# --------------------------------------------------------------------------------------------
# Files


def engines_of_runs(cost_records) -> str:
    """The engine (version+source hash) that made the runs of these cost records (`python -m
    engine run --cost`), or each engine with its count of runs, most first; "unknown" without
    records. A summary or figure redrawn later names the runs' engine, not the engine of the day."""
    engines = collections.Counter(f"{r['engine_version']}+{r['engine_source_hash']}" for r in cost_records)
    if len(engines) <= 1:
        return next(iter(engines), "unknown")
    return "; ".join(f"{engine} ({n} run{'s' if n != 1 else ''})" for engine, n in engines.most_common())


def threads_of_runs(cost_records) -> str:
    """How many threads the runs of these cost records used: "1 thread each", or each count with
    its number of runs, fewest threads first (a sweep's last run often gets both cores);
    "threads unknown" without records or where a record lacks its count. Taken from the records,
    not the config, which may have been overridden on the command line (`--set-threads`)."""
    counts = collections.Counter(r.get("threads") for r in cost_records)
    if not counts or None in counts:
        return "threads unknown"
    if len(counts) == 1:
        (threads,) = counts
        return f"{threads} thread{'s' if threads != 1 else ''} each"
    return ", ".join(f"{n} with {threads} thread{'s' if threads != 1 else ''}"
                     for threads, n in sorted(counts.items()))


def read_observables(paths) -> list[xr.Dataset]:
    runs = []
    for path in paths:
        with xr.open_dataset(path) as dataset:
            runs.append(dataset.load())
    return runs


def write_netcdf(dataset: xr.Dataset, path) -> None:
    """Write compressed and atomically (a temporary name, then os.replace)."""
    path = os.fspath(path)
    encoding = {
        name: {"zlib": True, "complevel": 4}
        for name, variable in dataset.data_vars.items()
        if variable.dtype.kind in "fiu"
    }
    with atomic_path(path) as tmp:
        dataset.to_netcdf(tmp, engine="netcdf4", encoding=encoding)


def open_timeseries(path) -> xr.Dataset:
    """Read an aggregate file back, with the boolean grid coordinates as booleans again."""
    with xr.open_dataset(path) as dataset:
        dataset = dataset.load()
    for name in BOOLEAN_PARAMETERS:
        if name in dataset.coords and dataset[name].dtype != bool:
            dataset = dataset.assign_coords({name: dataset[name].astype(bool)})
    return dataset
