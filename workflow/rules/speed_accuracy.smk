# The speed-accuracy study: what each resolution choice costs and what it buys (docs/records/speed_accuracy.md).
#   python -m snakemake --cores 2 speed_accuracy          quick grid  -> results/speed_accuracy/
#   python -m snakemake --cores 2 speed_accuracy_large    large grid  -> results/speed_accuracy/large/
#   python -m snakemake --cores 2 speed_accuracy --config speed_accuracy_config=FILE   another grids file
#   python -m snakemake --cores 2 speed_accuracy --forcerun speed_accuracy_run         rerun the grid's runs
#   python -m snakemake --cores 1 speed_accuracy_reference    copy fresh jobs + figures into the reference
# Not part of `rule all`. The grids live in config/speed_accuracy.yaml (the default of the config
# key speed_accuracy_config, workflow/schemas/config.schema.yaml), validated against
# workflow/schemas/speed_accuracy.schema.yaml. Not through --configfile: that replaces the sweep's
# config, which common.smk validates against the sweep schema.
#
#   results/speed_accuracy/runs/<kind>/<setting>/       its scene.yaml, run.nc, run.cost.json, engine.log
#                                                       (python -m engine run, as the sweep's runs)
#   results/speed_accuracy/jobs/<kind>/<setting>.csv    one job per setting, shared by all grids (+ .log):
#                                                       the run's observables, their errors and its cost
#   results/speed_accuracy[/<grid>]/table.csv           one row per job and observable
#   results/speed_accuracy[/<grid>]/pareto_<observable>.{png,pdf}, recommendations.md
#   results/reference/speed_accuracy/...                (in git) the same layout, PNGs only: the stored
#                                                       jobs and what the committed grids made of them
# results/speed_accuracy/ is ignored by git; results/reference/speed_accuracy/ holds the reference
# (README.md there: the command, the date and the machine).
#
# Which job CSV a grid's table reads: one function decides per job (speed_accuracy_job_csv):
#   1. results/speed_accuracy/jobs/<job>.csv, the job rule's output, when the job is forced
#      (--forcerun speed_accuracy_run or speed_accuracy_job, --forcerun that file, or --forceall),
#      when that file exists (a job run here, kept and used from then on; the rule reruns it when its code or the engine
#      changed, as before), or when the reference has no such job (a new setting: it runs);
#   2. else results/reference/speed_accuracy/jobs/<job>.csv, the stored job (no rule makes it).
# So `snakemake speed_accuracy` on a fresh clone redraws the tables, figures and recommendations
# from the stored jobs in seconds, into results/speed_accuracy/; a job rerun (forced, or its file
# targeted: snakemake results/speed_accuracy/jobs/<job>.csv) replaces the stored one from then on.
# speed_accuracy_reference copies the fresh jobs and the grids' outputs back into the reference; it
# declares no outputs, so it is never the producer of a table's input.

import math
import os
import shutil
import warnings

from analysis import speed_accuracy as speed_accuracy_lib
from engine.scene import scene_from_dict

# the schema's default when the config leaves the key out (common.smk's validate_config fills it in)
SPEED_ACCURACY_GRIDS_FILE = repo_path(config["speed_accuracy_config"])
if not SPEED_ACCURACY_GRIDS_FILE.is_file():
    raise WorkflowError(f"{CONFIG_LABEL}: speed_accuracy_config = {short_repr(config['speed_accuracy_config'])}: "
                        f"no such file ({SPEED_ACCURACY_GRIDS_FILE})")
SPEED_ACCURACY = yaml.safe_load(SPEED_ACCURACY_GRIDS_FILE.read_text())
validate_config(SPEED_ACCURACY, str(REPO / "workflow/schemas/speed_accuracy.schema.yaml"),
                f"Invalid speed-accuracy config ({SPEED_ACCURACY_GRIDS_FILE.name})")
SPEED_ACCURACY_DIR = "results/speed_accuracy"  # outputs (ignored by git)
SPEED_ACCURACY_REFERENCE_DIR = "results/reference/speed_accuracy"  # the stored reference (in git)
SPEED_ACCURACY_GRIDS = {name: speed_accuracy_lib.expand_grid(SPEED_ACCURACY, name) for name in SPEED_ACCURACY["grids"]}
SPEED_ACCURACY_JOBS = {}  # job -> setting, over all grids; a job shared by two grids must agree
for _grid, _jobs in SPEED_ACCURACY_GRIDS.items():
    for _job, _setting in _jobs.items():
        if SPEED_ACCURACY_JOBS.setdefault(_job, _setting) != _setting:
            raise ValueError(f"speed_accuracy: job {_job} of grid {_grid!r} differs from the same job of another "
                             f"grid (a bug: equal names must mean equal runs)")
# every setting must be a scene the engine accepts, before any job starts (as the sweep does);
# its normalised text is what the job's scene file holds
SPEED_ACCURACY_SCENES = {}  # job -> scene YAML
for _job, _setting in SPEED_ACCURACY_JOBS.items():
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # regime warnings (bx < 3 is coarse) are what the study measures
            SPEED_ACCURACY_SCENES[_job] = scene_from_dict(speed_accuracy_lib.setting_scene(_setting)).to_yaml()
    except ValueError as err:
        raise ValueError(f"speed_accuracy: setting {_job} is not a valid scene: {err}") from err


def speed_accuracy_dir(grid):
    return SPEED_ACCURACY_DIR if grid == "quick" else f"{SPEED_ACCURACY_DIR}/{grid}"


def speed_accuracy_job_forced(fresh):
    """Whether the command line forces the job whose output is `fresh` (the header)."""
    settings = workflow.dag_settings  # set once the command line is read: asked from an input function
    if settings is None:
        return False
    forcerun = {str(target) for target in (settings.forcerun or ())}
    return bool(settings.forceall) or bool({"speed_accuracy_run", "speed_accuracy_job", fresh} & forcerun)


def speed_accuracy_job_csv(job):
    """The CSV a table reads for one job: fresh (the job rule's output) or stored (the header)."""
    fresh = f"{SPEED_ACCURACY_DIR}/jobs/{job}.csv"
    stored = f"{SPEED_ACCURACY_REFERENCE_DIR}/jobs/{job}.csv"
    if speed_accuracy_job_forced(fresh) or os.path.exists(fresh) or not os.path.exists(stored):
        return fresh
    return stored


def speed_accuracy_runtime(wildcards, attempt):
    """Minutes: 250 core-ns per particle-step (2.5x the unloaded engine) plus start-up; doubled per retry."""
    s = SPEED_ACCURACY_JOBS[wildcards.job]
    particles = s["density"] * s["box"][0] * s["box"][1] * s["box"][2]
    return int(math.ceil(2 + 250e-9 * particles * s["steps"] / 60)) * 2 ** (attempt - 1)


wildcard_constraints:
    job=r"(poiseuille|swim|passive)/[^/]+",


rule speed_accuracy_scene:
    output:
        f"{SPEED_ACCURACY_DIR}/runs/{{job}}/scene.yaml",
    params:
        scene=lambda wildcards: SPEED_ACCURACY_SCENES[wildcards.job],
    localrule: True
    shell:
        "printf '%s' {params.scene:q} > {output}"


rule speed_accuracy_run:
    input:
        f"{SPEED_ACCURACY_DIR}/runs/{{job}}/scene.yaml",
    output:
        run=f"{SPEED_ACCURACY_DIR}/runs/{{job}}/run.nc",
        cost=f"{SPEED_ACCURACY_DIR}/runs/{{job}}/run.cost.json",
    log:
        f"{SPEED_ACCURACY_DIR}/runs/{{job}}/engine.log",
    params:
        # an engine change reruns every job (the same fingerprint as the sweep's runs, common.smk)
        engine=ENGINE_FINGERPRINT,
    threads: lambda wildcards: SPEED_ACCURACY_JOBS[wildcards.job]["threads"]
    resources:
        runtime=speed_accuracy_runtime,
    shell:
        "exec {ENGINE_PYTHON:q} -m engine run {input} --out {output.run} --cost {output.cost} --threads {threads} "
        "> {log} 2>&1"


rule speed_accuracy_job:
    input:
        run=f"{SPEED_ACCURACY_DIR}/runs/{{job}}/run.nc",
        cost=f"{SPEED_ACCURACY_DIR}/runs/{{job}}/run.cost.json",
    output:
        f"{SPEED_ACCURACY_DIR}/jobs/{{job}}.csv",
    log:
        f"{SPEED_ACCURACY_DIR}/jobs/{{job}}.log",
    params:
        setting=lambda wildcards: SPEED_ACCURACY_JOBS[wildcards.job],
        engine=ENGINE_FINGERPRINT,
    localrule: True
    script:
        "../scripts/speed_accuracy_job.py"


for _grid, _jobs in SPEED_ACCURACY_GRIDS.items():
    _dir = speed_accuracy_dir(_grid)
    _observables = speed_accuracy_lib.grid_observables(_jobs)

    rule:
        name:
            f"speed_accuracy_table_{_grid}"
        localrule: True
        input:
            # a function, so that it is asked when the DAG is built (the command line known)
            lambda wildcards, jobs=tuple(_jobs): [speed_accuracy_job_csv(job) for job in jobs],
        output:
            report(f"{_dir}/table.csv", caption="../report/speed_accuracy_table.rst", category="Speed and accuracy",
                   labels={"grid": _grid, "item": "table"}),
        script:
            "../scripts/speed_accuracy_table.py"

    rule:
        name:
            f"speed_accuracy_pareto_{_grid}"
        localrule: True
        input:
            f"{_dir}/table.csv",
        output:
            png=[report(f"{_dir}/pareto_{name}.png", caption="../report/speed_accuracy_pareto.rst",
                        category="Speed and accuracy", labels={"grid": _grid, "item": f"Pareto {name}"})
                 for name in _observables],
            pdf=[f"{_dir}/pareto_{name}.pdf" for name in _observables],
        params:
            observables=_observables,
            tolerances=SPEED_ACCURACY["tolerances"],
            cost=SPEED_ACCURACY["cost"],
            grid=_grid,
        script:
            "../scripts/speed_accuracy_pareto.py"

    rule:
        name:
            f"speed_accuracy_recommendations_{_grid}"
        localrule: True
        input:
            f"{_dir}/table.csv",
        output:
            report(f"{_dir}/recommendations.md", caption="../report/speed_accuracy_recommendations.rst",
                   category="Speed and accuracy", labels={"grid": _grid, "item": "recommendations"}),
        params:
            tolerances=SPEED_ACCURACY["tolerances"],
            sigmas=SPEED_ACCURACY["sigmas"],
            cost=SPEED_ACCURACY["cost"],
            grid=_grid,
        script:
            "../scripts/speed_accuracy_recommendations.py"

    rule:
        name:
            "speed_accuracy" if _grid == "quick" else f"speed_accuracy_{_grid}"
        localrule: True
        input:
            f"{_dir}/table.csv",
            f"{_dir}/recommendations.md",
            [f"{_dir}/pareto_{name}.{ext}" for name in _observables for ext in ("png", "pdf")],


# The fresh jobs and the grids' outputs -> the reference in git (results/reference/speed_accuracy/):
#   python -m snakemake --cores 1 speed_accuracy_reference
# It rebuilds the outputs of every grid that has a table in the reference (from fresh jobs where
# there are, stored ones elsewhere), then copies those outputs (PNGs, no PDFs) and every job CSV in
# results/speed_accuracy/jobs/ over the reference's. No outputs declared: it runs whenever asked.
# The date and machine in the reference's README.md are edited by hand.
SPEED_ACCURACY_REFERENCE_GRIDS = [grid for grid in SPEED_ACCURACY_GRIDS
                                  if os.path.exists(speed_accuracy_dir(grid).replace(SPEED_ACCURACY_DIR, SPEED_ACCURACY_REFERENCE_DIR, 1)
                                                    + "/table.csv")]


rule speed_accuracy_reference:
    input:
        [f"{speed_accuracy_dir(grid)}/{name}" for grid in SPEED_ACCURACY_REFERENCE_GRIDS
         for name in ("table.csv", "recommendations.md",
                      *(f"pareto_{observable}.png"
                        for observable in speed_accuracy_lib.grid_observables(SPEED_ACCURACY_GRIDS[grid])))],
    localrule: True
    run:
        fresh_jobs = [f"{SPEED_ACCURACY_DIR}/jobs/{job}.csv" for job in SPEED_ACCURACY_JOBS]
        for path in list(input) + [path for path in fresh_jobs if os.path.exists(path)]:
            target = SPEED_ACCURACY_REFERENCE_DIR + path[len(SPEED_ACCURACY_DIR):]
            os.makedirs(os.path.dirname(target), exist_ok=True)
            shutil.copy2(path, target)
            print(f"copied {path} -> {target}")
