"""Snakemake script: the aggregate -> fixed points per grid point, and what each seed did
(analysis.fixed_points)."""

from analysis.aggregate import open_timeseries, write_netcdf
from analysis.fixed_points import Criterion, fixed_point_table, seed_table, table_to_dataset

criterion = Criterion(**snakemake.params.criterion)  # noqa: F821 - set by Snakemake
timeseries = open_timeseries(snakemake.input[0])  # noqa: F821
table = fixed_point_table(timeseries, criterion)
table.to_csv(snakemake.output.csv, index=False, float_format="%.6g")  # noqa: F821
write_netcdf(table_to_dataset(table, criterion), snakemake.output.nc)  # noqa: F821
seed_table(timeseries, criterion).to_csv(snakemake.output.seeds, index=False, float_format="%.6g")  # noqa: F821
