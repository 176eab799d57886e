# The speed-accuracy study: what each resolution choice costs and what it buys (docs/speed_accuracy.md).
#   python -m snakemake --cores 2 speed_accuracy          quick grid  -> results/speed_accuracy/
#   python -m snakemake --cores 2 speed_accuracy_large    large grid  -> results/speed_accuracy/large/
#   python -m snakemake --cores 2 speed_accuracy --config speed_accuracy_config=FILE   another grids file
# Not part of `rule all`. The grids live in config/speed_accuracy.yaml (the default of the config
# key speed_accuracy_config, workflow/schemas/config.schema.yaml), validated against
# workflow/schemas/speed_accuracy.schema.yaml. Not through --configfile: that replaces the sweep's
# config, which common.smk validates against the sweep schema.
#
#   results/speed_accuracy/jobs/<kind>/<setting>.csv    one job per setting, shared by all grids
#   results/speed_accuracy[/<grid>]/table.csv           one row per job and observable
#   results/speed_accuracy[/<grid>]/pareto_<observable>.{png,pdf}, recommendations.md

import math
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
SPEED_ACCURACY_DIR = "results/speed_accuracy"
SPEED_ACCURACY_GRIDS = {name: speed_accuracy_lib.expand_grid(SPEED_ACCURACY, name) for name in SPEED_ACCURACY["grids"]}
SPEED_ACCURACY_JOBS = {}  # job -> setting, over all grids; a job shared by two grids must agree
for _grid, _jobs in SPEED_ACCURACY_GRIDS.items():
    for _job, _setting in _jobs.items():
        if SPEED_ACCURACY_JOBS.setdefault(_job, _setting) != _setting:
            raise ValueError(f"speed_accuracy: job {_job} of grid {_grid!r} differs from the same job of another "
                             f"grid (a bug: equal names must mean equal runs)")
# every setting must be a scene the engine accepts, before any job starts (as the sweep does)
for _job, _setting in SPEED_ACCURACY_JOBS.items():
    _scene = (speed_accuracy_lib.poiseuille_scene if _setting["kind"] == "poiseuille" else speed_accuracy_lib.body_scene)(_setting)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # regime warnings (bx < 3 is coarse) are what the study measures
            scene_from_dict(_scene)
    except ValueError as err:
        raise ValueError(f"speed_accuracy: setting {_job} is not a valid scene: {err}") from err


def speed_accuracy_dir(grid):
    return SPEED_ACCURACY_DIR if grid == "quick" else f"{SPEED_ACCURACY_DIR}/{grid}"


def speed_accuracy_runtime(wildcards, attempt):
    """Minutes: 250 core-ns per particle-step (2.5x the unloaded engine) plus start-up; doubled per retry."""
    s = SPEED_ACCURACY_JOBS[wildcards.job]
    particles = s["density"] * s["box"][0] * s["box"][1] * s["box"][2]
    return int(math.ceil(2 + 250e-9 * particles * s["steps"] / 60)) * 2 ** (attempt - 1)


wildcard_constraints:
    job=r"(poiseuille|swim|passive)/[^/]+",


rule speed_accuracy_job:
    output:
        f"{SPEED_ACCURACY_DIR}/jobs/{{job}}.csv",
    log:
        f"{SPEED_ACCURACY_DIR}/jobs/{{job}}.log",
    params:
        setting=lambda wildcards: SPEED_ACCURACY_JOBS[wildcards.job],
        # an engine change reruns every job (the same fingerprint as the sweep's runs, common.smk)
        engine=ENGINE_FINGERPRINT,
    threads: lambda wildcards: SPEED_ACCURACY_JOBS[wildcards.job]["threads"]
    resources:
        runtime=speed_accuracy_runtime,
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
            [f"{SPEED_ACCURACY_DIR}/jobs/{job}.csv" for job in _jobs],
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
