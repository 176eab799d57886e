"""Snakemake script: one speed-accuracy setting -> a CSV of its observables, their errors and its cost.

A Poiseuille setting measures η (analysis.viscosity.poiseuille_viscosity); a swim setting
⟨e·U⟩ and ⟨Ω_b,z²⟩ I_z/kT; a passive setting the equipartition ratios
(analysis.bodies_validation). Cost: the wall time of the time-stepping loop only (imports,
numba's cache load and the fluid's set-up are timed apart as `setup_s`), its CPU time, the
process's peak resident memory (getrusage ru_maxrss: Python, numba and the arrays) and the
engine's array bytes (Simulation.memory_bytes).
"""

import math
import resource
import time
import warnings

import numba
import numpy as np
import pandas as pd

started = time.perf_counter()

from analysis import bodies_validation as bv  # noqa: E402
from analysis import speed_accuracy as sa  # noqa: E402
from analysis.theory import srd_viscosity, swim_speed  # noqa: E402
from analysis.viscosity import poiseuille_viscosity  # noqa: E402
from engine import SOURCE_HASH, provenance  # noqa: E402
from engine.runner import Runner  # noqa: E402
from engine.scene import scene_from_dict  # noqa: E402
from engine.simulation import Simulation  # noqa: E402

setting = dict(snakemake.params.setting)  # noqa: F821 - set by Snakemake
job = snakemake.wildcards.job  # noqa: F821
threads = int(setting["threads"])
numba.set_num_threads(threads)  # Snakemake sets OMP_NUM_THREADS, not NUMBA_NUM_THREADS (numba would use every core)


def measure_poiseuille():
    scene = scene_from_dict(sa.poiseuille_scene(setting))
    runner = Runner(scene, threads=threads)
    runner.sim.do_step()  # compile / load the kernels outside the timed loop (one step of the run)
    setup = time.perf_counter() - started
    wall, cpu = time.perf_counter(), time.process_time()
    runner.run(progress=False)
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    result = poiseuille_viscosity(runner.sample_arrays(), scene=scene)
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
    return [row], runner.sim, setup, wall, cpu, scene.run.steps - 1  # the first step ran before the clock


def measure_bodies():
    scene_dict = sa.body_scene(setting)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the engine warns that bx < 3 is coarse: that is what we measure
        sim = Simulation(scene_from_dict(scene_dict))
    sim.do_step()
    setup = time.perf_counter() - started
    steps = int(setting["steps"]) - 1
    wall, cpu = time.perf_counter(), time.process_time()
    trace = bv.record_body_trace(sim, steps, sample_every=1)
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    trace = trace.after(setting["discard_time"])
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
    return rows, sim, setup, wall, cpu, steps


def _ratio_row(observable, ratio, ratio_error):
    return {"observable": observable, "value": ratio, "value_error": ratio_error, "reference_value": 1.0,
            "reference_error": 0.0, "reference": sa.OBSERVABLES[observable][1], "error": ratio - 1.0,
            "error_uncertainty": ratio_error}


rows, sim, setup, wall, cpu, timed_steps = measure_poiseuille() if setting["kind"] == "poiseuille" else measure_bodies()
cost = {
    "particles": sim.n_particles,
    "wall_s": wall,
    "cpu_s": cpu,
    "setup_s": setup,
    "core_s_per_time_unit": sa.core_seconds_per_time_unit(threads, wall, timed_steps, setting["dt"]),
    "cpu_s_per_time_unit": cpu / (timed_steps * setting["dt"]),
    "ns_per_particle_step": sa.ns_per_particle_step(threads, wall, timed_steps, sim.n_particles),
    "maxrss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,  # KiB on Linux
    "engine_array_mb": sim.memory_bytes() / 2**20,
    "engine": snakemake.params.engine,  # noqa: F821 - the fingerprint when the workflow was parsed
    # the engine this process imported: others may edit engine/ while a long study runs
    "engine_at_run": f"{provenance.engine_version()}+{SOURCE_HASH}",
    "git_revision": provenance.git_revision(),
    "date": time.strftime("%Y-%m-%d %H:%M"),
}
knobs = {key: setting.get(key, np.nan) for key in
         ("kind", "collision", "density", "dt", "bx", "bz", "threads", "steps", "target_error")}
knobs["box"] = "x".join(str(n) for n in setting["box"])
table = pd.DataFrame([{"job": job, **knobs, **row, **cost} for row in rows])
table.to_csv(snakemake.output[0], index=False)  # noqa: F821
with open(snakemake.log[0], "w") as log:  # noqa: F821
    log.write(table.T.to_string() + "\n")
