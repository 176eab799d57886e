"""Snakemake script: all observables -> seed statistics on the common axis (analysis.aggregate)."""

from analysis.aggregate import aggregate_timeseries, read_observables, write_netcdf

runs = read_observables(snakemake.input)  # noqa: F821 - set by Snakemake
timeseries = aggregate_timeseries(runs, snakemake.params.samples_per_time_unit)  # noqa: F821
write_netcdf(timeseries, snakemake.output[0])  # noqa: F821
