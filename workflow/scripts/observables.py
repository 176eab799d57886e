"""Snakemake script: one engine run file -> its observables on tU0/sigma (analysis.aggregate)."""

import xarray as xr

from analysis.aggregate import reduce_run, write_netcdf

with xr.open_dataset(snakemake.input[0]) as run:  # noqa: F821 - set by Snakemake
    p = snakemake.params  # noqa: F821 - the grid point as the workflow planned it, not parsed from the path
    observables = reduce_run(run.load(), p.point, p.seed_index, p.run)
write_netcdf(observables, snakemake.output[0])  # noqa: F821
