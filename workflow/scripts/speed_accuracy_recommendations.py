"""Snakemake script: table.csv -> recommendations.md (analysis.speed_accuracy.recommendations_markdown)."""

import pandas as pd

from analysis import speed_accuracy as sa

table = pd.read_csv(snakemake.input[0])  # noqa: F821
text = sa.recommendations_markdown(table, snakemake.params.tolerances, sigmas=snakemake.params.sigmas,  # noqa: F821
                                   grid=snakemake.params.grid, cost=snakemake.params.cost)  # noqa: F821
with open(snakemake.output[0], "w") as f:  # noqa: F821
    f.write(text + "\n")
