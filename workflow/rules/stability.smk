# The stability map (docs/stability.md): where each method breaks, as figures with captions.
#   python -m snakemake --cores 1 stability                 cheap scripts + figures from stored CSVs
#   python -m snakemake --cores 1 stability --config stability_full=true --forcerun stability_mach_sweep \
#       stability_timestep_sweep stability_thermostat_sweep    the long sweeps too (~20 min)
# Not part of `rule all`. Self-contained (runnable alone with -s workflow/rules/stability.smk).
# By default the Mach, time-step and thermostat sweeps are only re-plotted from their CSVs in
# results/stability/ (tracked in git); the theory (~1 min) and steric (~10 s) checks run.
# The full runs are switched on by the config key stability_full (default false), a key of the
# sweep's config (workflow/schemas/config.schema.yaml, validated by common.smk). Each script
# writes into results/stability/ of the checkout it lives in, i.e. run from the repository root
# (the default working directory).

import sys

from snakemake.exceptions import WorkflowError


def stability_full(value):
    """The stability_full key. Through the Snakefile it is validated (its default filled in) with
    the sweep's config; run alone this file has no config but --config, and checks it here."""
    value = {"true": True, "false": False}.get(value, value) if isinstance(value, str) else value
    if not isinstance(value, bool):
        raise WorkflowError(f"Invalid config (--config): stability_full = {value!r}: {value!r} is not of type 'boolean'")
    return value


STABILITY_DIR = "results/stability"
STABILITY_RERUN_SWEEPS = stability_full(config.get("stability_full", False))
STABILITY_PYTHON = sys.executable
STABILITY_FIGURES = [f"{STABILITY_DIR}/{name}.png" for name in ("theory", "steric", "thermostat", "mach", "timestep")]


rule stability:
    input:
        STABILITY_FIGURES,


rule stability_theory:
    input:
        script="benchmarks/stability_theory.py",
        theory=[f"analysis/theory/{module}.py" for module in ("squirmer", "gegenbauer", "spheroid", "friction")],
    output:
        csv=f"{STABILITY_DIR}/theory.csv",
        figure=report(f"{STABILITY_DIR}/theory.png", caption="../report/stability_theory.rst", category="Stability"),
    threads: 1
    shell:
        "NUMBA_NUM_THREADS=1 {STABILITY_PYTHON} {input.script}"


rule stability_steric:
    input:
        script="benchmarks/stability_steric.py",
        steric="engine/steric.py",
    output:
        csv=f"{STABILITY_DIR}/steric.csv",
        points=f"{STABILITY_DIR}/steric_points.csv",
        figure=report(f"{STABILITY_DIR}/steric.png", caption="../report/stability_steric.rst", category="Stability"),
    threads: 1
    shell:
        "NUMBA_NUM_THREADS=1 {STABILITY_PYTHON} {input.script}"


# The long sweeps: plotted from the stored CSV, rerun only with --config stability_full=true.
STABILITY_SWEEPS = {
    "mach": ["mach.csv"],
    "timestep": ["timestep.csv"],
    "thermostat": ["thermostat.csv", "thermostat_traces.csv"],
}
STABILITY_PLOT_ARGS = {"mach": "", "timestep": "--sc-threshold 2", "thermostat": ""}

for _name, _tables in STABILITY_SWEEPS.items():

    rule:
        name:
            f"stability_{_name}_plot"
        input:
            script=f"benchmarks/stability_{_name}.py",
            tables=[f"{STABILITY_DIR}/{table}" for table in _tables],
        output:
            report(f"{STABILITY_DIR}/{_name}.png", caption=f"../report/stability_{_name}.rst", category="Stability"),
        params:
            extra=STABILITY_PLOT_ARGS[_name],
        threads: 1
        shell:
            "NUMBA_NUM_THREADS=1 {STABILITY_PYTHON} {input.script} --plot-only {params.extra}"

    if STABILITY_RERUN_SWEEPS:

        rule:
            name:
                f"stability_{_name}_sweep"
            input:
                script=f"benchmarks/stability_{_name}.py",
            output:
                [f"{STABILITY_DIR}/{table}" for table in _tables],
            threads: 1
            shell:
                # the sweep writes its figure too; the plot rule redraws it from the new CSV
                "NUMBA_NUM_THREADS=1 {STABILITY_PYTHON} {input.script}"
