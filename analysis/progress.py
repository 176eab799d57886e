"""What a sweep has found so far: the fixed points of its finished runs, while the rest run.

    python -m analysis.progress [--configfile config/paper_local_beta_scan.yaml] [--figure STEM]

A long sweep (the paper's geometry runs for hours) writes each run's `run.nc` only when that
run is complete. This reads the run files that exist among the config's runs, reduces and
aggregates them as the workflow does (`analysis.aggregate`), applies the config's fixed-point
criterion (`analysis.fixed_points`) and prints, per grid point, the seeds finished, the
captures, the verdict and <cos theta>, then the critical beta so far; with --figure, the phase
diagram so far too. Points with fewer finished seeds than the criterion's min_seeds are
"undecided", as in the workflow. It writes nothing but the figure asked for and takes no
Snakemake lock, so it runs beside the sweep; run it from the repository (the runs are under
results/runs/). The figures and summary.md come from the workflow once every run is there.
"""

from __future__ import annotations

import argparse
import warnings
from pathlib import Path

import jsonschema
import pandas as pd
import xarray as xr
import yaml

from analysis.aggregate import AggregationError, aggregate_timeseries, reduce_run
from analysis.fixed_points import Criterion, critical_beta_scans, fixed_point_table, grid_point_markdown
from analysis.sweep import expand_sweep

REPO = Path(__file__).resolve().parent.parent
SCHEMA = REPO / "workflow/schemas/config.schema.yaml"


def load_config(path) -> dict:
    """The config as the workflow sees it: validated against its schema, with the schema's
    defaults filled in (as snakemake.utils.validate does: the recipe of jsonschema's FAQ; the
    analysis does not import Snakemake)."""
    schema = yaml.safe_load(SCHEMA.read_text())
    check = jsonschema.Draft202012Validator.VALIDATORS["properties"]

    def properties_with_defaults(validator, properties, instance, subschema):
        for name, spec in properties.items():
            if "default" in spec:
                instance.setdefault(name, spec["default"])
        yield from check(validator, properties, instance, subschema)

    validator = jsonschema.validators.extend(jsonschema.Draft202012Validator, {"properties": properties_with_defaults})
    config = yaml.safe_load(Path(path).read_text())
    validator(schema).validate(config)
    return config


def config_or_exit(parser: argparse.ArgumentParser, path) -> dict:
    """`load_config`, or the command's exit with one line naming the file, or the key and its
    value that the schema refuses."""
    try:
        return load_config(path)
    except OSError as error:
        parser.error(f"--configfile {path}: {error.strerror or error}")
    except jsonschema.ValidationError as error:  # one line naming the key and its value
        key = ".".join(map(str, error.absolute_path)) or "top level"
        parser.error(f"invalid config ({path}): {key} = {error.instance!r}: {error.message}")


def finished_runs(config: dict, root=".") -> tuple[list[str], list[str]]:
    """(finished, missing): the config's runs with and without a run.nc under root/results/runs."""
    template = yaml.safe_load((REPO / config["scene_template"]).read_text())
    runs = list(expand_sweep(config, template).index)
    finished = {run for run in runs if (Path(root) / "results/runs" / run / "run.nc").exists()}
    return [run for run in runs if run in finished], [run for run in runs if run not in finished]


def progress_table(config: dict, runs: list[str], criterion: Criterion, root=".") -> tuple[pd.DataFrame | None, dict]:
    """The fixed-point table (`fixed_point_table`) of the given finished runs, and {run: why}
    for those that could not be read (a file of an older engine without the sweep's labels,
    say: the workflow would rerun it); no table if none could."""
    observables, skipped = [], {}
    for run in runs:
        try:
            with xr.open_dataset(Path(root) / "results/runs" / run / "run.nc") as data:
                observables.append(reduce_run(data.load(), run))
        except (AggregationError, OSError, KeyError, ValueError) as error:
            skipped[run] = str(error)
    if not observables:
        return None, skipped
    timeseries = aggregate_timeseries(observables, config["sampling"]["samples_per_time_unit"])
    with warnings.catch_warnings():  # undecided points with too few seeds warn; the table says so
        warnings.simplefilter("ignore")
        return fixed_point_table(timeseries, criterion), skipped


def report(config: dict, root=".", figure=None) -> str:
    """The text the command prints; with `figure` (a path without suffix), also the phase
    diagram so far (`analysis.figures.phase_diagram`, <cos theta> over beta and bz/bx) as
    figure.png and figure.pdf."""
    done, missing = finished_runs(config, root)
    lines = [f"{config['name']}: {len(done)} of {len(done) + len(missing)} runs finished"]
    if not (Path(root) / "results/runs").is_dir():
        lines.append(f"(no results/runs/ in {Path(root).resolve()}: run this where the sweep runs)")
    criterion = Criterion(**config["fixed_points"])
    table, skipped = progress_table(config, done, criterion, root) if done else (None, {})
    lines += [f"skipped {run}: {why}" for run, why in skipped.items()]
    if table is None:
        return "\n".join(lines + ["(no fixed points yet)"])
    if figure is not None:
        from analysis import figures  # matplotlib only when a figure is asked for

        paths = figures.save(figures.phase_diagram(table, config["base"], "aspect", criterion), figure)
        lines.append(f"phase diagram so far: {', '.join(map(str, paths))}")
    lines += ["", *grid_point_markdown(table), "", "critical beta so far:"]
    scans = critical_beta_scans(table, config["base"], criterion)
    lines += [f"  {name} = {value:g}: {fit.text()}" + (f"; paper {paper}" if paper != "" else "")
              for name, value, fit, paper in scans] or ["  (no scan of two or more beta >= 0 finished yet)"]
    return "\n".join(lines)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--configfile", default="config/config.yaml")
    p.add_argument("--figure", metavar="STEM", help="also draw the phase diagram so far to STEM.png and STEM.pdf")
    args = p.parse_args(argv)
    print(report(config_or_exit(p, args.configfile), figure=args.figure))


if __name__ == "__main__":
    main()
