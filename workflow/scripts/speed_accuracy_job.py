"""Snakemake script: one speed-accuracy run (python -m engine run) -> a CSV of its observables,
their errors and its cost.

A Poiseuille setting measures η (analysis.viscosity.poiseuille_viscosity) from the run's
velocity profiles; a swim setting ⟨e·U⟩ and ⟨Ω_b,z²⟩ I_z/kT, a passive setting the
equipartition ratios (analysis.bodies_validation), from the body's trace (recorded every step).
Cost, from the run's cost record (engine run --cost): the wall and CPU time of the timed steps
(the first step, which loads or compiles the kernels, apart as `first_step_s`), the process's
peak resident memory and the engine's array bytes.
"""

import math
import time

import pandas as pd

from analysis import bodies_validation as bv
from analysis import speed_accuracy as sa
from analysis.theory import srd_viscosity, swim_speed
from analysis.viscosity import poiseuille_viscosity
from engine import io

setting = dict(snakemake.params.setting)  # noqa: F821 - set by Snakemake
job = snakemake.wildcards.job  # noqa: F821
run = io.read_run(snakemake.input.run)  # noqa: F821
cost = io.read_cost(snakemake.input.cost)  # noqa: F821


def poiseuille_rows():
    result = poiseuille_viscosity(run)
    observable = "viscosity_srd" if setting["collision"] == "srd" else "viscosity_srda"
    row = {"observable": observable, "value": result.viscosity, "value_error": result.viscosity_error,
           "wall_slip": result.wall_slip, "mach": abs(result.max_velocity) / math.sqrt(5.0 * setting["kT"] / 3.0),
           "reduced_chi2": result.reduced_chi2, "analysed_time": result.n_samples * result.block_duration / result.n_blocks}
    if setting["collision"] == "srd":
        theory = float(srd_viscosity(setting["density"], setting["angle"], setting["dt"], kT=setting["kT"]))
        error, spread = sa.relative_error(result.viscosity, result.viscosity_error, theory)
        row.update(reference_value=theory, reference_error=0.0, reference=sa.OBSERVABLES[observable][1],
                   error=float(error), error_uncertainty=float(spread))
    # SRD+a: the reference (the grid's finest setting) is filled in by the table rule
    return [row]


def body_rows():
    trace = bv.trace_of_run(run).after(setting["discard_time"])
    rows = []
    if setting["kind"] == "swim":
        u, u_error = bv.swim_speed_measured(trace, n_blocks=20)
        u0 = float(swim_speed(setting["bz"], setting["bx"], setting["B1"]))
        error, spread = sa.relative_error(u, u_error, u0)
        rows.append({"observable": "swim_speed", "value": u, "value_error": u_error, "reference_value": u0,
                     "reference_error": 0.0, "reference": sa.OBSERVABLES["swim_speed"][1],
                     "error": float(error), "error_uncertainty": float(spread)})
        # the spin about the axis is not driven by the (meridional) squirming: thermal only
        axial = bv.equipartition(trace, n_blocks=20).pooled["Omega_axial"]
        rows.append(_ratio_row("omega_axial_swimming", *axial))
    else:
        pooled = bv.equipartition(trace, n_blocks=20).pooled
        for observable, key in (("equipartition_U", "U"), ("equipartition_omega_perp", "Omega_perp"),
                                ("equipartition_omega_axial", "Omega_axial")):
            rows.append(_ratio_row(observable, *pooled[key]))
    for row in rows:
        row["analysed_time"] = float(trace.time[-1] - trace.time[0])
    return rows


def _ratio_row(observable, ratio, ratio_error):
    return {"observable": observable, "value": ratio, "value_error": ratio_error, "reference_value": 1.0,
            "reference_error": 0.0, "reference": sa.OBSERVABLES[observable][1], "error": ratio - 1.0,
            "error_uncertainty": ratio_error}


rows = poiseuille_rows() if setting["kind"] == "poiseuille" else body_rows()
threads, steps, particles = int(cost["threads"]), int(cost["steps_timed"]), int(cost["particles"])
job_cost = {
    "particles": particles,
    "wall_s": cost["wall_s"],
    "cpu_s": cost["cpu_s"],
    "first_step_s": cost["first_step_s"],
    "core_s_per_time_unit": sa.core_seconds_per_time_unit(threads, cost["wall_s"], steps, setting["dt"]),
    "cpu_s_per_time_unit": cost["cpu_s"] / (steps * setting["dt"]),
    "ns_per_particle_step": sa.ns_per_particle_step(threads, cost["wall_s"], steps, particles),
    "maxrss_mb": cost["max_rss_mb"],
    "engine_array_mb": cost["engine_array_mb"],
    "engine": snakemake.params.engine,  # noqa: F821 - the fingerprint when the workflow was parsed
    # the engine that ran: others may edit engine/ while a long study runs
    "engine_at_run": f"{cost['engine_version']}+{cost['engine_source_hash']}",
    "git_revision": run.attrs["git_revision"],
    "date": time.strftime("%Y-%m-%d %H:%M"),
}
knobs = {key: setting.get(key, math.nan) for key in
         ("kind", "collision", "density", "dt", "bx", "bz", "threads", "steps", "target_error")}
knobs["box"] = "x".join(str(n) for n in setting["box"])
table = pd.DataFrame([{"job": job, **knobs, **row, **job_cost} for row in rows])
table.to_csv(snakemake.output[0], index=False)  # noqa: F821
with open(snakemake.log[0], "w") as log:  # noqa: F821
    log.write(table.T.to_string() + "\n")
