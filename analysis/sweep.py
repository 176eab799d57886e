"""Sweep expansion: from a study config to one engine run per grid point and seed.

A sweep config (``config/config.yaml``, ``config/paper.yaml``; schema in
``workflow/schemas/config.schema.yaml``) holds a ``base`` parameter set and named ``studies``.
Each study varies a few parameters around the base, like the paper does (Sec. VI): either as a
full product (``product: {beta: [...], aspect: [...]}``) or as a list of points
(``points: [{beta: 3.5, aspect: 3}, ...]``), optionally around its own ``fixed`` overrides of the
base. The sweep is the union of all studies, a point that several studies share counted once,
times ``seeds`` independent realisations.

Every run is named by a readable path ``aspect~2/bx~3/beta~4/.../seed~0`` that lists all grid
parameters. Numbers are rounded to ``SIGNIFICANT_DIGITS`` before they enter a path or a scene, so
that a float's last bit never makes a new run (``0.1 + 0.2`` and ``0.3`` are one point).

The initial state is the paper's (Eqs. 59-60): centres C1,2 = (Lx/2 -+ dcm/2, Ly/2, Lz/2),
axes e1,2 = (+-cos a0, 0, sin a0), a0 = (pi - theta0)/2, so that e1.e2 = cos theta0 and the two
swimmers head towards each other. Lx = Lz = round(L_factor * bz). Durations are in units of
sigma/U0 (sigma = 2 bz, U0 the analytic swimming speed, Eq. 29).
"""

from __future__ import annotations

import hashlib
import itertools
import math
import warnings
from dataclasses import dataclass

import pandas as pd
import yaml

from analysis.theory import swim_speed

SIGNIFICANT_DIGITS = 6

# The grid parameters, in path order. Every one of them appears in every run's path, so a run's
# path alone says which physics it holds.
GRID_PARAMETERS = (
    "aspect",  # bz / bx
    "bx",  # minor semi-axis (cells); bz = aspect * bx is the major one, along e
    "beta",  # B2 / B1: > 0 puller, < 0 pusher
    "B1",  # swimming mode
    "Ly",  # slit width (cells, integer)
    "walls",  # "slit": no-slip walls at y = 0, Ly; "none": periodic in y
    "wall_potential",  # steric wall potential at y = 0, Ly (kept when walls are removed)
    "L_factor",  # Lx = Lz = round(L_factor * bz)
    "theta0_over_pi",  # initial angle between e1 and e2, in units of pi
    "dcm_over_bz",  # initial centre-of-mass distance, in units of bz
    "duration",  # simulated time in units of sigma / U0
)
INTEGER_PARAMETERS = ("Ly",)
STRING_PARAMETERS = ("walls",)
BOOLEAN_PARAMETERS = ("wall_potential",)


class SweepError(ValueError):
    """A sweep that cannot be run: names the grid point, the parameter and its value."""


def rounded(value: float) -> float:
    """The canonical float of a grid value: SIGNIFICANT_DIGITS significant digits."""
    return float(f"{float(value):.{SIGNIFICANT_DIGITS}g}")


def format_value(name: str, value) -> str:
    """The text of a grid value in a run path (``4``, ``-4``, ``0.05``, ``slit``, ``true``)."""
    if name in BOOLEAN_PARAMETERS:
        return "true" if value else "false"
    if name in STRING_PARAMETERS:
        return str(value)
    return f"{rounded(value):.{SIGNIFICANT_DIGITS}g}"


def canonical_point(params: dict) -> dict:
    """A grid point with every value in its canonical type and rounding."""
    missing = [name for name in GRID_PARAMETERS if name not in params]
    if missing:
        raise SweepError(f"grid point {params!r} lacks the parameters {missing}")
    point = {}
    for name in GRID_PARAMETERS:
        value = params[name]
        if name in BOOLEAN_PARAMETERS:
            point[name] = bool(value)
        elif name in STRING_PARAMETERS:
            point[name] = str(value)
        elif name in INTEGER_PARAMETERS:
            if float(value) != int(value):
                raise SweepError(f"{name} = {value!r} must be an integer number of cells")
            point[name] = int(value)
        else:
            point[name] = rounded(value)
    return point


def point_path(point: dict) -> str:
    """The readable path of a grid point, ``aspect~2/bx~3/.../duration~6`` (no seed)."""
    return "/".join(f"{name}~{format_value(name, point[name])}" for name in GRID_PARAMETERS)


def run_path(point: dict, seed_index: int) -> str:
    return f"{point_path(point)}/seed~{seed_index}"


def parse_run_path(path: str) -> tuple[dict, int]:
    """(grid point, seed index) of a run path: the inverse of run_path."""
    fields = dict(part.split("~", 1) for part in path.strip("/").split("/"))
    try:
        seed_index = int(fields.pop("seed"))
        raw = {name: fields.pop(name) for name in GRID_PARAMETERS}
    except (KeyError, ValueError) as error:
        raise SweepError(f"run path {path!r} is not of the form {'~.../'.join(GRID_PARAMETERS)}~.../seed~N: {error}") from None
    if fields:
        raise SweepError(f"run path {path!r} has unknown parameters {sorted(fields)}")
    point = {}
    for name, text in raw.items():
        if name in BOOLEAN_PARAMETERS:
            point[name] = text == "true"
        elif name in STRING_PARAMETERS:
            point[name] = text
        elif name in INTEGER_PARAMETERS:
            point[name] = int(text)
        else:
            point[name] = float(text)
    return canonical_point(point), seed_index


def engine_seed(point: dict, seed_index: int) -> int:
    """The engine's seed of one realisation: a hash of the grid point and the seed index, so
    that every run has its own stream and the same run always gets the same one."""
    digest = hashlib.sha256(run_path(point, seed_index).encode()).digest()
    return int.from_bytes(digest[:4], "big")


# --------------------------------------------------------------------------------------------
# Studies -> grid points


def study_points(base: dict, study: dict) -> list[dict]:
    """The grid points of one study: its ``product`` and its ``points``, around the base with
    the study's ``fixed`` overrides."""
    centre = {**base, **study.get("fixed", {})}
    points = []
    product = study.get("product", {})
    if product:
        names = list(product)
        for values in itertools.product(*(product[name] for name in names)):
            points.append({**centre, **dict(zip(names, values))})
    for overrides in study.get("points", []):
        points.append({**centre, **overrides})
    if not product and "points" not in study:
        points.append(centre)  # a study of the centre alone
    return points


def expand_points(config: dict) -> dict[str, dict]:
    """All grid points of a config, keyed by their path; each knows the studies it belongs to
    and its number of seeds: the config's `seeds`, or a study's own where it asks for them (a
    point in several studies gets the most of theirs)."""
    grid: dict[str, dict] = {}
    for study_name, study in config["studies"].items():
        for params in study_points(config["base"], study):
            try:
                point = canonical_point(params)
            except SweepError as error:
                raise SweepError(f"study {study_name!r}: {error}") from None
            path = point_path(point)
            entry = grid.setdefault(path, {**point, "studies": [], "seeds": 0})
            if study_name not in entry["studies"]:
                entry["studies"].append(study_name)
            entry["seeds"] = max(entry["seeds"], study.get("seeds", config["seeds"]))
    return grid


# --------------------------------------------------------------------------------------------
# Grid point -> physical scene


@dataclass(frozen=True)
class PairGeometry:
    """Derived quantities of a two-squirmer grid point (MPC units)."""

    bx: float
    bz: float
    box: tuple[int, int, int]
    sigma: float  # 2 bz
    U0: float  # analytic swimming speed, Eq. 29
    time_unit: float  # sigma / U0
    positions: tuple[tuple[float, ...], tuple[float, ...]]
    orientations: tuple[tuple[float, ...], tuple[float, ...]]


def pair_geometry(point: dict) -> PairGeometry:
    """The initial state of Eqs. 59-60 for a grid point."""
    bx = point["bx"]
    bz = rounded(point["aspect"] * bx)
    L = int(round(point["L_factor"] * bz))
    Ly = point["Ly"]
    sigma = 2.0 * bz
    U0 = float(swim_speed(bz, bx, point["B1"]))
    dcm = point["dcm_over_bz"] * bz
    alpha0 = (math.pi - point["theta0_over_pi"] * math.pi) / 2.0
    c, s = math.cos(alpha0), math.sin(alpha0)
    positions = (
        (round(L / 2 - dcm / 2, 9), Ly / 2, L / 2),
        (round(L / 2 + dcm / 2, 9), Ly / 2, L / 2),
    )
    orientations = ((round(c, 12), 0.0, round(s, 12)), (round(-c, 12), 0.0, round(s, 12)))
    return PairGeometry(bx, bz, (L, Ly, L), sigma, U0, sigma / U0, positions, orientations)


def run_length(point: dict, dt: float, samples_per_time_unit: float) -> tuple[int, int]:
    """(steps, sample_every) for a point, sampled at least ``samples_per_time_unit`` times per
    sigma/U0: steps is the smallest multiple of sample_every reaching duration sigma/U0, so
    the last sample lies at or past the end of the common time axis (a run that stopped
    short of it would lose the axis' last point)."""
    geometry = pair_geometry(point)
    steps_per_unit = geometry.time_unit / dt
    needed = math.ceil(point["duration"] * steps_per_unit - 1e-9)
    sample_every = min(max(1, math.floor(steps_per_unit / samples_per_time_unit)), needed)
    return sample_every * math.ceil(needed / sample_every), sample_every


def build_scene(point: dict, seed: int, template: dict, samples_per_time_unit: float) -> dict:
    """The engine's scene dict (the YAML of ``python -m engine run``) of one run."""
    geometry = pair_geometry(point)
    fluid = dict(template["fluid"])
    steps, sample_every = run_length(point, fluid["dt"], samples_per_time_unit)
    bodies = [
        {
            "bz": geometry.bz,
            "bx": geometry.bx,
            "B1": point["B1"],
            "beta": point["beta"],
            "position": list(position),
            "orientation": list(orientation),
        }
        for position, orientation in zip(geometry.positions, geometry.orientations)
    ]
    steric = dict(template.get("steric") or {})
    steric["walls"] = point["wall_potential"]
    return {
        "box": list(geometry.box),
        "walls": point["walls"],
        "fluid": fluid,
        "run": {"steps": steps, "seed": seed, "sample_every": sample_every},
        "bodies": bodies,
        "steric": steric,
    }


def run_labels(point: dict, seed_index: int) -> dict:
    """The scene's `labels` of one run: its grid point and seed index, which the engine writes
    into the run file (attributes label_<name>) for the analysis to read back
    (`point_of_run`)."""
    return {**canonical_point(point), "seed_index": int(seed_index)}


def point_of_run(labels: dict) -> tuple[dict, int]:
    """(grid point, seed index) from a run file's labels (engine.io.labels_of_run); the inverse
    of run_labels. Raises SweepError naming what is missing."""
    missing = [name for name in (*GRID_PARAMETERS, "seed_index") if name not in labels]
    if missing:
        raise SweepError(f"the run file has no labels {missing} (attributes label_<name>): it was not "
                         "planned by this sweep, or by an older one (rerun it)")
    return canonical_point(labels), int(labels["seed_index"])


# --------------------------------------------------------------------------------------------
# The engine's validation, before any job starts


def check_scene(scene: dict) -> list[str]:
    """Validate a scene with the engine's own checks (engine.scene.scene_from_dict: schema,
    bodies inside the slit, no overlap of the steric shapes or their periodic images, ...).
    Raises the engine's SceneError (a ValueError naming key and value); returns the texts of
    the engine's warnings (MPCWarning: runs, but outside the paper's regime)."""
    from engine.scene import scene_from_dict

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        scene_from_dict(scene)
    return [str(w.message) for w in caught]


# --------------------------------------------------------------------------------------------
# The sweep table


def core_hours(steps: int, particles: float, ns_per_particle_step: float, parallel_efficiency: float) -> float:
    """Estimated core-hours of a run: steps * particles * ns / 3.6e12, divided by the parallel
    efficiency of the threads it runs on (1 for one thread)."""
    return steps * particles * ns_per_particle_step / 3.6e12 / parallel_efficiency


def expand_sweep(config: dict, template: dict) -> pd.DataFrame:
    """The sweep table: one row per run, indexed by its path, with the grid parameters, the
    seed, the derived geometry, the run length and the cost estimate. Every grid point's scene
    is checked by the engine here, so a bad point fails before any job starts (SweepError
    naming the point); the engine's warnings go into the column ``warnings``."""
    engine = config["engine"]
    samples = config["sampling"]["samples_per_time_unit"]
    density = template["fluid"]["density"]
    threads = engine["threads"]
    efficiency = engine["parallel_efficiency"] if threads > 1 else 1.0
    rows = []
    for path, entry in expand_points(config).items():
        point = {name: entry[name] for name in GRID_PARAMETERS}
        try:
            geometry = pair_geometry(point)
            # the seed changes neither the geometry nor the validity: check one scene per point
            point_warnings = check_scene(build_scene(point, 0, template, samples))
        except ValueError as error:  # SweepError, the engine's SceneError, a bad U0
            raise SweepError(f"grid point {path} (studies {entry['studies']}): {error}") from None
        for seed_index in range(entry["seeds"]):
            seed = engine_seed(point, seed_index)
            scene = build_scene(point, seed, template, samples) | {"labels": run_labels(point, seed_index)}
            Lx, Ly, Lz = scene["box"]
            particles = density * Lx * Ly * Lz
            steps = scene["run"]["steps"]
            cost = core_hours(steps, particles, engine["cost_ns_per_particle_step"], efficiency)
            rows.append(
                {
                    "run": f"{path}/seed~{seed_index}",
                    "point": path,
                    **point,
                    "seed_index": seed_index,
                    "seed": seed,
                    "bz": geometry.bz,
                    "Lx": Lx,
                    "Lz": Lz,
                    "U0": geometry.U0,
                    "sigma": geometry.sigma,
                    "steps": steps,
                    "sample_every": scene["run"]["sample_every"],
                    "particles": particles,
                    "core_hours": cost,
                    "mem_mb": memory_mb(particles, engine["memory_bytes_per_particle"], engine["memory_base_mb"]),
                    "studies": ",".join(entry["studies"]),
                    "warnings": "\n".join(point_warnings),
                    "scene_yaml": yaml.safe_dump(scene, sort_keys=False, default_flow_style=None),
                }
            )
    if not rows:
        raise SweepError("the sweep has no runs")
    return pd.DataFrame(rows).set_index("run")


def swept_parameters(table: pd.DataFrame) -> list[str]:
    """The grid parameters that take more than one value in the sweep (its dimensions)."""
    return [name for name in GRID_PARAMETERS if table[name].nunique() > 1]


def runtime_minutes(core_hours_: float, threads: int, safety_factor: float, minimum: float = 10.0) -> int:
    """Wall-clock limit of a run job (the rule's `runtime` resource): the estimated time on its
    threads times a safety factor, at least `minimum` minutes (numba compiles, I/O)."""
    return int(math.ceil(max(minimum, 60.0 * core_hours_ / threads * safety_factor)))


def memory_mb(particles: float, bytes_per_particle: float, base_mb: float) -> int:
    """Memory of a run job (the rule's `mem_mb` resource): a base plus a cost per particle."""
    return int(math.ceil(base_mb + particles * bytes_per_particle / 2**20))


def wall_minutes(core_hours_, cores: int, threads: int) -> float:
    """Estimated wall time of runs of the given core-hours on `cores` cores, `threads` each.

    The runs share cores // threads slots; longest first, each to the slot free soonest
    (Graham's LPT rule, what a scheduler that starts the next job as a slot frees does
    to within 4/3). An odd number of equal runs on two slots leaves one running alone at the
    end, which the plain core-hours / cores misses.
    """
    threads = max(1, min(threads, cores))  # Snakemake scales a rule's threads down to the cores
    slots = [0.0] * (cores // threads)
    for hours in sorted(core_hours_, reverse=True):
        k = slots.index(min(slots))
        slots[k] += hours / threads
    return 60.0 * max(slots)


def seeds_text(table: pd.DataFrame) -> str:
    """The seeds per grid point of a sweep table: "5 seeds", or "5 to 10 seeds" where a study
    asks for more than the others."""
    per_point = table.groupby("point").size()
    low, high = int(per_point.min()), int(per_point.max())
    return f"{low} seeds" if low == high else f"{low} to {high} seeds"


def describe(table: pd.DataFrame, existing=frozenset(), cores: int | None = None, threads: int = 1) -> str:
    """The line printed before any job starts: runs, points, seeds, cost; with ``existing``
    (the runs whose run.nc this engine has made already) also what is left to make; with
    ``cores`` the estimated wall time of what is left on that many cores."""
    text = (
        f"Sweep: {len(table)} runs ({table['point'].nunique()} grid points x {seeds_text(table)}), "
        f"estimated {table['core_hours'].sum():.3g} core-hours in all"
    )
    todo = table.loc[~table.index.isin(list(existing))]
    if len(todo) < len(table):
        text += (
            f"; {len(table) - len(todo)} made by this engine already, {len(todo)} to make "
            f"({todo['core_hours'].sum():.3g} core-hours)"
        )
    if cores and len(todo):
        text += (f"; about {wall_minutes(todo['core_hours'], cores, threads):.0f} min of runs on "
                 f"{cores} core{'s' if cores > 1 else ''}")
    return text
