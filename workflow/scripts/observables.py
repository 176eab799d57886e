"""Snakemake script: one engine run file -> its observables on tU0/sigma (analysis.aggregate)."""

import xarray as xr

from analysis.aggregate import reduce_run, write_netcdf

with xr.open_dataset(snakemake.input[0]) as run:  # noqa: F821 - set by Snakemake
    # the grid point and seed index are the run file's own labels; the path only names the run
    observables = reduce_run(run.load(), snakemake.params.run)  # noqa: F821
write_netcdf(observables, snakemake.output[0])  # noqa: F821
