"""Fixed points: does a grid point reach a stable cooperative state, and which one?

The criterion (docs/pipeline.md), applied to the per-seed series of the aggregate on the common
axis tau = t U0/sigma. The *late window* is the last ``late_fraction`` of the time the point
was simulated.

1. A seed is *captured* if its surface distance d_s stays below ``capture_distance_over_bx * bx``
   throughout the late window: the two swimmers are still in contact. (Diverging pairs, as
   for neutral squirmers after the collision, drift apart by several cells; Fig. 7.)
2. *Most seeds captured*: more than ``min_captured_fraction`` of the seeds with data, and at
   least two (the next test needs a spread).
3. *Stationary*: for the captured seeds, <cos theta> does not drift within the late window: the
   per-seed change from the first half of the window to the second (difference of the two
   half-window means) is zero on average within its uncertainty, i.e. |mean| <= t * standard
   error over seeds, t the two-sided Student-t quantile at ``stationarity_confidence`` for
   seeds - 1 degrees of freedom (a paired t-test: a noise-only point fails it with probability
   1 - confidence). The same for <d_s>.

A stable cooperative state (fixed point) exists if 1-3 hold. Its <cos theta> is the mean over
the captured seeds of their late-window mean, with a percentile bootstrap confidence interval
over those seeds; its swimming speed the same for e.U/U0 averaged over both bodies. Both are
reported whether or not a fixed point exists (NaN without captured seeds), so a table shows how
close a point came.
"""

from __future__ import annotations

import warnings
from dataclasses import asdict, dataclass

import numpy as np
import pandas as pd
import xarray as xr
from scipy import stats

from analysis.sweep import BOOLEAN_PARAMETERS, GRID_PARAMETERS


@dataclass(frozen=True)
class Criterion:
    late_fraction: float = 0.34
    capture_distance_over_bx: float = 0.5
    min_captured_fraction: float = 0.5
    stationarity_confidence: float = 0.99
    bootstrap_resamples: int = 2000
    confidence: float = 0.95
    bootstrap_seed: int = 20160707

    def __post_init__(self):
        checks = {
            "late_fraction": 0.0 < self.late_fraction <= 1.0,
            "capture_distance_over_bx": self.capture_distance_over_bx > 0.0,
            "min_captured_fraction": 0.0 <= self.min_captured_fraction <= 1.0,
            "stationarity_confidence": 0.0 < self.stationarity_confidence < 1.0,
            "bootstrap_resamples": self.bootstrap_resamples >= 100,
            "confidence": 0.0 < self.confidence < 1.0,
        }
        for name, ok in checks.items():
            if not ok:
                raise ValueError(f"fixed-point criterion: {name} = {getattr(self, name)!r} is out of range")


@dataclass(frozen=True)
class FixedPoint:
    """The verdict on one grid point (means over the captured seeds, late window)."""

    seeds: int
    captured: int
    late_start: float  # tau where the late window starts
    stationary_cos_theta: bool
    stationary_surface_distance: bool
    fixed_point: bool
    cos_theta: float
    cos_theta_low: float
    cos_theta_high: float
    surface_distance: float
    speed: float  # e.U / U0, both bodies
    speed_low: float
    speed_high: float
    cos_theta_all_seeds: float  # late-window mean over every seed, captured or not


def bootstrap_interval(values, resamples: int, confidence: float, rng: np.random.Generator) -> tuple[float, float]:
    """Percentile bootstrap interval of the mean of `values` (resampling seeds)."""
    values = np.asarray(values, dtype=float)
    if values.size == 0:
        return np.nan, np.nan
    if values.size == 1:
        return float(values[0]), float(values[0])
    means = rng.choice(values, size=(resamples, values.size), replace=True).mean(axis=1)
    tail = 100.0 * (1.0 - confidence) / 2.0
    low, high = np.percentile(means, [tail, 100.0 - tail])
    return float(low), float(high)


def no_drift(first, second, confidence: float) -> bool:
    """Paired t-test of the per-seed half-window means: is mean(second - first) zero within
    t_(n-1) standard errors? False with fewer than two seeds (no spread to judge by)."""
    change = np.asarray(second, float) - np.asarray(first, float)
    change = change[np.isfinite(change)]
    if change.size < 2:
        return False
    standard_error = change.std(ddof=1) / np.sqrt(change.size)
    t = stats.t.ppf(0.5 + confidence / 2.0, df=change.size - 1)
    return bool(abs(change.mean()) <= t * standard_error)


def classify(tau, cos_theta, surface_distance, speed, bx: float, criterion: Criterion) -> FixedPoint:
    """Apply the criterion to one grid point: arrays of shape (seed, tau), NaN where a seed has
    no data (a missing run, or beyond the end of a shorter run)."""
    tau = np.asarray(tau, float)
    cos_theta, surface_distance, speed = (np.atleast_2d(np.asarray(a, float)) for a in (cos_theta, surface_distance, speed))
    has_data = np.isfinite(cos_theta).any(axis=1) & np.isfinite(surface_distance).any(axis=1)
    cos_theta, surface_distance, speed = cos_theta[has_data], surface_distance[has_data], speed[has_data]
    seeds = int(has_data.sum())
    nan = float("nan")
    if seeds == 0:
        return FixedPoint(0, 0, nan, False, False, False, nan, nan, nan, nan, nan, nan, nan, nan)

    end = tau[np.isfinite(cos_theta).any(axis=0)].max()
    late_start = end * (1.0 - criterion.late_fraction)
    late = (tau >= late_start - 1e-12) & (tau <= end + 1e-12)
    middle = late_start + (end - late_start) / 2.0
    first, second = late & (tau < middle), late & (tau >= middle)

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN rows stay NaN, on purpose
        d_max = np.nanmax(np.where(late, surface_distance, -np.inf), axis=1)
        captured = d_max < criterion.capture_distance_over_bx * bx
        cos_late = np.nanmean(np.where(late, cos_theta, np.nan), axis=1)
        d_late = np.nanmean(np.where(late, surface_distance, np.nan), axis=1)
        speed_late = np.nanmean(np.where(late, speed, np.nan), axis=1)
        halves = {
            name: (np.nanmean(np.where(first, a, np.nan), axis=1)[captured], np.nanmean(np.where(second, a, np.nan), axis=1)[captured])
            for name, a in (("cos", cos_theta), ("d", surface_distance))
        }

    n_captured = int(captured.sum())
    most = n_captured >= 2 and n_captured > criterion.min_captured_fraction * seeds
    stationary_cos = no_drift(*halves["cos"], criterion.stationarity_confidence)
    stationary_d = no_drift(*halves["d"], criterion.stationarity_confidence)
    rng = np.random.default_rng(criterion.bootstrap_seed)
    cos_c, speed_c = cos_late[captured], speed_late[captured]
    speed_c = speed_c[np.isfinite(speed_c)]
    cos_low, cos_high = bootstrap_interval(cos_c, criterion.bootstrap_resamples, criterion.confidence, rng)
    speed_low, speed_high = bootstrap_interval(speed_c, criterion.bootstrap_resamples, criterion.confidence, rng)
    return FixedPoint(
        seeds=seeds,
        captured=n_captured,
        late_start=float(late_start),
        stationary_cos_theta=stationary_cos,
        stationary_surface_distance=stationary_d,
        fixed_point=bool(most and stationary_cos and stationary_d),
        cos_theta=float(cos_c.mean()) if n_captured else nan,
        cos_theta_low=cos_low,
        cos_theta_high=cos_high,
        surface_distance=float(d_late[captured].mean()) if n_captured else nan,
        speed=float(speed_c.mean()) if speed_c.size else nan,
        speed_low=speed_low,
        speed_high=speed_high,
        cos_theta_all_seeds=float(np.nanmean(cos_late)),
    )


def fixed_point_table(timeseries: xr.Dataset, criterion: Criterion) -> pd.DataFrame:
    """One row per grid point that has runs: its parameters and its FixedPoint."""
    rows = []
    stacked = timeseries[["cos_theta", "surface_distance", "swimming_speed"]].stack(point=list(GRID_PARAMETERS))
    has_runs = stacked["cos_theta"].notnull().any(["seed", "tau"]).values
    tau = timeseries["tau"].values
    for index in np.flatnonzero(has_runs):
        cell = stacked.isel(point=index)
        params = {name: cell[name].item() for name in GRID_PARAMETERS}
        verdict = classify(
            tau,
            cell["cos_theta"].transpose("seed", "tau").values,
            cell["surface_distance"].transpose("seed", "tau").values,
            cell["swimming_speed"].transpose("seed", "tau").values,
            bx=float(params["bx"]),
            criterion=criterion,
        )
        rows.append({**params, **asdict(verdict)})
    table = pd.DataFrame(rows)
    for name in BOOLEAN_PARAMETERS:
        table[name] = table[name].astype(bool)
    table["bz"] = table["aspect"] * table["bx"]
    return table


def table_to_dataset(table: pd.DataFrame, criterion: Criterion) -> xr.Dataset:
    """The fixed-point table with the grid parameters as dimensions (NaN where no run)."""
    values = table.drop(columns=["bz"]).set_index(list(GRID_PARAMETERS))
    for column in values.columns:
        if values[column].dtype == bool:
            values[column] = values[column].astype(np.int8)  # netCDF has no booleans
    dataset = values.to_xarray()
    dataset.attrs = {"title": "two squirmers in a slit: stable cooperative states per grid point"}
    dataset.attrs |= {f"criterion_{k}": v for k, v in asdict(criterion).items()}
    return dataset


def critical_beta(table: pd.DataFrame, select: dict) -> tuple[float, float]:
    """(beta below, beta above) bracketing the critical puller strength among the points that
    match `select`: beta above is the smallest beta from which every larger beta has a fixed
    point, beta below the next smaller beta sampled (NaN if none). (NaN, NaN) if the largest
    beta has no fixed point."""
    rows = matching_rows(table, select).sort_values("beta")
    betas, has = rows["beta"].to_numpy(float), rows["fixed_point"].to_numpy(bool)
    if betas.size == 0 or not has[-1]:
        return float("nan"), float("nan")
    first = betas.size - 1
    while first > 0 and has[first - 1]:
        first -= 1
    return (float(betas[first - 1]) if first > 0 else float("nan")), float(betas[first])


# --------------------------------------------------------------------------------------------
# The paper's numbers (Theers et al. 2016, Sec. VI; EQUATIONS.md section 10) beside ours

PAPER_COS_THETA = {2.0: 0.77, 3.0: 0.84, 4.0: 0.88}  # fixed point at beta = 4, by bz/bx
PAPER_CRITICAL_BETA = {2.0: 3.7, 3.0: 3.6, 4.0: 3.4}  # by bz/bx
PAPER_SPEED = 0.8  # cooperative swimming speed / U0, pullers at the base point


@dataclass(frozen=True)
class Comparison:
    quantity: str
    paper: str
    reproduced: str  # "not in this sweep" where the sweep lacks the point
    agrees: str  # "yes", "no" or "" (not decidable)


def matching_rows(table: pd.DataFrame, point: dict) -> pd.DataFrame:
    """The rows of a fixed-point table whose parameters equal those given (floats to rounding)."""
    mask = np.ones(len(table), dtype=bool)
    for name, value in point.items():
        column = table[name].to_numpy()
        mask &= np.isclose(column, value) if column.dtype.kind == "f" else (column == value)
    return table[mask]


def _exists_text(rows: pd.DataFrame) -> str:
    return ", ".join(
        f"{'fixed point' if r.fixed_point else 'none'} ({r.captured}/{r.seeds} seeds captured)" for r in rows.itertuples()
    )


def paper_comparison(table: pd.DataFrame, base: dict) -> list[Comparison]:
    """The paper's results of Sec. VI against the fixed-point table of a sweep, each at the
    sweep's base point with one parameter changed (as in the paper)."""
    from analysis.sweep import canonical_point

    base = canonical_point(base)
    out = []
    missing = "not in this sweep"

    def at(**changes):
        return matching_rows(table, {**base, **changes})

    for aspect, paper in PAPER_COS_THETA.items():
        rows = at(beta=4.0, aspect=aspect)
        if rows.empty:
            out.append(Comparison(f"fixed-point <cos theta>, beta = 4, bz/bx = {aspect:g}", f"{paper}", missing, ""))
            continue
        r = rows.iloc[0]
        if r["fixed_point"]:
            text = f"{r['cos_theta']:.3f} [{r['cos_theta_low']:.3f}, {r['cos_theta_high']:.3f}] ({r['captured']}/{r['seeds']} seeds)"
            agrees = "yes" if r["cos_theta_low"] <= paper <= r["cos_theta_high"] else "no"
        else:
            text = f"no fixed point ({r['captured']}/{r['seeds']} seeds captured; late <cos theta> {r['cos_theta_all_seeds']:.3f})"
            agrees = "no"
        out.append(Comparison(f"fixed-point <cos theta>, beta = 4, bz/bx = {aspect:g}", f"{paper}", text, agrees))

    for aspect, paper in PAPER_CRITICAL_BETA.items():
        select = {k: v for k, v in base.items() if k != "beta"} | {"aspect": aspect}
        rows = matching_rows(table, select)
        quantity = f"critical beta, bz/bx = {aspect:g}"
        if rows["beta"].nunique() < 2:
            out.append(Comparison(quantity, f"{paper}", missing if rows.empty else "one beta only", ""))
            continue
        below, above = critical_beta(table, select)
        if np.isnan(above):
            text, agrees = f"no fixed point up to beta = {rows['beta'].max():g}", "no"
        elif np.isnan(below):
            text, agrees = f"<= {above:g} (fixed point at every beta sampled)", "yes" if paper >= above else "no"
        else:
            text, agrees = f"in ({below:g}, {above:g}]", "yes" if below < paper <= above else "no"
        out.append(Comparison(quantity, f"{paper}", text, agrees))

    rows = at(beta=4.0)
    quantity = "cooperative speed / U0, pullers (beta = 4)"
    if rows.empty:
        out.append(Comparison(quantity, f"{PAPER_SPEED}", missing, ""))
    else:
        r = rows.iloc[0]
        text = f"{r['speed']:.3f} [{r['speed_low']:.3f}, {r['speed_high']:.3f}]" + ("" if r["fixed_point"] else " (no fixed point)")
        agrees = "yes" if r["fixed_point"] and abs(r["speed"] - PAPER_SPEED) <= 0.1 else ("no" if r["fixed_point"] else "")
        out.append(Comparison(quantity, f"{PAPER_SPEED}", text, agrees))

    for quantity, expected, rows in (
        ("pullers (beta = 4) at the base point", "fixed point", at(beta=4.0)),
        ("neutral squirmers (beta = 0)", "none (diverge after aligning)", at(beta=0.0)),
        ("pushers (beta = -4)", "none (parallel until tU0/sigma ~ 3, then diverge)", at(beta=-4.0)),
        ("periodic y, wall potential kept, beta = 4", "none", at(beta=4.0, walls="none", wall_potential=True)),
        ("spheres (bz = bx), beta = 4", "none", at(beta=4.0, aspect=1.0)),
    ):
        if rows.empty:
            out.append(Comparison(quantity, expected, missing, ""))
            continue
        has = bool(rows.iloc[0]["fixed_point"])
        agrees = "yes" if has == expected.startswith("fixed point") else "no"
        out.append(Comparison(quantity, expected, _exists_text(rows), agrees))

    wide = table[(table["Ly"] >= 2.0 * table["bz"] - 1e-9) & np.isclose(table["beta"], 4.0)]
    quantity = "Ly >= 2 bz, beta = 4"
    if wide.empty:
        out.append(Comparison(quantity, "none", missing, ""))
    else:
        text = "; ".join(f"bz/bx = {r.aspect:g}, Ly = {r.Ly}: {'fixed point' if r.fixed_point else 'none'}" for r in wide.itertuples())
        out.append(Comparison(quantity, "none", text, "yes" if not wide["fixed_point"].any() else "no"))

    angles = matching_rows(table, {k: v for k, v in base.items() if k != "theta0_over_pi"})
    quantity = "initial angles theta0 in (0, pi/2), beta = 4"
    if angles["theta0_over_pi"].nunique() < 2:
        out.append(Comparison(quantity, "fixed point for all but theta0 = pi/8", "one theta0 only", ""))
    else:
        without = [f"{a * 16:g}pi/16" for a, f in zip(angles["theta0_over_pi"], angles["fixed_point"]) if not f]
        text = "fixed point for all" if not without else "no fixed point for " + ", ".join(without)
        agrees = "yes" if without in ([], ["2pi/16"]) else "no"
        out.append(Comparison(quantity, "fixed point for all but theta0 = pi/8", text, agrees))
    return out
