# Configuration, validation and the sweep table. Everything here runs when Snakemake parses
# the workflow, i.e. before any job starts: a bad config or a grid point the engine would
# reject stops the workflow here, and the size and cost of the sweep are printed.

import os
import sys
from pathlib import Path

import yaml
from snakemake.exceptions import WorkflowError
from snakemake.utils import validate

REPO = Path(workflow.basedir)
# Jobs (shell commands, scripts) import engine/ and analysis/ from this checkout.
sys.path.insert(0, str(REPO))
os.environ["PYTHONPATH"] = os.pathsep.join(p for p in (str(REPO), os.environ.get("PYTHONPATH")) if p)

from analysis import sweep
from engine import SOURCE_HASH as ENGINE_SOURCE_HASH  # hashed once, when the engine is imported
from engine.provenance import engine_version


def repo_path(path):
    """A config path: absolute, or relative to the repository."""
    path = Path(path)
    return path if path.is_absolute() else REPO / path


def config_key(path):
    """A key path as written in the config: studies.s.product.bx[1]."""
    text = ""
    for part in path:
        text += f"[{part}]" if isinstance(part, int) else f"{'.' if text else ''}{part}"
    return text


def short_repr(value, limit=60):
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def config_error(error, label):
    """One line for a jsonschema error: the key path, its value and what is wrong, with the
    nearest known key for a misspelt one."""
    import difflib

    path = list(error.absolute_path)
    if error.validator == "additionalProperties" and isinstance(error.instance, dict):
        known = list(error.schema.get("properties", {}))
        problems = []
        for key in [k for k in error.instance if k not in known]:
            guess = difflib.get_close_matches(str(key), known, n=1)
            hint = f"did you mean {config_key([*path, guess[0]])}?" if guess else f"the keys here are {', '.join(known)}"
            problems.append(f"{config_key([*path, key])} = {short_repr(error.instance[key])}: no such key ({hint})")
        if problems:
            return f"{label}: {'; '.join(problems)}"
    if error.validator == "required":
        return f"{label}: {config_key(path) or 'top level'}: {error.message}"
    return f"{label}: {config_key(path) or 'top level'} = {short_repr(error.instance)}: {error.message}"


def validate_config(data, schema, label):
    """snakemake.utils.validate (which also fills in the schema's defaults), but a failure is one
    line naming the key path and the value instead of jsonschema's dump of the whole schema."""
    try:
        validate(data, schema)
    except WorkflowError:
        import jsonschema

        validator = jsonschema.Draft202012Validator(yaml.safe_load(Path(schema).read_text()))
        errors = list(validator.iter_errors(data))
        if not errors:
            raise
        # a misspelt key usually also leaves a required one missing: name the misspelling
        unknown = [e for e in errors if e.validator == "additionalProperties"]
        error = unknown[0] if unknown else jsonschema.exceptions.best_match(errors)
        more = f" (and {len(errors) - 1} more)" if len(errors) > 1 else ""
        raise WorkflowError(config_error(error, label) + more) from None


def config_booleans(data, overrides, schema):
    """--config KEY=true hands the string 'true' on (Snakemake parses a value with YAML's base
    loader, which turns only True and False into booleans): a top-level boolean key set by
    --config takes true and false as the booleans they mean."""
    properties = yaml.safe_load(Path(schema).read_text())["properties"]
    for key, value in overrides.items():
        if properties.get(key, {}).get("type") == "boolean" and value in ("true", "false"):
            data[key] = value == "true"


# The config is the Snakefile's default (config/config.yaml) or what --configfile gave, with --config on top.
# Every key the workflow reads is in it, the speed-accuracy and stability targets' included
# (speed_accuracy_config, stability_full): the schema fills in the defaults of those left out.
CONFIG_SCHEMA = str(REPO / "workflow/schemas/config.schema.yaml")
CONFIG_OVERRIDES = getattr(getattr(workflow, "config_settings", None), "config", None) or {}
CONFIG_SOURCES = [str(f) for f in workflow.overwrite_configfiles] or ["config/config.yaml"]
if CONFIG_OVERRIDES:
    CONFIG_SOURCES.append("--config")
CONFIG_LABEL = f"Invalid config ({' + '.join(CONFIG_SOURCES)})"
config_booleans(config, CONFIG_OVERRIDES, CONFIG_SCHEMA)
validate_config(config, CONFIG_SCHEMA, CONFIG_LABEL)

SCENE_TEMPLATE = yaml.safe_load(repo_path(config["scene_template"]).read_text())
SWEEP = sweep.expand_sweep(config, SCENE_TEMPLATE)
SWEPT = sweep.swept_parameters(SWEEP)
RUNS = list(SWEEP.index)

# An engine change reruns every run it made. Snakemake's rerun triggers see a rule's own command,
# script and params, not the modules they import, so the engine's version and source hash go
# into the params of every rule that uses the engine.
ENGINE_FINGERPRINT = f"{engine_version()}+{ENGINE_SOURCE_HASH}"

# Runs are shared by every sweep (a run's path is its parameters); the rest is per sweep.
RUN_DIR = "results/runs"
OUTPUT_DIR = config["outputs"].rstrip("/")
AGGREGATE_DIR = f"{OUTPUT_DIR}/aggregate"
FIGURE_DIR = f"{OUTPUT_DIR}/figures"
SUMMARY = f"{OUTPUT_DIR}/summary.md"
# The folder in git that `snakemake reference` fills (report.smk); the other reference folders
# belong to the stability, validation and speed-accuracy targets.
REFERENCE_DIR = config["reference"].rstrip("/")
if REFERENCE_DIR.split("/")[2:3] in (["stability"], ["validation"], ["speed_accuracy"]):
    raise WorkflowError(
        f"{CONFIG_LABEL}: reference = {config['reference']!r} is a folder of the "
        f"{REFERENCE_DIR.split('/')[2]} target's stored results; name a folder of its own, "
        "for example results/reference/<sweep>"
    )


def run_file(run, name):
    return f"{RUN_DIR}/{run}/{name}"


# The engine runs on the interpreter that runs Snakemake (a virtual environment's, say), not on
# whatever `python` the PATH finds first.
ENGINE_PYTHON = sys.executable

# The device of every engine run (config engine.device): a param of the run, so a change reruns it.
ENGINE_DEVICE = config["engine"]["device"]

# Checkpoints go beside run.nc as run.ckpt.npz, which is not a declared output: Snakemake deletes
# declared outputs before a job starts, and a restarted job resumes from the checkpoint. The
# checkpoint interval is not a param, so changing it reruns nothing.
CHECKPOINT_OPTION = (
    f" --checkpoint-every {config['engine']['checkpoint_every']}" if config["engine"]["checkpoint_every"] else ""
)


def run_engine_runtime(wildcards, threads, attempt):
    """Minutes for a run on the threads it actually gets (a profile's set-threads included),
    from its steps and particles; doubled on each retry."""
    row = SWEEP.loc[wildcards.run]
    engine = config["engine"]
    efficiency = engine["parallel_efficiency"] if threads > 1 else 1.0
    cost = sweep.core_hours(row["steps"], row["particles"], engine["cost_ns_per_particle_step"], efficiency)
    return sweep.runtime_minutes(cost, threads, engine["runtime_safety_factor"]) * 2 ** (attempt - 1)


def made_by_this_engine(path):
    """Whether run.nc at `path` exists and was written by this engine's sources (a run of
    another engine is rerun: its params differ)."""
    import netCDF4

    try:
        with netCDF4.Dataset(path) as run:
            return getattr(run, "engine_source_hash", None) == ENGINE_SOURCE_HASH
    except OSError:
        return False


def cores_given():
    """--cores, or None where the command sets none (`snakemake --report`, a cluster run, a dry
    run in some Snakemake versions; others give a dry run 1): snakemake raises on workflow.cores then."""
    try:
        return workflow.cores
    except WorkflowError:
        return None


def jobs_given():
    """--jobs where it limits the jobs at a time, i.e. with a cluster executor (a profile's
    `jobs:`); None for a local run, where --jobs means --cores (as it does in a dry run without
    --cores in some Snakemake versions)."""
    try:
        return workflow.nodes
    except (AttributeError, KeyError, WorkflowError):
        return None


def run_threads():
    """Threads of an engine run: a profile's set-threads for run_engine, else the config's."""
    try:
        threads = workflow.resource_settings.overwrite_threads.get("run_engine")
    except AttributeError:
        threads = None
    threads = getattr(threads, "value", threads)
    return int(threads) if isinstance(threads, (int, float)) and threads >= 1 else int(config["engine"]["threads"])


def duration_text(minutes):
    if minutes < 90:
        return f"{minutes:.0f} min"
    if minutes < 48 * 60:
        return f"{minutes / 60:.1f} h"
    return f"{minutes / 1440:.1f} days"


def span_text(values, text=lambda value: f"{value:.2g}"):
    low, high = text(min(values)), text(max(values))
    return low if low == high else f"{low} to {high}"


def planned_cost(todo):
    """The wall time of the runs still to make, on what this command runs them: the --cores
    given (Snakemake gives a job at most that many threads) or, with a cluster executor, per
    job and over --jobs jobs at a time. The core-hours are those of the threads a run gets."""
    engine = config["engine"]
    threads = run_threads()
    nodes, cores = jobs_given(), cores_given()
    if not len(todo):
        return None
    where = f"on --cores {cores}" if cores else "on 1 core (no --cores given)"
    cores = cores or 1
    if not nodes:
        threads = min(threads, cores)
    efficiency = engine["parallel_efficiency"] if threads > 1 else 1.0
    cost = [
        sweep.core_hours(steps, particles, engine["cost_ns_per_particle_step"], efficiency)
        for steps, particles in zip(todo["steps"], todo["particles"])
    ]
    each = f"{threads} thread{'s' if threads > 1 else ''}"
    if nodes:
        limits = [sweep.runtime_minutes(c, threads, engine["runtime_safety_factor"]) for c in cost]
        return (
            f"per cluster job (run_engine, {each}): {span_text(cost)} core-hours, about "
            f"{span_text([60 * c / threads for c in cost], duration_text)} of wall time, runtime limit "
            f"{span_text(limits, duration_text)}, mem_mb {span_text(list(todo['mem_mb']), str)}; {len(todo)} jobs, "
            f"{min(nodes, len(todo))} at a time (--jobs {nodes}): {sum(cost):.3g} core-hours, about "
            f"{duration_text(sweep.wall_minutes(cost, nodes * threads, threads))} of wall time in all"
        )
    at_once = min(cores // threads, len(todo))
    return (
        f"{where}: {at_once} run{'s' if at_once > 1 else ''} at a time, {each} each, "
        f"{sum(cost):.3g} core-hours, about {duration_text(sweep.wall_minutes(cost, cores, threads))} of wall time"
    )


if workflow.is_main_process:
    existing = [run for run in RUNS if made_by_this_engine(run_file(run, "run.nc"))]
    print(
        f"[{config['name']}] {sweep.describe(SWEEP, existing)} "
        f"(engine cost {config['engine']['cost_ns_per_particle_step']} ns per particle-step, "
        f"{config['engine']['threads']} thread(s) per run)",
        file=sys.stderr,
    )
    planned = planned_cost(SWEEP.loc[~SWEEP.index.isin(existing)])
    if planned:
        print(f"[{config['name']}] Runs to make {planned}", file=sys.stderr)
    engine_warnings = sorted({w for text in SWEEP["warnings"] for w in text.splitlines() if w})
    for text in engine_warnings:
        print(f"[{config['name']}] engine warning: {text}", file=sys.stderr)


wildcard_constraints:
    run=r"aspect~[^/]+(/[^/]+)*/seed~\d+",
