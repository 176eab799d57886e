"""Snakemake script: the jobs' CSVs -> table.csv, one row per job and observable.

Observables without theory (SRD+a's viscosity) get their reference here: the grid's finest
setting (analysis.speed_accuracy.errors_against_finest), labelled as such in `reference`.
"""

import pandas as pd

from analysis import speed_accuracy as sa

table = pd.concat([pd.read_csv(path) for path in snakemake.input], ignore_index=True)  # noqa: F821
if "viscosity_srda" in set(table["observable"]):
    finest = sa.errors_against_finest(table, "viscosity_srda")
    table.loc[finest.index, finest.columns] = finest
order = {name: i for i, name in enumerate(sa.OBSERVABLES)}
table = table.sort_values(["observable", "collision", "density", "dt", "bx", "threads"],
                          key=lambda column: column.map(order) if column.name == "observable" else column)
table.to_csv(snakemake.output[0], index=False, float_format="%.6g")  # noqa: F821
