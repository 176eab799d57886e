"""What each resolution choice costs and what it buys: the pure part of the speed–accuracy study.

The workflow target `speed_accuracy` (workflow/rules/speed_accuracy.smk, docs/records/speed_accuracy.md)
runs one engine job per *setting* (a point of a grid of resolution knobs) and measures, per job,
an observable against its theory and the job's cost. This module holds everything that does not
run the engine:

* the grid: `expand_grid` turns a grid of config/speed_accuracy.yaml into settings (one dict per
  job, with the run sized by the functions below), `job_id` names them;
* sizing: `poiseuille_sizing` (force and steps of a Poiseuille run for a target statistical
  error of η) and `swim_sizing` (steps of a swimming run for a target error of ⟨e·U⟩);
* scenes: `poiseuille_scene`, `body_scene`, `setting_scene` (engine scene dicts of a setting);
* cost accounting: `core_seconds_per_time_unit`, `ns_per_particle_step`;
* errors: `relative_error`, `errors_against_finest` (for an observable without theory);
* choice: `pareto_front`, `recommend`, `recommendations_markdown` (with `table_markdown`, every
  setting as a Markdown table).

Units are MPC units (a = m = kT = 1). Errors are relative: value / reference − 1.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd

from analysis.theory import srd_viscosity, swim_speed, translational_friction

__all__ = [
    "SpeedAccuracyInputError",
    "OBSERVABLES",
    "job_id",
    "expand_grid",
    "grid_observables",
    "poiseuille_sizing",
    "swim_sizing",
    "equipartition_sizing",
    "poiseuille_scene",
    "body_scene",
    "setting_scene",
    "core_seconds_per_time_unit",
    "ns_per_particle_step",
    "relative_error",
    "errors_against_finest",
    "pareto_front",
    "recommend",
    "recommendations_markdown",
    "table_markdown",
]


MIN_ANALYSED_RELAXATION_TIMES = 20.0


class SpeedAccuracyInputError(ValueError):
    """A grid, a setting or a table is unusable; the message names the offending item."""


# observable -> (what it is, what the error is measured against)
OBSERVABLES = {
    "viscosity_srd": ("η of plain SRD from Poiseuille flow", "theory: Kikuchi/Tüzel formula"),
    "viscosity_srda": ("η of SRD+a from Poiseuille flow", "finest setting of the grid (no theory)"),
    "swim_speed": ("⟨e·U⟩ of a squirmer, β = 0", "theory: U0 of Eq. 29 (Keller–Wu)"),
    "omega_axial_swimming": ("⟨Ω_b,z²⟩ I_z/kT of the swimming squirmer", "theory: equipartition (ratio 1)"),
    "equipartition_U": ("⟨U²⟩ M/kT′ of a passive spheroid, pooled x, y, z", "theory: equipartition (ratio 1)"),
    "equipartition_omega_perp": ("⟨Ω_b⊥²⟩ I⊥/kT of a passive spheroid", "theory: equipartition (ratio 1)"),
    "equipartition_omega_axial": ("⟨Ω_b,z²⟩ I_z/kT of a passive spheroid", "theory: equipartition (ratio 1)"),
}
OBSERVABLES_OF_KIND = {
    "poiseuille": None,  # viscosity_srd or viscosity_srda, by the collision rule
    "swim": ("swim_speed", "omega_axial_swimming"),
    "passive": ("equipartition_U", "equipartition_omega_perp", "equipartition_omega_axial"),
}


def _positive(value, name):
    try:
        value = float(value)
    except (TypeError, ValueError) as err:
        raise SpeedAccuracyInputError(f"{name} must be a number, got {value!r}") from err
    if not (math.isfinite(value) and value > 0.0):
        raise SpeedAccuracyInputError(f"{name} must be finite and > 0, got {value!r}")
    return value


def _number_text(x) -> str:
    """A knob value as it appears in a job name: 0.02 -> '0.02', 10.0 -> '10'."""
    return f"{float(x):g}"


# --- the grid --------------------------------------------------------------------------------


def job_id(setting: Mapping) -> str:
    """The job's name, from its knobs and the target error its run is sized for:
    e.g. 'poiseuille/srd+a_n10_dt0.02_e0.025_t1', 'swim/bx3_e0.08_t1'."""
    kind = setting["kind"]
    threads = f"e{_number_text(setting['target_error'])}_t{int(setting['threads'])}"
    if kind == "poiseuille":
        return (f"poiseuille/{setting['collision']}_n{_number_text(setting['density'])}"
                f"_dt{_number_text(setting['dt'])}_{threads}")
    if kind in ("swim", "passive"):
        side = f"_L{int(setting['box'][0])}" if setting.get("box_study") else ""
        return f"{kind}/bx{_number_text(setting['bx'])}{side}_{threads}"
    raise SpeedAccuracyInputError(f"setting kind = {kind!r}: expected 'poiseuille', 'swim' or 'passive'")


def poiseuille_sizing(*, eta_prior, density, ly, volume, dt, v_max, target_error, noise_factor=1.3,
                      discard_relaxation_times=8.0, samples_per_relaxation_time=4.0):
    """Force and length of a Poiseuille run that measures η to a relative error `target_error`.

    The steady peak is v_max = ρ g Ly²/(8η), so g = 8 η v_max/(ρ Ly²). The noise of the
    curvature is dominated by the slowest shear mode (variance 2kT/(ρV) of v_max, relaxation
    time τ₁ = ρ Ly²/(π² η)): after an analysed length T the relative error of η is about
    noise_factor · sqrt(4 kT τ₁/(ρ V T)) / v_max (docs/records/validation_fluid.md, "Sizing": measured
    errors were 10–40 % above the bare estimate, hence noise_factor), and never less than
    MIN_ANALYSED_RELAXATION_TIMES τ₁ (ten blocks of two τ₁ for the block error). The run adds the
    transient the analysis discards (`discard_relaxation_times` τ₁).

    eta_prior: the expected η (it sets g and τ₁ only; the run measures η).
    Returns dict(force, steps, sample_every, relaxation_time, analysed_time).
    """
    eta = _positive(eta_prior, "eta_prior")
    rho = _positive(density, "density")
    ly = _positive(ly, "ly")
    volume = _positive(volume, "volume")
    dt = _positive(dt, "dt")
    v_max = _positive(v_max, "v_max")
    target = _positive(target_error, "target_error")
    noise_factor = _positive(noise_factor, "noise_factor")
    tau1 = rho * ly * ly / (math.pi**2 * eta)
    analysed = 4.0 * noise_factor**2 * tau1 / (rho * volume * (v_max * target) ** 2)
    analysed = max(analysed, MIN_ANALYSED_RELAXATION_TIMES * tau1)
    sample_every = max(1, int(round(tau1 / (samples_per_relaxation_time * dt))))
    steps = math.ceil((analysed + discard_relaxation_times * tau1) / (dt * sample_every)) * sample_every
    return {"force": 8.0 * eta * v_max / (rho * ly * ly), "steps": int(steps), "sample_every": sample_every,
            "relaxation_time": tau1, "analysed_time": analysed}


def swim_sizing(*, bz, bx, B1, eta_prior, dt, target_error, noise_factor=1.0, discard_time=20.0, kT=1.0):
    """Steps of a swimming run that measure ⟨e·U⟩ to a relative error `target_error` of U0.

    The time average of a velocity over T has the variance 2 D/T, D = kT/ξt∥ the diffusion
    coefficient along the axis (Perrin's friction with η = eta_prior; a periodic box lowers D,
    so this errs on the long side). Returns dict(steps, analysed_time, U0).
    """
    dt = _positive(dt, "dt")
    target = _positive(target_error, "target_error")
    discard = float(discard_time)
    if not (math.isfinite(discard) and discard >= 0.0):
        raise SpeedAccuracyInputError(f"discard_time must be >= 0, got {discard_time!r}")
    u0 = float(swim_speed(bz, bx, B1))
    along, _ = translational_friction(bz, bx, _positive(eta_prior, "eta_prior"))
    diffusion = _positive(kT, "kT") / float(along)
    analysed = 2.0 * _positive(noise_factor, "noise_factor") ** 2 * diffusion / (target * u0) ** 2
    return {"steps": int(math.ceil((analysed + discard) / dt)), "analysed_time": analysed, "U0": u0}


def equipartition_sizing(*, dt, target_error, steps_per_correlation=40, discard_time=10.0):
    """Steps of a passive run that measure ⟨Ω²⟩I/kT to `target_error`.

    The square of a Gaussian variable has relative variance 2; the angular velocity relaxes in
    I/ξ_r ≈ 10–40 steps (docs/records/validation_bodies.md), so a run of n steps holds about
    n/(2 · steps_per_correlation) independent samples.
    """
    dt = _positive(dt, "dt")
    target = _positive(target_error, "target_error")
    n = 2.0 * 2.0 * _positive(steps_per_correlation, "steps_per_correlation") / target**2
    return {"steps": int(math.ceil(n + float(discard_time) / dt)), "analysed_time": n * dt}


def _fluid_block(grid):
    fluid = grid.get("fluid")
    if fluid is None:
        raise SpeedAccuracyInputError("grid has no 'fluid' block (angle, kT, thermostat)")
    return fluid


def _poiseuille_setting(block, fluid, collision, density, dt, threads):
    """One Poiseuille setting, its force and length sized for the collision rule's target error."""
    rules = block["collisions"]
    if collision not in rules:
        raise SpeedAccuracyInputError(f"collision = {collision!r}: not among poiseuille.collisions {sorted(rules)}")
    rule = rules[collision]
    box = [int(n) for n in block["box"]]
    # the plain-SRD formula, scaled for SRD+a (no theory): a prior that sizes the run only
    eta_prior = float(srd_viscosity(density, fluid["angle"], dt, kT=fluid["kT"]))
    eta_prior *= float(rule.get("viscosity_prior_factor", 1.0))
    sizing = poiseuille_sizing(eta_prior=eta_prior, density=density, ly=box[1], volume=box[0] * box[1] * box[2],
                               dt=dt, v_max=block["v_max"], target_error=rule["target_error"],
                               noise_factor=block.get("noise_factor", 1.3))
    return {"kind": "poiseuille", "collision": collision, "density": float(density), "dt": float(dt),
            "threads": int(threads), "box": box, "angle": float(fluid["angle"]), "kT": float(fluid["kT"]),
            "thermostat": fluid["thermostat"], "force": round(sizing["force"], 8), "steps": sizing["steps"],
            "sample_every": sizing["sample_every"], "eta_prior": round(eta_prior, 6),
            "target_error": float(rule["target_error"]), "seed": int(block.get("seed", 1))}


def _poiseuille_settings(grid):
    block = grid.get("poiseuille")
    if not block:
        return []
    fluid = _fluid_block(grid)
    return [_poiseuille_setting(block, fluid, collision, density, dt, threads)
            for collision in block["collisions"] for density in block["density"] for dt in block["dt"]
            for threads in block.get("threads", [1])]


def _thread_settings(grid):
    """One Poiseuille point of the grid, once per thread count: what a second thread buys."""
    block = grid.get("threads")
    if not block:
        return []
    if not grid.get("poiseuille"):
        raise SpeedAccuracyInputError("grid has 'threads' but no 'poiseuille' block to take the setting from")
    point = block["setting"]
    poiseuille = grid["poiseuille"]
    if "target_error" in block:  # a shorter run: these jobs measure the cost, not the error
        rules = poiseuille["collisions"]
        if point["collision"] not in rules:
            raise SpeedAccuracyInputError(f"threads.setting.collision = {point['collision']!r}: not among "
                                          f"poiseuille.collisions {sorted(rules)}")
        rules = {**rules, point["collision"]: {**rules[point["collision"]], "target_error": block["target_error"]}}
        poiseuille = {**poiseuille, "collisions": rules}
    return [_poiseuille_setting(poiseuille, _fluid_block(grid), point["collision"], point["density"],
                                point["dt"], threads) for threads in block["threads"]]


def _body_settings(grid, kind):
    block = grid.get(kind)
    if not block:
        return []
    fluid = _fluid_block(grid)
    settings = []
    # box_over_bz: one value, or a list (a box-size study: the job names then carry the side L)
    ratios = block["box_over_bz"]
    box_study = isinstance(ratios, (list, tuple))
    for bx in block["bx"]:
        bz = float(block["aspect"]) * float(bx)
        if kind == "swim":
            sizing = swim_sizing(bz=bz, bx=bx, B1=block["B1"], eta_prior=block["eta_prior"], dt=block["dt"],
                                 target_error=block["target_error"], noise_factor=block.get("noise_factor", 1.0),
                                 discard_time=block["discard_time"], kT=fluid["kT"])
            B1 = float(block["B1"])
        else:
            sizing = equipartition_sizing(dt=block["dt"], target_error=block["target_error"],
                                          discard_time=block["discard_time"])
            B1 = 0.0
        for ratio in (ratios if box_study else [ratios]):
            side = int(math.ceil(float(ratio) * bz))
            for threads in block.get("threads", [1]):
                setting = {
                    "kind": kind, "bx": float(bx), "bz": bz, "B1": B1, "beta": float(block.get("beta", 0.0)),
                    "box": [side, side, side], "density": float(block["density"]), "dt": float(block["dt"]),
                    "collision": block["collision"], "threads": int(threads), "angle": float(fluid["angle"]),
                    "kT": float(fluid["kT"]), "thermostat": fluid["thermostat"], "steps": sizing["steps"],
                    "discard_time": float(block["discard_time"]), "target_error": float(block["target_error"]),
                    "seed": int(block.get("seed", 1)),
                }
                if box_study:
                    setting["box_study"] = True
                settings.append(setting)
    return settings


def expand_grid(config: Mapping, name: str) -> dict[str, dict]:
    """The settings of grid `name` of a speed-accuracy config, keyed by job_id.

    A grid has `fluid` (angle, kT, thermostat shared by every job) and any of `poiseuille`,
    `swim`, `passive` and `threads` (one Poiseuille point, run again with each thread count).
    """
    grids = config.get("grids", {})
    if name not in grids:
        raise SpeedAccuracyInputError(f"grid = {name!r}: not in the config (grids: {sorted(grids)})")
    grid = grids[name]
    settings = (_poiseuille_settings(grid) + _body_settings(grid, "swim") + _body_settings(grid, "passive")
                + _thread_settings(grid))
    jobs = {}
    for setting in settings:
        jobs.setdefault(job_id(setting), setting)
    return jobs


def grid_observables(settings: Mapping[str, Mapping]) -> list[str]:
    """The observables the grid's jobs measure, in the order of OBSERVABLES."""
    found = set()
    for setting in settings.values():
        if setting["kind"] == "poiseuille":
            found.add("viscosity_srd" if setting["collision"] == "srd" else "viscosity_srda")
        else:
            found.update(OBSERVABLES_OF_KIND[setting["kind"]])
    return [name for name in OBSERVABLES if name in found]


# --- scenes ----------------------------------------------------------------------------------


def _fluid(setting, force=(0.0, 0.0, 0.0)):
    return {"density": setting["density"], "collision": setting["collision"], "angle": setting["angle"],
            "dt": setting["dt"], "kT": setting["kT"], "thermostat": setting["thermostat"], "force": list(force)}


def poiseuille_scene(setting: Mapping) -> dict:
    """Engine scene dict of a Poiseuille setting: a slit driven by a force along x."""
    return {"box": list(setting["box"]), "walls": "slit",
            "fluid": _fluid(setting, (setting["force"], 0.0, 0.0)),
            "run": {"steps": setting["steps"], "seed": setting["seed"], "sample_every": setting["sample_every"]}}


def body_scene(setting: Mapping) -> dict:
    """Engine scene dict of a swim or passive setting: one spheroid at the centre of a periodic box.

    The axis starts along (1, 0, 1)/√2 (not along a box axis: the grid would otherwise be
    aligned with the body). The run records the body every step and nothing of the fluid
    (run.record: the fluid's samples would add their passes to the cost being measured)."""
    box = list(setting["box"])
    body = {"bz": setting["bz"], "bx": setting["bx"], "B1": setting["B1"], "beta": setting["beta"],
            "position": [side / 2 for side in box], "orientation": [1.0, 0.0, 1.0]}
    return {"box": box, "walls": "none", "fluid": _fluid(setting),
            "run": {"steps": setting["steps"], "seed": setting["seed"], "sample_every": 1, "record": ["bodies"]},
            "bodies": [body]}


def setting_scene(setting: Mapping) -> dict:
    """The engine scene dict of any setting: `poiseuille_scene` or `body_scene` by its kind."""
    return poiseuille_scene(setting) if setting["kind"] == "poiseuille" else body_scene(setting)


# --- cost accounting -------------------------------------------------------------------------


def core_seconds_per_time_unit(threads, wall_seconds, steps, dt):
    """threads × wall / (steps · dt): the cores a job held for one unit of simulated time."""
    return _positive(threads, "threads") * _positive(wall_seconds, "wall_seconds") / (
        _positive(steps, "steps") * _positive(dt, "dt"))


def ns_per_particle_step(threads, wall_seconds, steps, particles):
    """Core-nanoseconds per fluid particle and MPC step."""
    return 1e9 * _positive(threads, "threads") * _positive(wall_seconds, "wall_seconds") / (
        _positive(steps, "steps") * _positive(particles, "particles"))


# --- errors ----------------------------------------------------------------------------------


def relative_error(value, value_error, reference, reference_error=0.0):
    """(value/reference − 1, its standard error), the two errors taken as independent."""
    value, reference = np.asarray(value, float), np.asarray(reference, float)
    if np.any(reference == 0.0):
        raise SpeedAccuracyInputError(f"reference = {reference}: cannot take a relative error against 0")
    ratio = value / reference
    with np.errstate(invalid="ignore", divide="ignore"):
        spread = np.abs(ratio) * np.hypot(np.asarray(value_error, float) / value,
                                          np.asarray(reference_error, float) / reference)
    return ratio - 1.0, spread


def errors_against_finest(table: pd.DataFrame, observable: str) -> pd.DataFrame:
    """Rows of `observable` with reference = the grid's finest setting: the largest density,
    then the smallest dt (one thread preferred). The finest row's own error is 0 with the
    uncertainty of its own value. Used where there is no theory (SRD+a): the numbers are the
    spread between settings, labelled so, not errors against the truth."""
    rows = table[table["observable"] == observable].copy()
    if rows.empty:
        raise SpeedAccuracyInputError(f"observable = {observable!r}: no rows in the table")
    order = rows.assign(_minus_density=-rows["density"]).sort_values(["_minus_density", "dt", "threads"])
    finest = order.iloc[0]
    rows["reference_value"] = finest["value"]
    rows["reference_error"] = finest["value_error"]
    rows["reference"] = f"finest setting {finest['job']} (no theory)"
    error, spread = relative_error(rows["value"], rows["value_error"], finest["value"], finest["value_error"])
    same = rows["job"] == finest["job"]
    rows["error"] = np.where(same, 0.0, error)
    rows["error_uncertainty"] = np.where(same, finest["value_error"] / abs(finest["value"]), spread)
    return rows


# --- choosing a setting ----------------------------------------------------------------------


def pareto_front(cost: Sequence[float], error: Sequence[float]) -> np.ndarray:
    """Mask of the Pareto-optimal points: no other point is at most as costly and at most as
    wrong (|error|) and strictly better in one of the two. Ties (equal cost and error) are all
    kept. NaNs are never on the front."""
    cost = np.asarray(cost, dtype=np.float64)
    error = np.abs(np.asarray(error, dtype=np.float64))
    if cost.shape != error.shape or cost.ndim != 1:
        raise SpeedAccuracyInputError(f"cost and error must be 1-D of one length, got {cost.shape}, {error.shape}")
    valid = np.isfinite(cost) & np.isfinite(error)
    front = np.zeros(cost.size, dtype=bool)
    for i in np.flatnonzero(valid):
        others = valid & (cost <= cost[i]) & (error <= error[i]) & ((cost < cost[i]) | (error < error[i]))
        front[i] = not np.any(others)
    return front


def recommend(table: pd.DataFrame, tolerances: Mapping[str, float | None], *, sigmas=1.0,
              cost="core_s_per_time_unit") -> pd.DataFrame:
    """Per observable, the cheapest row whose error is within tolerance with `sigmas` margin:
    |error| + sigmas × error_uncertainty ≤ tolerance.

    One row per observable of the table, with `tolerance`, `verdict` ('meets', 'none meets',
    'no tolerance') and the chosen row's knobs, error and cost (NaN where nothing is chosen);
    `candidates` counts the rows that meet it. An observable without a tolerance (None) is
    listed but not decided.
    """
    for column in ("observable", "error", "error_uncertainty", cost):
        if column not in table:
            raise SpeedAccuracyInputError(f"table has no column {column!r}")
    sigmas = float(sigmas)
    if not (math.isfinite(sigmas) and sigmas >= 0.0):
        raise SpeedAccuracyInputError(f"sigmas must be >= 0, got {sigmas!r}")
    out = []
    for observable, rows in table.groupby("observable", sort=False):
        tolerance = tolerances.get(observable)
        entry = {"observable": observable, "tolerance": np.nan if tolerance is None else float(tolerance),
                 "sigmas": sigmas, "rows": len(rows)}
        if tolerance is None:
            out.append({**entry, "verdict": "no tolerance", "candidates": 0})
            continue
        bound = rows["error"].abs() + sigmas * rows["error_uncertainty"]
        meets = rows[bound <= float(tolerance)]
        if meets.empty:
            out.append({**entry, "verdict": "none meets", "candidates": 0})
            continue
        best = meets.sort_values(cost, kind="stable").iloc[0]
        out.append({**entry, "verdict": "meets", "candidates": len(meets), **best.to_dict()})
    return pd.DataFrame(out)


def _knobs_text(row) -> str:
    if row["kind"] == "poiseuille":
        return f"{row['collision']}, {row['density']:g} particles per cell, dt = {row['dt']:g}, {int(row['threads'])} thread(s)"
    return f"bx = {row['bx']:g} (bz = {row['bz']:g}), box {row['box']}, dt = {row['dt']:g}, {int(row['threads'])} thread(s)"


COST_WORDS = {"core_s_per_time_unit": "core-s (threads × wall) per unit time",
              "cpu_s_per_time_unit": "CPU s per unit time"}


def recommendations_markdown(table: pd.DataFrame, tolerances: Mapping[str, float | None], *, sigmas=1.0,
                             grid="quick", cost="core_s_per_time_unit") -> str:
    """recommendations.md: per observable the verdict of `recommend`, computed from `table`."""
    if cost not in COST_WORDS:
        raise SpeedAccuracyInputError(f"cost = {cost!r}: one of {sorted(COST_WORDS)}")
    chosen = recommend(table, tolerances, sigmas=sigmas, cost=cost)
    lines = [f"# Speed–accuracy recommendations ({grid} grid)", "",
             f"Computed from table.csv by analysis.speed_accuracy.recommend: per observable the cheapest "
             f"setting ({COST_WORDS[cost]}) with |error| + {sigmas:g} σ ≤ tolerance, "
             "σ the statistical uncertainty of the error.", ""]
    for _, entry in chosen.iterrows():
        name = entry["observable"]
        what, against = OBSERVABLES.get(name, (name, "?"))
        rows = table[table["observable"] == name]
        lines.append(f"## {name}: {what}")
        lines.append(f"Error against {against}; {int(entry['rows'])} setting(s) measured.")
        lines.append("")
        if entry["verdict"] == "no tolerance":
            spread = rows["error"].abs().max()
            lines.append(f"No tolerance: there is no theory to hold it against. The settings differ from the finest "
                         f"one by up to {100 * spread:.1f} % (these are different fluids, not errors).")
        elif entry["verdict"] == "none meets":
            best = rows.loc[(rows["error"].abs() + sigmas * rows["error_uncertainty"]).idxmin()]
            lines.append(f"**No setting meets {100 * entry['tolerance']:g} %.** Closest: {_knobs_text(best)}: "
                         f"error {100 * best['error']:+.1f} ± {100 * best['error_uncertainty']:.1f} %.")
        else:
            lines.append(f"**Cheapest within {100 * entry['tolerance']:g} %:** {_knobs_text(entry)} "
                         f"(job `{entry['job']}`): error {100 * entry['error']:+.1f} ± "
                         f"{100 * entry['error_uncertainty']:.1f} %, {entry[cost]:.3g} {COST_WORDS[cost]} "
                         f"({int(entry['candidates'])} of {int(entry['rows'])} settings meet it).")
        lines.append("")
    lines += ["## Every setting", "", table_markdown(table, cost=cost), ""]
    return "\n".join(lines)


def _value_text(value, error) -> str:
    return "–" if not np.isfinite(value) else f"{value:.4g} ± {error:.2g}"


def table_markdown(table: pd.DataFrame, *, cost="core_s_per_time_unit") -> str:
    """Every row of table.csv as one Markdown table row: the value, its reference, the error
    (value/reference − 1 ± one standard error) and the costs, so that a document quotes the
    workflow's numbers instead of retyping them."""
    if cost not in COST_WORDS:
        raise SpeedAccuracyInputError(f"cost = {cost!r}: one of {sorted(COST_WORDS)}")
    header = ["job", "observable", "value", "reference", "error", COST_WORDS[cost], "CPU ns / particle-step",
              "wall slip", "maxrss MB", "engine arrays MB"]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for _, row in table.iterrows():
        reference = row.get("reference_value", np.nan)
        finest = str(row.get("reference", "")).startswith("finest")
        slip = row.get("wall_slip", np.nan)
        ns = 1e9 * row["cpu_s"] / (row["steps"] * row["particles"]) if "cpu_s" in row else np.nan
        cells = [f"`{row['job']}`", row["observable"], _value_text(row.get("value", np.nan), row.get("value_error", np.nan)),
                 "–" if not np.isfinite(reference) else f"{reference:.4g}" + (" (finest)" if finest else ""),
                 "–" if not np.isfinite(row["error"]) else f"{100 * row['error']:+.1f} ± {100 * row['error_uncertainty']:.1f} %",
                 f"{row[cost]:.3g}", "–" if not np.isfinite(ns) else f"{ns:.0f}",
                 "–" if not np.isfinite(slip) else f"{100 * slip:.1f} %",
                 f"{row.get('maxrss_mb', np.nan):.0f}", f"{row.get('engine_array_mb', np.nan):.1f}"]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)
