"""Fixed points: does a grid point reach a stable cooperative state, and which one?

The criterion (docs/pipeline.md), applied to the per-seed series of the aggregate on the common
axis tau = t U0/sigma. The *late window* is the last ``late_fraction`` of the time the point
was simulated. Every verdict is "yes", "no" or "undecided": a "yes" or a "no" needs evidence
at ``confidence``, and lack of data gives "undecided", never a "yes".

1. A seed is *captured* if its surface distance d_s stays below ``capture_distance_over_bx * bx``
   throughout the late window: the two swimmers are still in contact. (Diverging pairs, as
   for neutral squirmers after the collision, drift apart by several cells; Fig. 7.)
2. *Capture*: the fraction of captured seeds, with its Wilson interval at ``confidence``:
   "yes" if the interval lies above ``min_captured_fraction``, "no" if below, else undecided.
3. *Stationary*: for the captured seeds, the per-seed drift of <cos theta> (mean over the
   second half of the late window minus the mean over the first) is zero within
   ``drift_margin_cos_theta``, shown by an equivalence test (TOST at 1 - confidence: the
   t-interval of the mean drift at 1 - 2 (1 - confidence) lies inside the margin): "yes";
   "no" if that interval lies wholly outside the margin; else undecided. The same for <d_s>
   with ``drift_margin_over_bx * bx``.

A point is a fixed point ("yes") if 2 and 3 are "yes"; "no" if any is "no"; otherwise, and
whenever fewer than ``min_seeds`` seeds have data, "undecided". Its <cos theta> is the mean
over the captured seeds of their late-window mean, with a Student-t interval over those seeds
(clipped to [-1, 1]; a t-interval rather than a bootstrap, which has too few distinct
resamples at a handful of seeds); its swimming speed the same for e.U/U0 averaged over both
bodies. Both are reported whatever the verdict (NaN without two captured seeds for the
intervals), so a table shows how close a point came.

What each seed did (`seed_table`, one row per run) reads a verdict back to its runs: captured or
not, the late window's largest d_s, <cos theta> and speed, and over the whole run its contacts,
partings and longest contact (a locked pair has one contact and no parting; a pair that
collides, parts and meets again has several).
"""

from __future__ import annotations

import warnings
from dataclasses import asdict, dataclass
from fractions import Fraction

import numpy as np
import pandas as pd
import xarray as xr
from scipy import stats

from analysis.critical_beta import CriticalBeta, fit_critical_beta
from analysis.sweep import BOOLEAN_PARAMETERS, GRID_PARAMETERS

YES, NO, UNDECIDED = "yes", "no", "undecided"


@dataclass(frozen=True)
class Criterion:
    late_fraction: float = 0.34
    capture_distance_over_bx: float = 0.5
    min_captured_fraction: float = 0.5
    min_seeds: int = 5
    drift_margin_cos_theta: float = 0.05
    drift_margin_over_bx: float = 0.1
    confidence: float = 0.95

    def __post_init__(self):
        checks = {
            "late_fraction": 0.0 < self.late_fraction <= 1.0,
            "capture_distance_over_bx": self.capture_distance_over_bx > 0.0,
            "min_captured_fraction": 0.0 <= self.min_captured_fraction < 1.0,
            "min_seeds": isinstance(self.min_seeds, int) and self.min_seeds >= 2,
            "drift_margin_cos_theta": self.drift_margin_cos_theta > 0.0,
            "drift_margin_over_bx": self.drift_margin_over_bx > 0.0,
            "confidence": 0.5 < self.confidence < 1.0,
        }
        for name, ok in checks.items():
            if not ok:
                raise ValueError(f"fixed-point criterion: {name} = {getattr(self, name)!r} is out of range")


@dataclass(frozen=True)
class FixedPoint:
    """The verdict on one grid point (means over the captured seeds, late window)."""

    seeds: int
    captured: int
    captured_fraction_low: float  # Wilson interval of the captured fraction
    captured_fraction_high: float
    late_start: float  # tau where the late window starts
    capture: str  # "yes", "no", "undecided"
    stationary_cos_theta: str
    stationary_surface_distance: str
    verdict: str  # the fixed point: "yes", "no", "undecided"
    fixed_point: bool  # verdict == "yes"
    cos_theta_drift: float  # mean over captured seeds of the late window's second half minus its first
    surface_distance_drift: float
    cos_theta: float
    cos_theta_low: float
    cos_theta_high: float
    surface_distance: float
    speed: float  # e.U / U0, both bodies
    speed_low: float
    speed_high: float
    cos_theta_all_seeds: float  # late-window mean over every seed, captured or not


def t_interval(values, confidence: float, bounds=(-np.inf, np.inf)) -> tuple[float, float]:
    """Student-t interval of the mean of `values` at `confidence`, clipped to `bounds`;
    (NaN, NaN) with fewer than two finite values (no spread to judge by)."""
    values = np.asarray(values, dtype=float)
    values = values[np.isfinite(values)]
    if values.size < 2:
        return np.nan, np.nan
    half = stats.t.ppf(0.5 + confidence / 2.0, df=values.size - 1) * values.std(ddof=1) / np.sqrt(values.size)
    mean = values.mean()
    return float(max(mean - half, bounds[0])), float(min(mean + half, bounds[1]))


def capture_verdict(captured: int, seeds: int, min_fraction: float, confidence: float) -> tuple[str, float, float]:
    """(verdict, low, high): the captured fraction's Wilson interval against min_fraction."""
    if seeds == 0:
        return UNDECIDED, np.nan, np.nan
    interval = stats.binomtest(captured, seeds).proportion_ci(confidence_level=confidence, method="wilson")
    low, high = float(interval.low), float(interval.high)
    verdict = YES if low > min_fraction else NO if high < min_fraction else UNDECIDED
    return verdict, low, high


def drift_verdict(first, second, margin: float, confidence: float) -> tuple[str, float]:
    """(verdict, mean drift) of the per-seed change second - first: "yes" (stationary) if an
    equivalence test (TOST at 1 - confidence) puts the mean drift inside (-margin, margin),
    "no" if the same interval lies wholly outside it, else "undecided" (also below two seeds)."""
    change = np.asarray(second, float) - np.asarray(first, float)
    change = change[np.isfinite(change)]
    if change.size < 2:
        return UNDECIDED, float(change.mean()) if change.size else np.nan
    # TOST at level alpha: both one-sided tests reject <=> the (1 - 2 alpha) interval is inside
    low, high = t_interval(change, 1.0 - 2.0 * (1.0 - confidence))
    mean = float(change.mean())
    if -margin < low and high < margin:
        return YES, mean
    if low >= margin or high <= -margin:
        return NO, mean
    return UNDECIDED, mean


def combined_verdict(*verdicts: str) -> str:
    if NO in verdicts:
        return NO
    return YES if all(v == YES for v in verdicts) else UNDECIDED


def late_window(tau, series, late_fraction: float):
    """(mask over tau, start, end) of the late window: the last `late_fraction` of the time
    that `series` (seed, tau; NaN where no data) covers."""
    end = tau[np.isfinite(series).any(axis=0)].max()
    start = end * (1.0 - late_fraction)
    return (tau >= start - 1e-12) & (tau <= end + 1e-12), start, end


def late_max(series, late):
    """Per seed, the largest value of `series` (seed, tau) in the late window `late` (NaN for
    a seed without data there). A seed is captured if its surface distance's late_max is
    below the capture distance: a seed without late data is not."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # a seed without data stays NaN
        return np.nanmax(np.where(late, series, np.nan), axis=1)


def captured_seeds(surface_distance, late, bx: float, criterion: Criterion):
    """Per seed, whether it is captured: its d_s (seed, tau) stays below the capture distance
    throughout the late window `late` (a seed without late data is not)."""
    return late_max(surface_distance, late) < criterion.capture_distance_over_bx * bx


def seeds_with_data(cos_theta, surface_distance, speed):
    """(mask over seeds, the three arrays of those seeds): the seeds of a grid point that have
    data, from arrays of shape (seed, tau) with NaN where a seed has none (a missing run)."""
    cos_theta, surface_distance, speed = (np.atleast_2d(np.asarray(a, float)) for a in (cos_theta, surface_distance, speed))
    has_data = np.isfinite(cos_theta).any(axis=1) & np.isfinite(surface_distance).any(axis=1)
    return has_data, cos_theta[has_data], surface_distance[has_data], speed[has_data]


def window_means(series, window):
    """Per seed, the mean of `series` (seed, tau) over the mask `window` of tau (the late
    window, or a half of it); NaN for a seed without data there."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN rows stay NaN, on purpose
        return np.nanmean(np.where(window, series, np.nan), axis=1)


def classify(tau, cos_theta, surface_distance, speed, bx: float, criterion: Criterion) -> FixedPoint:
    """Apply the criterion to one grid point: arrays of shape (seed, tau), NaN where a seed has
    no data (a missing run, or beyond the end of a shorter run)."""
    tau = np.asarray(tau, float)
    has_data, cos_theta, surface_distance, speed = seeds_with_data(cos_theta, surface_distance, speed)
    seeds = int(has_data.sum())
    nan = float("nan")
    if seeds == 0:
        return FixedPoint(0, 0, nan, nan, nan, UNDECIDED, UNDECIDED, UNDECIDED, UNDECIDED, False,
                          nan, nan, nan, nan, nan, nan, nan, nan, nan, nan)

    late, late_start, end = late_window(tau, cos_theta, criterion.late_fraction)
    middle = late_start + (end - late_start) / 2.0
    first, second = late & (tau < middle), late & (tau >= middle)

    captured = captured_seeds(surface_distance, late, bx, criterion)
    cos_late, d_late, speed_late = (window_means(a, late) for a in (cos_theta, surface_distance, speed))
    halves = {name: (window_means(a, first)[captured], window_means(a, second)[captured])
              for name, a in (("cos", cos_theta), ("d", surface_distance))}

    n_captured = int(captured.sum())
    capture, capture_low, capture_high = capture_verdict(n_captured, seeds, criterion.min_captured_fraction,
                                                         criterion.confidence)
    stationary_cos, drift_cos = drift_verdict(*halves["cos"], criterion.drift_margin_cos_theta, criterion.confidence)
    stationary_d, drift_d = drift_verdict(*halves["d"], criterion.drift_margin_over_bx * bx, criterion.confidence)
    verdict = combined_verdict(capture, stationary_cos, stationary_d)
    if seeds < criterion.min_seeds:
        verdict = UNDECIDED
    cos_c, speed_c = cos_late[captured], speed_late[captured]
    speed_c = speed_c[np.isfinite(speed_c)]
    cos_low, cos_high = t_interval(cos_c, criterion.confidence, bounds=(-1.0, 1.0))
    speed_low, speed_high = t_interval(speed_c, criterion.confidence)
    return FixedPoint(
        seeds=seeds,
        captured=n_captured,
        captured_fraction_low=capture_low,
        captured_fraction_high=capture_high,
        late_start=float(late_start),
        capture=capture,
        stationary_cos_theta=stationary_cos,
        stationary_surface_distance=stationary_d,
        verdict=verdict,
        fixed_point=verdict == YES,
        cos_theta_drift=drift_cos,
        surface_distance_drift=drift_d,
        cos_theta=float(cos_c.mean()) if n_captured else nan,
        cos_theta_low=cos_low,
        cos_theta_high=cos_high,
        surface_distance=float(d_late[captured].mean()) if n_captured else nan,
        speed=float(speed_c.mean()) if speed_c.size else nan,
        speed_low=speed_low,
        speed_high=speed_high,
        cos_theta_all_seeds=float(np.nanmean(cos_late)),
    )


# --------------------------------------------------------------------------------------------
# Every seed: what each pair did, so that a verdict can be read back to its runs

PARTING_FACTOR = 2.0  # a contact ends when d_s exceeds twice the capture distance: with this
# hysteresis, thermal noise of d_s around the capture distance is not counted as partings


@dataclass(frozen=True)
class SeedHistory:
    """One seed of a grid point: the late window as the criterion sees it, and its contacts
    (d_s below the capture distance) over the whole run."""

    captured: bool
    late_max_surface_distance_over_bx: float
    cos_theta: float  # late-window mean
    speed: float  # late-window mean of e.U/U0, both bodies
    contacts: int  # episodes of d_s < capture distance
    partings: int  # contacts that ended with d_s > PARTING_FACTOR x the capture distance
    first_contact: float  # tau where the first contact began (NaN: none)
    longest_contact: float  # in units of tau, to its parting or the end of the run (0: none)


def contact_episodes(tau, surface_distance, capture: float, parting: float) -> list[tuple[float, float, bool]]:
    """(start, end, parted) of each contact of one seed: from d_s falling below `capture` to d_s
    rising above `parting` (parted) or to the seed's last sample (not parted). NaN is skipped."""
    episodes, start, last = [], None, None
    for t, d in zip(np.asarray(tau, float), np.asarray(surface_distance, float)):
        if not np.isfinite(d):
            continue
        if start is None and d < capture:
            start = t
        elif start is not None and d > parting:
            episodes.append((float(start), float(t), True))
            start = None
        last = t
    if start is not None:
        episodes.append((float(start), float(last), False))
    return episodes


def seed_histories(tau, cos_theta, surface_distance, speed, bx: float, criterion: Criterion) -> dict[int, SeedHistory]:
    """{seed index: SeedHistory} of one grid point, for the seeds with data (arrays as in
    `classify`, whose late window and capture they share)."""
    tau = np.asarray(tau, float)
    has_data, cos_theta, surface_distance, speed = seeds_with_data(cos_theta, surface_distance, speed)
    if not has_data.any():
        return {}
    late, _, _ = late_window(tau, cos_theta, criterion.late_fraction)
    capture = criterion.capture_distance_over_bx * bx
    captured = captured_seeds(surface_distance, late, bx, criterion)
    largest = late_max(surface_distance, late)
    cos_late, speed_late = window_means(cos_theta, late), window_means(speed, late)
    out = {}
    for row, seed in enumerate(np.flatnonzero(has_data)):
        episodes = contact_episodes(tau, surface_distance[row], capture, PARTING_FACTOR * capture)
        out[int(seed)] = SeedHistory(
            captured=bool(captured[row]),
            late_max_surface_distance_over_bx=float(largest[row] / bx),
            cos_theta=float(cos_late[row]),
            speed=float(speed_late[row]),
            contacts=len(episodes),
            partings=sum(parted for _, _, parted in episodes),
            first_contact=episodes[0][0] if episodes else float("nan"),
            longest_contact=max((end - start for start, end, _ in episodes), default=0.0),
        )
    return out


# --------------------------------------------------------------------------------------------
# Tables over the sweep


def _grid_points(timeseries: xr.Dataset):
    """(parameters, tau, cos theta, d_s, speed) of every grid point that has runs; the arrays of
    shape (seed, tau), seed as the aggregate's `seed` coordinate orders them."""
    stacked = timeseries[["cos_theta", "surface_distance", "swimming_speed"]].stack(point=list(GRID_PARAMETERS))
    has_runs = stacked["cos_theta"].notnull().any(["seed", "tau"]).values
    tau = timeseries["tau"].values
    for index in np.flatnonzero(has_runs):
        cell = stacked.isel(point=index)
        params = {name: cell[name].item() for name in GRID_PARAMETERS}
        yield params, tau, *(cell[name].transpose("seed", "tau").values
                             for name in ("cos_theta", "surface_distance", "swimming_speed"))


def _typed(table: pd.DataFrame) -> pd.DataFrame:
    """The boolean grid parameters as booleans, and bz beside the aspect ratio and bx."""
    for name in BOOLEAN_PARAMETERS:
        table[name] = table[name].astype(bool)
    table["bz"] = table["aspect"] * table["bx"]
    return table


def fixed_point_table(timeseries: xr.Dataset, criterion: Criterion) -> pd.DataFrame:
    """One row per grid point that has runs: its parameters and its FixedPoint."""
    rows = [{**params, **asdict(classify(tau, cos, d, speed, bx=float(params["bx"]), criterion=criterion))}
            for params, tau, cos, d, speed in _grid_points(timeseries)]
    return _typed(pd.DataFrame(rows))


def seed_table(timeseries: xr.Dataset, criterion: Criterion) -> pd.DataFrame:
    """One row per run (grid point and seed index, `seed`): its parameters and its SeedHistory."""
    seeds = timeseries["seed"].values
    rows = [{**params, "seed": int(seeds[index]), **asdict(history)}
            for params, tau, cos, d, speed in _grid_points(timeseries)
            for index, history in seed_histories(tau, cos, d, speed, float(params["bx"]), criterion).items()]
    return _typed(pd.DataFrame(rows))


VERDICT_CODES = {UNDECIDED: -1, NO: 0, YES: 1}
VERDICT_COLUMNS = ("capture", "stationary_cos_theta", "stationary_surface_distance", "verdict")


def table_to_dataset(table: pd.DataFrame, criterion: Criterion) -> xr.Dataset:
    """The fixed-point table with the grid parameters as dimensions (NaN where no run); the
    verdicts as CF flags (-1 undecided, 0 no, 1 yes)."""
    values = table.drop(columns=["bz"]).set_index(list(GRID_PARAMETERS))
    for column in values.columns:
        if values[column].dtype == bool:
            values[column] = values[column].astype(np.int8)  # netCDF has no booleans
        elif column in VERDICT_COLUMNS:
            values[column] = values[column].map(VERDICT_CODES).astype(np.int8)
    dataset = values.to_xarray()
    for column in VERDICT_COLUMNS:
        dataset[column].attrs = {"flag_values": np.array(list(VERDICT_CODES.values()), dtype=np.int8),
                                 "flag_meanings": " ".join(VERDICT_CODES)}
    dataset.attrs = {"title": "two squirmers in a slit: stable cooperative states per grid point"}
    dataset.attrs |= {f"criterion_{k}": v for k, v in asdict(criterion).items()}
    return dataset


def critical_beta(table: pd.DataFrame, select: dict, criterion: Criterion = Criterion()) -> CriticalBeta:
    """beta_c with its interval (analysis.critical_beta) from the points that match `select`
    and have beta >= 0 (the pullers' scan, with the neutral squirmers as its lower end:
    pushers part late, after the collision, which is another transition), at the capture
    fraction min_captured_fraction."""
    rows = matching_rows(table, select)
    rows = rows[rows["beta"] >= 0.0]
    return fit_critical_beta(rows["beta"], rows["captured"], rows["seeds"], level=criterion.min_captured_fraction,
                             confidence=criterion.confidence)


def critical_betas(table: pd.DataFrame, base: dict, by: str, criterion: Criterion = Criterion()) -> dict:
    """{value of `by` (e.g. "aspect", "Ly"): CriticalBeta} at the base point, the scan in beta
    per value; values with fewer than two beta >= 0 have none."""
    select = {k: v for k, v in base.items() if k not in ("beta", by)}
    rows = matching_rows(table, select)
    out = {}
    for value in np.unique(rows[by]):
        fit = critical_beta(rows, {by: value}, criterion)
        if np.isfinite(fit.estimate):
            out[float(value)] = fit
    return out


def critical_beta_scans(table: pd.DataFrame, base: dict, criterion: Criterion = Criterion()) -> list[tuple]:
    """(scan name, value, CriticalBeta, the paper's value or "") of every beta scan at the base
    point: one per aspect ratio and one per slit width that has two or more beta >= 0."""
    return [(name, value, fit, PAPER_CRITICAL_BETA.get(value, "") if by == "aspect" else "")
            for by, name in (("aspect", "bz/bx"), ("Ly", "Ly"))
            for value, fit in critical_betas(table, base, by, criterion).items()]


def grid_point_markdown(table: pd.DataFrame) -> list[str]:
    """The fixed-point table as markdown lines: the parameters that vary (beta if none), the
    seeds, captures, verdict, <cos theta> with its interval, <d_s> and the speed."""
    varied = [name for name in GRID_PARAMETERS if table[name].nunique() > 1] or ["beta"]
    columns = [*varied, "seeds", "captured", "verdict", "cos_theta", "cos_theta_low", "cos_theta_high",
               "surface_distance", "speed"]
    lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    for row in table[columns].sort_values(varied).itertuples(index=False):
        lines.append("| " + " | ".join(f"{v:.3f}" if isinstance(v, float) else str(v) for v in row) + " |")
    return lines


def seed_markdown(seeds: pd.DataFrame) -> list[str]:
    """The per-seed table (`seed_table`) as markdown lines: the parameters that vary, the seed,
    whether it was captured, the late window's largest d_s / bx, <cos theta> and speed, and
    its contacts, partings and longest contact (in sigma/U0)."""
    varied = [name for name in GRID_PARAMETERS if seeds[name].nunique() > 1]
    columns = [*varied, "seed", "captured", "late_max_surface_distance_over_bx", "cos_theta", "speed",
               "contacts", "partings", "first_contact", "longest_contact"]
    header = [*varied, "seed", "captured", "late max d_s / bx", "late <cos theta>", "late speed / U0",
              "contacts", "partings", "first contact at", "longest contact"]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(columns)]
    shown = seeds[columns].sort_values([*varied, "seed"])
    shown["captured"] = shown["captured"].map({True: "yes", False: "no"})
    for row in shown.itertuples(index=False):
        cells = [f"{v:g}" if isinstance(v, float) else str(v) for v in row[:len(varied)]]  # parameters as given
        cells += [f"{v:.2f}" if isinstance(v, float) else str(v) for v in row[len(varied):]]
        lines.append("| " + " | ".join(cells) + " |")
    return lines


# --------------------------------------------------------------------------------------------
# The paper's numbers (Theers et al. 2016, Sec. VI and Figs. 7-9) beside ours

PAPER_COS_THETA = {2.0: 0.77, 3.0: 0.84, 4.0: 0.88}  # fixed point at beta = 4, by bz/bx
PAPER_REPELLING_THETA0_OVER_PI = 0.125  # Sec. VI: pullers from theta0 = pi/8, nearly parallel, repel
PAPER_CRITICAL_BETA = {2.0: 3.7, 3.0: 3.6, 4.0: 3.4}  # by bz/bx
PAPER_SPEED = 0.8  # cooperative swimming speed / U0 of the pullers at <cos theta> ~ 0.77 (Sec. VI)
PAPER_SPEED_ASPECT = 2.0  # ... which is the paper's base point: bz/bx = 2
PAPER_NO_FIXED_POINT_LY_OVER_BZ = 2.0  # "For Ly/bz = 2 and higher, the fixed point disappears"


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


VERDICT_TEXT = {YES: "fixed point", NO: "none", UNDECIDED: "undecided"}


def angle_text(theta0_over_pi: float) -> str:
    """An angle in units of pi as a fraction of pi, "3pi/8"; a decimal where none with a
    denominator up to 64 is within 1e-9."""
    fraction = Fraction(float(theta0_over_pi)).limit_denominator(64)
    if abs(float(fraction) - theta0_over_pi) > 1e-9:
        return f"{theta0_over_pi:g}pi"
    top = "" if fraction.numerator == 1 else f"{fraction.numerator}"
    return f"{top}pi" if fraction.denominator == 1 else f"{top}pi/{fraction.denominator}"


def _exists_text(rows: pd.DataFrame) -> str:
    return ", ".join(f"{VERDICT_TEXT[r.verdict]} ({r.captured}/{r.seeds} seeds captured)" for r in rows.itertuples())


def _existence_agrees(verdict: str, expected_fixed_point: bool) -> str:
    """'yes' / 'no' where the verdict is decided, '' where it is undecided."""
    if verdict == UNDECIDED:
        return ""
    return "yes" if (verdict == YES) == expected_fixed_point else "no"


def paper_comparison(table: pd.DataFrame, base: dict, criterion: Criterion = Criterion()) -> list[Comparison]:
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
        if r["verdict"] == YES:
            text = f"{r['cos_theta']:.3f} [{r['cos_theta_low']:.3f}, {r['cos_theta_high']:.3f}] ({r['captured']}/{r['seeds']} seeds)"
            agrees = "yes" if r["cos_theta_low"] <= paper <= r["cos_theta_high"] else "no"
        else:
            what = "no fixed point" if r["verdict"] == NO else "undecided"
            text = f"{what} ({r['captured']}/{r['seeds']} seeds captured; late <cos theta> {r['cos_theta_all_seeds']:.3f})"
            agrees = "no" if r["verdict"] == NO else ""
        out.append(Comparison(f"fixed-point <cos theta>, beta = 4, bz/bx = {aspect:g}", f"{paper}", text, agrees))

    for aspect, paper in PAPER_CRITICAL_BETA.items():
        select = {k: v for k, v in base.items() if k != "beta"} | {"aspect": aspect}
        rows = matching_rows(table, select)
        quantity = f"critical beta, bz/bx = {aspect:g}"
        if rows[rows["beta"] >= 0]["beta"].nunique() < 2:
            out.append(Comparison(quantity, f"{paper}", missing if rows.empty else "fewer than two beta >= 0", ""))
            continue
        fit = critical_beta(table, select, criterion)
        agrees = ("yes" if fit.contains(paper) else "no") if np.isfinite(fit.low) and np.isfinite(fit.high) else ""
        out.append(Comparison(quantity, f"{paper}", fit.text(), agrees))

    rows = at(beta=4.0, aspect=PAPER_SPEED_ASPECT)  # the paper gives it at bz/bx = 2 only
    quantity = "cooperative speed / U0, pullers (beta = 4)"
    if rows.empty:
        out.append(Comparison(quantity, f"{PAPER_SPEED}", f"{missing} (the paper's is at bz/bx = {PAPER_SPEED_ASPECT:g})", ""))
    else:
        r = rows.iloc[0]
        found = r["verdict"] == YES
        text = f"{r['speed']:.3f} [{r['speed_low']:.3f}, {r['speed_high']:.3f}]" + (
            "" if found else f" ({VERDICT_TEXT[r['verdict']]})")
        agrees = ("yes" if abs(r["speed"] - PAPER_SPEED) <= 0.1 else "no") if found else ""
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
        agrees = _existence_agrees(rows.iloc[0]["verdict"], expected.startswith("fixed point"))
        out.append(Comparison(quantity, expected, _exists_text(rows), agrees))

    # The paper's slit-width study: spheroids of the base point in slits of Ly >= 2 bz. A sphere
    # (bz = 3) in the slit of 7 has Ly >= 2 bz too, but it is the spheres' control, a row above.
    around = matching_rows(table, {k: v for k, v in {**base, "beta": 4.0}.items() if k not in ("aspect", "Ly")})
    wide = around[(around["Ly"] >= 2.0 * around["bz"] - 1e-9) & (around["aspect"] > 1.0)]
    quantity = "Ly >= 2 bz, beta = 4"
    if wide.empty:
        out.append(Comparison(quantity, "none", missing, ""))
    else:
        text = "; ".join(f"bz/bx = {r.aspect:g}, Ly = {r.Ly}: {VERDICT_TEXT[r.verdict]}" for r in wide.itertuples())
        verdicts = set(wide["verdict"])
        agrees = "no" if YES in verdicts else ("yes" if verdicts == {NO} else "")
        out.append(Comparison(quantity, "none", text, agrees))

    angles = matching_rows(table, {k: v for k, v in base.items() if k != "theta0_over_pi"})
    angles = angles.sort_values("theta0_over_pi")
    quantity = "initial angles theta0 in (0, pi/2), beta = 4"
    paper = "fixed point for all but theta0 = pi/8"
    if angles["theta0_over_pi"].nunique() < 2:
        out.append(Comparison(quantity, paper, "one theta0 only", ""))
    else:
        text = "; ".join(f"{angle_text(r.theta0_over_pi)}: {VERDICT_TEXT[r.verdict]} ({r.captured}/{r.seeds})"
                         for r in angles.itertuples())
        if UNDECIDED in set(angles["verdict"]):
            agrees = ""
        else:  # the paper's verdict at each angle the sweep has: none at pi/8, a fixed point elsewhere
            repels = np.isclose(angles["theta0_over_pi"], PAPER_REPELLING_THETA0_OVER_PI)
            agrees = "yes" if ((angles["verdict"] == NO) == repels).all() else "no"
        out.append(Comparison(quantity, paper, text, agrees))
    return out
