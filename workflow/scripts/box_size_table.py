"""Snakemake script: the box-size table (analysis.box_size) from the fixed points and the runs' cost records."""

from pathlib import Path

import pandas as pd

from analysis.box_size import markdown
from engine.io import read_cost

fixed_points = pd.read_csv(snakemake.input.fixed_points)  # noqa: F821 - set by Snakemake
costs = [read_cost(path) for path in snakemake.input.costs]  # noqa: F821
Path(snakemake.output[0]).write_text(markdown(fixed_points, costs))  # noqa: F821
