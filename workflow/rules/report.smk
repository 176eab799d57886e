# The summary beside the paper's numbers, and the report's front page.
#   snakemake --report results/report.html    (after a run; or --report-after-run)

report: "../report/workflow.rst"


rule summary:
    localrule: True
    input:
        fixed_points=f"{AGGREGATE_DIR}/fixed_points.csv",
        seeds=f"{AGGREGATE_DIR}/seeds.csv",
        sensitivity=f"{AGGREGATE_DIR}/capture_sensitivity.csv",
        costs=expand(run_file("{run}", "run.cost.json"), run=RUNS),  # which engine made the runs
    output:
        report(SUMMARY, caption="../report/summary.rst", category="Summary"),
    params:
        base=config["base"],
        name=config["name"],
        reduced=config["reduced"],
        runs=len(RUNS),
        points=SWEEP["point"].nunique(),
        seeds=sweep.seeds_text(SWEEP),
        core_hours=float(SWEEP["core_hours"].sum()),
        cost_ns=config["engine"]["cost_ns_per_particle_step"],
        criterion=config["fixed_points"],
    script:
        "../scripts/summary.py"


# A sweep over the box side (config/box_size.yaml) also gets the box-size table: the fixed point
# against Lx/bz and the engine's seconds per run (analysis.box_size).
BOX_SIZE_TABLE = f"{OUTPUT_DIR}/box_size.md"


rule box_size_table:
    localrule: True
    input:
        fixed_points=f"{AGGREGATE_DIR}/fixed_points.csv",
        costs=expand(run_file("{run}", "run.cost.json"), run=RUNS),
    output:
        BOX_SIZE_TABLE,
    script:
        "../scripts/box_size_table.py"


PIPELINE_TARGETS = [
    f"{AGGREGATE_DIR}/timeseries.nc",
    f"{AGGREGATE_DIR}/fixed_points.csv",
    f"{AGGREGATE_DIR}/fixed_points.nc",
    f"{AGGREGATE_DIR}/seeds.csv",
    f"{AGGREGATE_DIR}/capture_sensitivity.csv",
    *FIGURE_FILES,
    SUMMARY,
    *([BOX_SIZE_TABLE] if "L_factor" in SWEPT else []),
]


# The reference figures kept in git (small PNGs only): the default sweep's in results/reference/,
# which the README shows, another sweep's in the folder its config's `reference` names:
#   python -m snakemake --cores 2 reference [--configfile CONFIG]
# Rerun it whenever the physics changes: an engine change reruns every run (see runs.smk), and
# this rule then copies the new figures, with the date, the machine and the engine's measured
# speed beside them.
rule reference:
    input:
        figures=[f"{FIGURE_DIR}/{name}.png" for name in FIGURES],
        summary=SUMMARY,
        costs=expand(run_file("{run}", "run.cost.json"), run=RUNS),
    output:
        figures=[f"{REFERENCE_DIR}/{name}.png" for name in FIGURES],
        summary=f"{REFERENCE_DIR}/summary.md",
        readme=f"{REFERENCE_DIR}/README.md",
    params:
        name=config["name"],
        configfiles=CONFIG_SOURCES,
        runs=len(RUNS),
        cost_ns=config["engine"]["cost_ns_per_particle_step"],
    localrule: True
    script:
        "../scripts/reference.py"
