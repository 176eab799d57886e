"""Snakemake script: one figure of the study (analysis.figures), as PNG and PDF."""

from pathlib import Path

import pandas as pd

from analysis import capture_sensitivity, figures
from analysis.aggregate import open_timeseries
from analysis.fixed_points import Criterion

name = snakemake.params.figure  # noqa: F821 - set by Snakemake
base = snakemake.params.base  # noqa: F821
criterion = Criterion(**snakemake.params.criterion)  # noqa: F821 - the critical beta's level and confidence
timeseries = open_timeseries(snakemake.input.timeseries)  # noqa: F821
table = pd.read_csv(snakemake.input.fixed_points)  # noqa: F821

if name == "fig7_squirmer_types":
    figure = figures.figure_7(timeseries, base)
elif name == "fig9_initial_angle":
    figure = figures.figure_9(timeseries, base)
elif name == "phase_beta_aspect":
    figure = figures.phase_diagram(table, base, y="aspect", criterion=criterion)
elif name == "phase_beta_slit_width":
    figure = figures.phase_diagram(table, base, y="Ly_over_bz", criterion=criterion)
elif name == "walls_vs_periodic":
    figure = figures.comparison(timeseries, base, "walls", "none", ("walls", "periodic y"))
elif name == "spheres_vs_spheroids":
    figure = figures.comparison(timeseries, base, "aspect", 1.0, (f"bz/bx = {base['aspect']:g}", "sphere"))
elif name == "box_size":
    figure = figures.box_size(table, base)
elif name == "capture_sensitivity":
    sensitivity = pd.read_csv(snakemake.input.sensitivity)  # noqa: F821
    distances = capture_sensitivity.seed_distances(timeseries, base, criterion.late_fraction)
    figure = figures.capture_sensitivity(distances, sensitivity, criterion)
else:
    raise ValueError(f"figure = {name!r}: no such figure")

figures.save(figure, Path(snakemake.output.png).with_suffix(""))  # noqa: F821
