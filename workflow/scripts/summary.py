"""Snakemake script: results/summary.md, the reproduced numbers beside the paper's."""

from dataclasses import asdict

import pandas as pd

from engine.io import read_cost
from analysis import capture_sensitivity
from analysis.aggregate import engines_of_runs
from analysis.fixed_points import (PARTING_FACTOR, Criterion, critical_beta_scans, grid_point_markdown,
                                   paper_comparison, seed_markdown)

p = snakemake.params  # noqa: F821 - set by Snakemake
table = pd.read_csv(snakemake.input.fixed_points)  # noqa: F821
fixed_point_criterion = Criterion(**p.criterion)  # the config's, with the defaults it omits
made_with = engines_of_runs([read_cost(path) for path in snakemake.input.costs])  # noqa: F821 - the runs' own records

lines = [f"# Two squirmers in a slit: {p.name}", ""]
if p.reduced:
    lines += [f"**This is a reduced sweep, not the paper's study.** {p.reduced.strip()}", ""]
lines += [
    f"{p.runs} runs: {p.points} grid points x {p.seeds}; estimated {p.core_hours:.3g} core-hours "
    f"at {p.cost_ns} ns per particle-step. Engine that made the runs: {made_with}.",
    "",
    "Reference: Theers, Westphal, Gompper, Winkler, Soft Matter 12, 7372 (2016), Sec. VI. Each entry is taken "
    "at the sweep's base point with one parameter changed, as in the paper. Base point: "
    + ", ".join(f"{k} = {v}" for k, v in p.base.items())
    + ".",
    "",
    "| quantity | paper | this sweep | agrees |",
    "|---|---|---|---|",
]
for row in paper_comparison(table, p.base, fixed_point_criterion):
    lines.append(f"| {row.quantity} | {row.paper} | {row.reproduced} | {row.agrees} |")

criterion = asdict(fixed_point_criterion)
lines += [
    "",
    "Fixed-point criterion (docs/pipeline.md): late window = last "
    f"{criterion['late_fraction']:g} of the run; a seed is captured if d_s < "
    f"{criterion['capture_distance_over_bx']:g} bx throughout it. A fixed point (yes) needs the captured fraction "
    f"above {criterion['min_captured_fraction']:g} (Wilson interval), no drift of <cos theta> beyond "
    f"+-{criterion['drift_margin_cos_theta']:g} and of <d_s> beyond +-{criterion['drift_margin_over_bx']:g} bx "
    "between the halves of the late window (equivalence tests), and at least "
    f"{criterion['min_seeds']} seeds; each at confidence {criterion['confidence']:g}. Lack of evidence either way "
    "is undecided. Intervals: Student-t over the captured seeds.",
    "",
    "## Critical beta",
    "",
    "Per aspect ratio and per slit width at the base point: where the capture probability of a pair crosses "
    f"{criterion['min_captured_fraction']:g}, from a logistic fit over the seeds of every beta >= 0, with its "
    f"{criterion['confidence']:g} profile-likelihood interval (analysis/critical_beta.py; inf: not bounded by the scan).",
    "",
    "| scan at | critical beta | paper |",
    "|---|---|---|",
]
scans = critical_beta_scans(table, p.base, fixed_point_criterion)
lines += [f"| {name} = {value:g} | {fit.text()} | {paper} |" for name, value, fit, paper in scans]
if not scans:
    lines += ["| (none: this sweep has no scan of two or more beta >= 0 at the base point) | | |"]
else:  # the paper states no capture criterion: how much the critical beta owes to this one
    sensitivity = pd.read_csv(snakemake.input.sensitivity)  # noqa: F821
    lines += [
        "",
        "The same at the base point's aspect ratios under other capture criteria (late window, capture distance; "
        "analysis/capture_sensitivity.py, figure capture_sensitivity):",
        "",
        *capture_sensitivity.markdown(sensitivity, fixed_point_criterion),
    ]
lines += [
    "",
    "## Every grid point",
    "",
]
lines += grid_point_markdown(table)
lines += [
    "",
    "## Every seed",
    "",
    "What each run did (aggregate/seeds.csv): captured as above, and over the late window its largest d_s / bx, "
    "<cos theta> and speed / U0; over the whole run its contacts (d_s below the capture distance), the partings "
    f"among them (d_s then above {PARTING_FACTOR:g} x the capture distance), where the first began and how long "
    "the longest lasted, in sigma/U0 (to its parting or the end of the run).",
    "",
]
lines += seed_markdown(pd.read_csv(snakemake.input.seeds))  # noqa: F821

with open(snakemake.output[0], "w") as f:  # noqa: F821
    f.write("\n".join(lines) + "\n")
