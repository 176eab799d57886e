"""Snakemake script: the aggregate -> the critical beta under other capture criteria (analysis.capture_sensitivity)."""

from analysis.aggregate import open_timeseries
from analysis.capture_sensitivity import sensitivity_table
from analysis.fixed_points import Criterion

criterion = Criterion(**snakemake.params.criterion)  # noqa: F821 - set by Snakemake
table = sensitivity_table(open_timeseries(snakemake.input[0]), snakemake.params.base, criterion)  # noqa: F821
table.to_csv(snakemake.output[0], index=False, float_format="%.6g")  # noqa: F821
