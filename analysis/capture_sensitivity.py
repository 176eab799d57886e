"""How the critical beta of a beta scan depends on what "captured" means.

    python -m analysis.capture_sensitivity --configfile config/paper_local_beta_scan.yaml \
        [--late 0.2 0.34 0.5] [--distance 0.25 0.5 1 2] [--figure STEM]

The paper states no capture criterion; this project's (analysis.fixed_points) calls a seed
captured if its surface distance d_s stays below ``capture_distance_over_bx * bx`` throughout
the last ``late_fraction`` of the run. This applies the config's criterion with every pair of
the given late fractions and capture distances to the sweep's aggregate
(``<outputs>/aggregate/timeseries.nc``, which the workflow's `aggregate` rule writes) and
prints, per pair, the captures by beta and the critical beta with its interval
(analysis.critical_beta) per aspect ratio, beside the paper's. With --figure it also draws
(a) every seed's largest late-window d_s against beta, with the capture distances as lines,
and (b) the critical beta against the capture distance (analysis.figures.capture_sensitivity).
It writes nothing else; run it from the repository, where the sweep wrote its results.
"""

from __future__ import annotations

import argparse
import warnings
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import xarray as xr

from analysis.fixed_points import (PAPER_CRITICAL_BETA, Criterion, critical_betas, fixed_point_table, late_max, window_means,
                                   late_window, matching_rows)
from analysis.sweep import canonical_point

DEFAULT_LATE_FRACTIONS = (0.2, 0.34, 0.5)
DEFAULT_DISTANCES_OVER_BX = (0.25, 0.5, 1.0, 2.0)
SENSITIVITY_COLUMNS = ["late_fraction", "capture_distance_over_bx", "aspect", "captures", "critical_beta",
                       "critical_beta_low", "critical_beta_high", "paper"]


def seed_distances(timeseries: xr.Dataset, base: dict, late_fraction: float) -> pd.DataFrame:
    """One row per (aspect, beta, seed) with data at the base point (the other parameters
    fixed): the largest and the mean surface distance over the late window, in units of bx."""
    base = canonical_point(base)
    fixed = {name: base[name] for name in timeseries["surface_distance"].dims
             if name not in ("aspect", "beta", "seed", "tau")}
    selected = timeseries["surface_distance"].sel(fixed)
    tau = timeseries["tau"].values
    rows = []
    for aspect in selected["aspect"].values:
        for beta in selected["beta"].values:
            d = selected.sel(aspect=aspect, beta=beta).transpose("seed", "tau").values / float(base["bx"])
            has_data = np.isfinite(d).any(axis=1)
            if not has_data.any():
                continue
            late, _, _ = late_window(tau, d[has_data], late_fraction)
            means = window_means(d[has_data], late)
            for seed, d_max, d_mean in zip(selected["seed"].values[has_data], late_max(d[has_data], late), means):
                rows.append({"aspect": float(aspect), "beta": float(beta), "seed": int(seed),
                             "late_max_over_bx": float(d_max), "late_mean_over_bx": float(d_mean)})
    return pd.DataFrame(rows, columns=["aspect", "beta", "seed", "late_max_over_bx", "late_mean_over_bx"])


def sensitivity_table(timeseries: xr.Dataset, base: dict, criterion: Criterion, late_fractions=DEFAULT_LATE_FRACTIONS,
                      distances_over_bx=DEFAULT_DISTANCES_OVER_BX) -> pd.DataFrame:
    """One row per (late fraction, capture distance, aspect ratio): the captures by beta at the
    base point and the critical beta (estimate, low, high; NaN without a scan), the rest of
    `criterion` unchanged."""
    at_base_point = {k: v for k, v in canonical_point(base).items() if k not in ("aspect", "beta")}
    rows = []
    for late_fraction in late_fractions:
        for distance in distances_over_bx:
            varied = replace(criterion, late_fraction=float(late_fraction), capture_distance_over_bx=float(distance))
            with warnings.catch_warnings():  # too few seeds for a verdict warns; the table shows counts
                warnings.simplefilter("ignore")
                table = fixed_point_table(timeseries, varied)
            fits = critical_betas(table, base, "aspect", varied)
            for aspect, group in matching_rows(table, at_base_point).groupby("aspect"):
                fit = fits.get(float(aspect))
                group = group.sort_values("beta")
                rows.append({
                    "late_fraction": float(late_fraction), "capture_distance_over_bx": float(distance),
                    "aspect": float(aspect),
                    "captures": " ".join(f"{b:g}:{c}/{s}" for b, c, s in zip(group["beta"], group["captured"], group["seeds"])),
                    "critical_beta": fit.estimate if fit else np.nan,
                    "critical_beta_low": fit.low if fit else np.nan,
                    "critical_beta_high": fit.high if fit else np.nan,
                    "paper": PAPER_CRITICAL_BETA.get(float(aspect), np.nan),
                })
    return pd.DataFrame(rows, columns=SENSITIVITY_COLUMNS)


def markdown(table: pd.DataFrame, criterion: Criterion) -> list[str]:
    """`sensitivity_table` as markdown lines, the row of `criterion` itself marked."""
    lines = ["| late fraction | capture distance / bx | bz/bx | captured by beta (beta:captured/seeds) "
             f"| critical beta [{100 * criterion.confidence:g} %] | paper |",
             "|---|---|---|---|---|---|"]
    for row in table.itertuples(index=False):
        mark = " (the config's)" if (np.isclose(row.late_fraction, criterion.late_fraction)
                                     and np.isclose(row.capture_distance_over_bx, criterion.capture_distance_over_bx)) else ""
        fit = (f"{row.critical_beta:.2f} [{row.critical_beta_low:.2f}, {row.critical_beta_high:.2f}]"
               if np.isfinite(row.critical_beta) else "no scan")
        paper = f"{row.paper:g}" if np.isfinite(row.paper) else ""
        lines.append(f"| {row.late_fraction:g}{mark} | {row.capture_distance_over_bx:g} | {row.aspect:g} | {row.captures} "
                     f"| {fit} | {paper} |")
    return lines


def main(argv=None):
    from analysis.progress import config_or_exit

    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--configfile", default="config/config.yaml")
    p.add_argument("--late", type=float, nargs="+", default=DEFAULT_LATE_FRACTIONS, metavar="FRACTION",
                   help="late fractions of the run (default: %(default)s)")
    p.add_argument("--distance", type=float, nargs="+", default=DEFAULT_DISTANCES_OVER_BX, metavar="D",
                   help="capture distances in units of bx (default: %(default)s)")
    p.add_argument("--figure", metavar="STEM", help="also draw the figure to STEM.png and STEM.pdf")
    args = p.parse_args(argv)
    config = config_or_exit(p, args.configfile)
    criterion = Criterion(**config["fixed_points"])
    for flag, field, values in (("--late", "late_fraction", args.late),
                                ("--distance", "capture_distance_over_bx", args.distance)):
        for value in values:  # the criterion's own range checks, before any work
            try:
                replace(criterion, **{field: value})
            except ValueError as error:
                p.error(f"{flag} {value:g}: {error}")
    path = Path(config["outputs"]) / "aggregate/timeseries.nc"
    if not path.is_file():
        p.error(f"{path}: no aggregate; make it first with "
                f"`python -m snakemake --cores 2 {path} --configfile {args.configfile}`")
    with xr.open_dataset(path) as data:
        timeseries = data.load()
    table = sensitivity_table(timeseries, config["base"], criterion, args.late, args.distance)
    print(f"{config['name']}: critical beta by capture criterion ({path})\n")
    print("\n".join(markdown(table, criterion)))
    if args.figure:
        from analysis import figures

        distances = seed_distances(timeseries, config["base"], criterion.late_fraction)
        paths = figures.save(figures.capture_sensitivity(distances, table, criterion), args.figure)
        print(f"\nfigure: {', '.join(map(str, paths))}")


if __name__ == "__main__":
    main()
