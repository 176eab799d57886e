# The stability map (docs/records/stability.md): where each method breaks, as figures with captions.
#   python -m snakemake --cores 1 stability                 cheap scripts + figures from stored CSVs
#   python -m snakemake --cores 1 stability --config stability_full=true --forcerun stability_mach_sweep \
#       stability_timestep_sweep stability_thermostat_sweep    the sweeps too (~3 min on 2 cores)
#   python -m snakemake --cores 1 stability_reference        copy fresh figures + CSVs into the reference
# Not part of `rule all`. Self-contained (runnable alone with -s workflow/rules/stability.smk).
#
# Where the data come from and where the figures go:
#   results/reference/stability/   (in git) the reference: the five figures and the CSVs they were drawn
#                                  from, with README.md (the command that made them, date, machine)
#   results/stability/             (ignored) every output: the figures, the theory and steric CSVs, and
#                                  the long sweeps' CSVs when they are rerun
# The theory (~1 min) and steric (~10 s) checks always run and write into results/stability/. Each
# long sweep (Mach, time step, thermostat) is, by default, only redrawn (--plot-only) into
# results/stability/<name>.png from CSVs, and one rule decides from where (stability_tables):
#   - stability_full=true: the sweep rule reruns it and writes results/stability/<name>.csv; the
#     plot reads that;
#   - else, when all its CSVs are in results/stability/ (a rerun's, kept): the plot reads those;
#   - else: the plot reads results/reference/stability/<name>.csv (a fresh clone: seconds).
# No rule writes into results/reference/stability/ but stability_reference, which has no declared
# outputs (so it is never the producer of a plot's input) and copies results/stability/'s figures and
# CSVs there; it needs every sweep's fresh CSVs (i.e. a run with stability_full=true first).
# The full runs are switched on by the config key stability_full (default false), a key of the
# sweep's config (workflow/schemas/config.schema.yaml, validated by common.smk). Each script
# writes into results/stability/ of the checkout it lives in, i.e. run from the repository root
# (the default working directory).

import os
import shutil
import sys

from snakemake.exceptions import WorkflowError


def stability_full(value):
    """The stability_full key. Through the Snakefile it is validated (its default filled in) with
    the sweep's config; run alone this file has no config but --config, and checks it here."""
    value = {"true": True, "false": False}.get(value, value) if isinstance(value, str) else value
    if not isinstance(value, bool):
        raise WorkflowError(f"Invalid config (--config): stability_full = {value!r}: {value!r} is not of type 'boolean'")
    return value


STABILITY_DIR = "results/stability"  # outputs (ignored by git)
STABILITY_REFERENCE_DIR = "results/reference/stability"  # the stored reference (in git)
STABILITY_RERUN_SWEEPS = stability_full(config.get("stability_full", False))
STABILITY_PYTHON = sys.executable
STABILITY_FIGURES = [f"{STABILITY_DIR}/{name}.png" for name in ("theory", "steric", "thermostat", "mach", "timestep")]


rule stability:
    input:
        STABILITY_FIGURES,


rule stability_theory:
    input:
        script="studies/stability_theory.py",
        theory=[f"analysis/theory/{module}.py" for module in ("squirmer", "gegenbauer", "spheroid", "friction")],
    output:
        csv=f"{STABILITY_DIR}/theory.csv",
        figure=report(f"{STABILITY_DIR}/theory.png", caption="../report/stability_theory.rst", category="Stability"),
    threads: 1
    shell:
        "NUMBA_NUM_THREADS=1 {STABILITY_PYTHON} {input.script}"


rule stability_steric:
    input:
        script="studies/stability_steric.py",
        steric="engine/steric.py",
    output:
        csv=f"{STABILITY_DIR}/steric.csv",
        points=f"{STABILITY_DIR}/steric_points.csv",
        figure=report(f"{STABILITY_DIR}/steric.png", caption="../report/stability_steric.rst", category="Stability"),
    threads: 1
    shell:
        "NUMBA_NUM_THREADS=1 {STABILITY_PYTHON} {input.script}"


# The long sweeps: plotted from CSVs, rerun only with --config stability_full=true.
STABILITY_SWEEPS = {
    "mach": ["mach.csv"],
    "timestep": ["timestep.csv"],
    "thermostat": ["thermostat.csv", "thermostat_traces.csv"],
}
STABILITY_PLOT_ARGS = {"mach": "", "timestep": "--sc-threshold 2", "thermostat": ""}


def stability_tables(name):
    """The folder a sweep's plot reads its CSVs from (see the header): the fresh ones in
    results/stability/ when the sweep reruns or all of them are there, else the reference's."""
    fresh = [os.path.join(STABILITY_DIR, table) for table in STABILITY_SWEEPS[name]]
    if STABILITY_RERUN_SWEEPS or all(os.path.exists(path) for path in fresh):
        return STABILITY_DIR
    return STABILITY_REFERENCE_DIR

for _name, _tables in STABILITY_SWEEPS.items():

    rule:
        name:
            f"stability_{_name}_plot"
        input:
            script=f"studies/stability_{_name}.py",
            tables=[f"{stability_tables(_name)}/{table}" for table in _tables],
        output:
            report(f"{STABILITY_DIR}/{_name}.png", caption=f"../report/stability_{_name}.rst", category="Stability"),
        params:
            data=stability_tables(_name),
            extra=STABILITY_PLOT_ARGS[_name],
        threads: 1
        shell:
            "NUMBA_NUM_THREADS=1 {STABILITY_PYTHON} {input.script} --plot-only --data {params.data} {params.extra}"

    if STABILITY_RERUN_SWEEPS:

        rule:
            name:
                f"stability_{_name}_sweep"
            input:
                script=f"studies/stability_{_name}.py",
            output:
                [f"{STABILITY_DIR}/{table}" for table in _tables],
            threads: 1
            shell:
                # the sweep writes its figure too; the plot rule redraws it from the new CSV
                "NUMBA_NUM_THREADS=1 {STABILITY_PYTHON} {input.script}"


# Fresh figures and CSVs -> the reference in git (results/reference/stability/), after a full run:
#   python -m snakemake --cores 1 stability_reference --config stability_full=true
# No outputs declared: it runs whenever asked and is never the producer of a plot's input. It copies
# the figures and CSVs only; the date and machine in its README.md are edited by hand.
STABILITY_REFERENCE_FILES = [f"{name}.png" for name in ("theory", "steric", "thermostat", "mach", "timestep")] + [
    "theory.csv", "steric.csv", "steric_points.csv", *(table for tables in STABILITY_SWEEPS.values() for table in tables)]


rule stability_reference:
    input:
        [f"{STABILITY_DIR}/{name}" for name in STABILITY_REFERENCE_FILES],
    localrule: True
    run:
        os.makedirs(STABILITY_REFERENCE_DIR, exist_ok=True)
        for path in input:
            shutil.copy2(path, STABILITY_REFERENCE_DIR)
            print(f"copied {path} -> {STABILITY_REFERENCE_DIR}/")
