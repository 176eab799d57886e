# Seed statistics on the common axis tU0/sigma, and the fixed points.


rule aggregate:
    localrule: True
    input:
        expand(run_file("{run}", "observables.nc"), run=RUNS),
    output:
        f"{AGGREGATE_DIR}/timeseries.nc",
    params:
        samples_per_time_unit=config["sampling"]["samples_per_time_unit"],
    resources:
        runtime=30,
    script:
        "../scripts/aggregate.py"


rule fixed_points:
    localrule: True
    input:
        f"{AGGREGATE_DIR}/timeseries.nc",
    output:
        csv=f"{AGGREGATE_DIR}/fixed_points.csv",
        nc=f"{AGGREGATE_DIR}/fixed_points.nc",
        seeds=f"{AGGREGATE_DIR}/seeds.csv",  # what each seed did: the verdicts read back to their runs
    params:
        criterion=config["fixed_points"],
    resources:
        runtime=30,
    script:
        "../scripts/fixed_points.py"


# The critical beta under other capture criteria (analysis.capture_sensitivity), once for the
# summary and the figure that show it.
rule capture_sensitivity:
    localrule: True
    input:
        f"{AGGREGATE_DIR}/timeseries.nc",
    output:
        f"{AGGREGATE_DIR}/capture_sensitivity.csv",
    params:
        base=config["base"],
        criterion=config["fixed_points"],
    resources:
        runtime=30,
    script:
        "../scripts/capture_sensitivity.py"
