# The single-body validations: equipartition, orientation correlation, swimming speed and flow
# field of embedded spheroids against theory (docs/records/validation_bodies.md; the paper's Figs. 4-6).
#   python -m snakemake --cores 2 validation                 every run and figure of config/validation.yaml
#   python -m snakemake --cores 2 results/validation_bodies/figure_5.png   one figure and the runs it needs
#   python -m snakemake --cores 2 validation --config validation_config=FILE   another list of runs and figures
#   python -m snakemake --cores 1 validation_reference       copy the fresh figures into results/reference/validation/
# Not part of `rule all`: the listed runs take about 17 core-hours. Each run is one
# `python studies/validate_bodies.py ARGS` (a scene file, python -m engine run, checkpoints where
# --chunk-steps says: a failed or interrupted job leaves its checkpoint, which the rerun continues),
# saved as results/validation_bodies/NAME.npz + NAME.json (+ NAME_flow.npz for a flow run), NAME
# given by its arguments (validate_bodies.run_name); each figure draws saved runs into
# results/validation_bodies/STEM.png (+ .pdf). results/validation_bodies/ is ignored by git.

import os
import re
import shlex
import shutil
import sys

from studies import validate_bodies as validate_bodies_script

VALIDATION_FILE = repo_path(config["validation_config"])
if not VALIDATION_FILE.is_file():
    raise WorkflowError(f"{CONFIG_LABEL}: validation_config = {short_repr(config['validation_config'])}: "
                        f"no such file ({VALIDATION_FILE})")
VALIDATION = yaml.safe_load(VALIDATION_FILE.read_text())
validate_config(VALIDATION, str(REPO / "workflow/schemas/validation.schema.yaml"),
                f"Invalid validation config ({VALIDATION_FILE.name})")
VALIDATION_DIR = "results/validation_bodies"  # outputs (ignored by git)
VALIDATION_REFERENCE_DIR = "results/reference/validation"  # the figures in git
VALIDATION_RUNS = {}  # name -> the run's arguments
for _args in VALIDATION["runs"]:
    try:
        _name = validate_bodies_script.run_name(validate_bodies_script.parse(shlex.split(_args)))
    except SystemExit as err:  # argparse's message is on stderr
        raise WorkflowError(f"Invalid validation config ({VALIDATION_FILE.name}): runs: {_args!r} is not a "
                            "run of studies/validate_bodies.py (its message is above)") from err
    if _name in VALIDATION_RUNS:
        raise WorkflowError(f"Invalid validation config ({VALIDATION_FILE.name}): runs {VALIDATION_RUNS[_name]!r} "
                            f"and {_args!r} are the same run {_name}")
    VALIDATION_RUNS[_name] = _args
for _stem, _figure in VALIDATION["figures"].items():
    _unknown = [name for name in _figure["runs"] if name not in VALIDATION_RUNS]
    if _unknown:
        raise WorkflowError(f"Invalid validation config ({VALIDATION_FILE.name}): figures.{_stem}.runs: "
                            f"{_unknown} are not among the runs (their names: {sorted(VALIDATION_RUNS)})")
    _not_flows = [name for name in _figure["runs"] if not name.startswith("flow_")]
    if _figure["draw"] == "figure6" and _not_flows:
        raise WorkflowError(f"Invalid validation config ({VALIDATION_FILE.name}): figures.{_stem}: figure6 "
                            f"draws flow runs only, not {_not_flows}")
VALIDATION_FIGURES = [f"{VALIDATION_DIR}/{stem}.png" for stem in VALIDATION["figures"]]
VALIDATION_PYTHON = sys.executable
# the script by its absolute path (a --directory elsewhere holds the results, not the code); the
# runs do not take it as an input: an edit of its reports must not rerun hours of runs
VALIDATION_SCRIPT = str(REPO / "studies" / "validate_bodies.py")


def validation_run_files(name):
    """What a saved run consists of: its trace and record, and a flow run's field."""
    files = [f"{VALIDATION_DIR}/{name}.npz", f"{VALIDATION_DIR}/{name}.json"]
    return files + [f"{VALIDATION_DIR}/{name}_flow.npz"] if name.startswith("flow_") else files


rule validation:
    input:
        VALIDATION_FIGURES,


wildcard_constraints:
    validation_run=r"(equipartition|orientation|swim)_[^/]+",
    # a flow run's name ends with its beta: NAME_flow.npz is its field, not a run called NAME_flow
    validation_flow=r"flow_[^/]+_beta[^/_]+",
    validation_figure="|".join(re.escape(stem) for stem in VALIDATION["figures"]),


rule validation_run:
    output:
        trace=f"{VALIDATION_DIR}/{{validation_run}}.npz",
        record=f"{VALIDATION_DIR}/{{validation_run}}.json",
    log:
        f"{VALIDATION_DIR}/{{validation_run}}.log",
    params:
        args=lambda wildcards: VALIDATION_RUNS[wildcards.validation_run],
    threads: 1
    shell:
        "NUMBA_NUM_THREADS=1 {VALIDATION_PYTHON} {VALIDATION_SCRIPT} {params.args} --out-dir {VALIDATION_DIR} > {log} 2>&1"


rule validation_flow_run:
    output:
        trace=f"{VALIDATION_DIR}/{{validation_flow}}.npz",
        record=f"{VALIDATION_DIR}/{{validation_flow}}.json",
        field=f"{VALIDATION_DIR}/{{validation_flow}}_flow.npz",
    log:
        f"{VALIDATION_DIR}/{{validation_flow}}.log",
    params:
        args=lambda wildcards: VALIDATION_RUNS[wildcards.validation_flow],
    threads: 1
    shell:
        "NUMBA_NUM_THREADS=1 {VALIDATION_PYTHON} {VALIDATION_SCRIPT} {params.args} --out-dir {VALIDATION_DIR} > {log} 2>&1"


rule validation_figure:
    input:
        script=VALIDATION_SCRIPT,
        runs=lambda wildcards: [path for name in VALIDATION["figures"][wildcards.validation_figure]["runs"]
                                for path in validation_run_files(name)],
    output:
        f"{VALIDATION_DIR}/{{validation_figure}}.png",
        f"{VALIDATION_DIR}/{{validation_figure}}.pdf",
    log:
        f"{VALIDATION_DIR}/{{validation_figure}}.figure.log",
    params:
        draw=lambda wildcards: VALIDATION["figures"][wildcards.validation_figure]["draw"],
        names=lambda wildcards: " ".join(VALIDATION["figures"][wildcards.validation_figure]["runs"]),
        args=lambda wildcards: VALIDATION["figures"][wildcards.validation_figure].get("args", ""),
    threads: 1
    shell:
        "NUMBA_NUM_THREADS=1 {VALIDATION_PYTHON} {input.script} {params.draw} {params.names} {params.args} "
        "--stem {wildcards.validation_figure} --out-dir {VALIDATION_DIR} > {log} 2>&1"


# Fresh figures -> the reference in git, after `validation`; no outputs declared, so it is never the
# producer of an input. The record (docs/records/validation_bodies.md) says which runs made them.
rule validation_reference:
    input:
        VALIDATION_FIGURES,
    localrule: True
    run:
        os.makedirs(VALIDATION_REFERENCE_DIR, exist_ok=True)
        for path in input:
            shutil.copy2(path, VALIDATION_REFERENCE_DIR)
            print(f"copied {path} -> {VALIDATION_REFERENCE_DIR}/")
