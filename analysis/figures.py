"""Figures of the two-squirmer study (matplotlib, one style: analysis/style.mplstyle).

- ``figure_7``: <d_s> and <cos theta> against tU0/sigma for pushers, neutral squirmers and
  pullers at the base point, the seed spread (+- one standard deviation) shaded.
- ``figure_9``: <d_s> and <cos theta> of pullers for several initial angles theta0.
- ``phase_diagram``: the fixed-point <cos theta> over (beta, bz/bx) or (beta, Ly/bz), a cross
  where no fixed point exists.
- ``comparison``: walls against periodic y, or spheres against spheroids: the time series of
  the base point and of its variant side by side.
- ``capture_sensitivity``: every seed's late-window surface distance against beta, and the
  critical beta against the capture distance (analysis.capture_sensitivity).
- ``box_size``: the fixed-point <cos theta> and cooperative speed against the box side Lx/bz
  (the finite-size effect of the periodic images; config/box_size.yaml scans it).
- ``body_frame_flow``: the phi-averaged flow field around a squirmer in its frame, theory
  beside measurement (the paper's Fig. 6; studies/validate_bodies.py figure6).
- ``orientation_correlation``: <e(t).e(0)> of passive spheroids with its exponential fit and
  the theory exp(-2 D_R t) (the paper's Fig. 4; studies/validate_bodies.py figure4).
- ``swim_speed_against_eccentricity``: <e.U>/B1 of squirmers against e beside Eq. 29 (the
  paper's Fig. 5; studies/validate_bodies.py figure5).

The sweep's figures (all but the last three, which draw single-body validation runs) take the
aggregate dataset (analysis.aggregate) and/or the fixed-point table (analysis.fixed_points)
and the base point of the sweep; each draws what the sweep holds and says so in the panel
when a parameter was not varied (the reduced default sweep varies beta and bz/bx only). ``save``
writes PNG and PDF.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker as mticker  # noqa: E402
import matplotlib.transforms as mtransforms  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import xarray as xr  # noqa: E402

from analysis.fixed_points import PAPER_CRITICAL_BETA, PAPER_NO_FIXED_POINT_LY_OVER_BZ, Criterion, angle_text, critical_betas, matching_rows  # noqa: E402
from analysis.sweep import GRID_PARAMETERS, canonical_point  # noqa: E402

STYLE = Path(__file__).with_name("style.mplstyle")
TAU_LABEL = r"$tU_0/\sigma$"
COS_LABEL = r"$\langle\cos\theta\rangle$"
DS_LABEL = r"$\langle d_s\rangle / a$"
# The paper's line styles for Fig. 7: pullers solid blue, neutral dashed black, pushers dotted red.
PAPER_STYLES = {4.0: ("tab:blue", "-"), 0.0: ("black", "--"), -4.0: ("tab:red", ":")}


def use_style():
    plt.style.use(STYLE)


def save(figure, stem) -> list[Path]:
    """Write stem.png and stem.pdf; return both paths."""
    stem = Path(stem)
    stem.parent.mkdir(parents=True, exist_ok=True)
    paths = [stem.parent / f"{stem.name}.png", stem.parent / f"{stem.name}.pdf"]  # dots in stems kept
    for path in paths:
        figure.savefig(path)
    plt.close(figure)
    return paths


# --------------------------------------------------------------------------------------------
# Selections around the base point


def around_base(timeseries: xr.Dataset, base: dict, free: tuple[str, ...]) -> xr.Dataset | None:
    """The aggregate at the base point with the `free` parameters left to vary; None if the
    base point is not in the sweep. Free values without any run are dropped."""
    base = canonical_point(base)
    fixed = {name: base[name] for name in GRID_PARAMETERS if name not in free}
    for name, value in fixed.items():
        if value not in timeseries[name].values:
            return None
    selected = timeseries.sel(fixed)
    for name in free:
        others = [d for d in selected["cos_theta_count"].dims if d != name]
        keep = (selected["cos_theta_count"] > 0).any(others)
        selected = selected.isel({name: np.flatnonzero(keep.values)})
    return selected if all(selected.sizes[name] > 0 for name in free) else None


def rows_around_base(table: pd.DataFrame, base: dict, free: tuple[str, ...]) -> pd.DataFrame:
    """The fixed-point rows at the base point, the `free` parameters varying."""
    base = canonical_point(base)
    return matching_rows(table, {name: base[name] for name in GRID_PARAMETERS if name not in free})


def _note(ax, text):
    ax.text(0.5, 0.5, text, transform=ax.transAxes, ha="center", va="center", fontsize=8, color="0.4", wrap=True)


def _band(ax, tau, mean, std, color, linestyle, label, shade=True, limits=(-np.inf, np.inf)):
    """The mean over seeds and a band of +- one standard deviation over seeds, clipped to the
    quantity's range (cos theta in [-1, 1], d_s >= 0)."""
    ax.plot(tau, mean, color=color, linestyle=linestyle, label=label)
    if shade:
        low, high = np.clip(mean - std, *limits), np.clip(mean + std, *limits)
        ax.fill_between(tau, low, high, color=color, alpha=0.18, linewidth=0)


def _panel_labels(*axes):
    """(a), (b), ... in the upper left corner of each panel, outside the data."""
    for ax, letter in zip(axes, "abcdefgh"):
        ax.text(-0.14, 1.0, f"({letter})", transform=ax.transAxes, ha="left", va="bottom", fontsize=9,
                fontweight="bold")


COS_LIMITS, DS_LIMITS = (-1.0, 1.0), (0.0, np.inf)
# Half a phase-diagram square (s = 150 pt^2, ~6 pt) plus half the paper's tick (~5.5 pt) plus room.
CRITICAL_MARK_OFFSET_PT = 15.0
BAND_NOTE = "lines: mean over seeds; bands: ±1 SD over seeds"
FIG7_SHADED_BETAS = 4  # more bands than this hide each other


def _beta_style(beta, index, count):
    if float(beta) in PAPER_STYLES:
        return PAPER_STYLES[float(beta)]
    return plt.get_cmap("viridis")(index / max(count - 1, 1)), "-"


def _beta_label(beta):
    kind = "puller" if beta > 0 else ("pusher" if beta < 0 else "neutral")
    return rf"$\beta = {beta:g}$ ({kind})"


SEED_LINE = {"linewidth": 0.5, "alpha": 0.35}  # one seed's series, faint behind the mean
COMPARISON_NOTE = "lines: mean over seeds; faint: each seed"


def _seeds_and_mean(axes, tau, point, color, linestyle, name):
    """On (top, bottom): each seed's d_s and cos theta, faint and unlabelled, and their means,
    labelled `name` and the count of seeds; nothing for a point without runs."""
    seeds = int(point["cos_theta_count"].max())
    if seeds == 0:
        return
    label = f"{name}, {seeds} seeds"
    for ax, variable in zip(axes, ("surface_distance", "cos_theta")):
        ax.plot(tau, point[variable].transpose("tau", "seed").values, color=color, linestyle=linestyle, **SEED_LINE)
        _band(ax, tau, point[f"{variable}_mean"], point[f"{variable}_std"], color, linestyle, label, shade=False)


def _pair_axes(top, bottom, tau):
    """Labels and limits of a (d_s, cos theta) pair of panels, and the legend below them, off
    the seeds' lines."""
    top.set_ylabel(DS_LABEL)
    top.set_ylim(bottom=0)
    bottom.set_ylabel(COS_LABEL)
    bottom.set_xlabel(TAU_LABEL)
    bottom.set_xlim(tau[0], tau[-1])
    handles, labels = top.get_legend_handles_labels()
    if handles:
        bottom.legend(handles, labels, loc="upper center", bbox_to_anchor=(0.5, -0.22), ncol=2, fontsize=6.5,
                      title=COMPARISON_NOTE, title_fontsize=6)


# --------------------------------------------------------------------------------------------
# Figures


def figure_7(timeseries: xr.Dataset, base: dict):
    """<d_s> (top) and <cos theta> (bottom) for every beta at the base point. Up to
    FIG7_SHADED_BETAS values of beta, the seed spread is shaded and the legend sits in the
    upper panel's empty corner; a longer scan (the critical-beta one) draws the means only and
    puts its legend below the axes, off the data."""
    use_style()
    data = around_base(timeseries, base, ("beta",))
    betas = data["beta"].values if data is not None else np.array([])
    few = betas.size <= FIG7_SHADED_BETAS
    figure, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(4.8, 5.0 if few else 6.2))
    _panel_labels(top, bottom)
    if data is None:
        _note(top, "the base point is not in this sweep")
        return figure
    tau = data["tau"].values
    for i, beta in enumerate(betas):
        color, linestyle = _beta_style(beta, i, len(betas))
        point = data.sel(beta=beta)
        label = _beta_label(beta) + f", {int(point['cos_theta_count'].max())} seeds"
        _band(top, tau, point["surface_distance_mean"], point["surface_distance_std"], color, linestyle, label,
              shade=few, limits=DS_LIMITS)
        _band(bottom, tau, point["cos_theta_mean"], point["cos_theta_std"], color, linestyle, label, shade=few,
              limits=COS_LIMITS)
    top.set_ylabel(DS_LABEL)
    top.set_ylim(bottom=0)
    bottom.set_ylabel(COS_LABEL)
    bottom.set_xlabel(TAU_LABEL)
    bottom.set_xlim(tau[0], tau[-1])
    if few:
        top.legend(loc="upper left", title=BAND_NOTE, title_fontsize=6)
    else:
        bottom.legend(*top.get_legend_handles_labels(), loc="upper center", bbox_to_anchor=(0.5, -0.22), ncol=2,
                      fontsize=6.5, title="lines: mean over seeds", title_fontsize=6)
    top.set_title(_base_title(base, exclude=("beta",)))
    return figure


def figure_9(timeseries: xr.Dataset, base: dict):
    """<d_s> (top) and <cos theta> (bottom) at the base point for every initial angle theta0,
    one colour per theta0: means over seeds with each seed's series faint behind them (whether
    each pair reaches the fixed point is the figure's question, and a mean over pairs that do
    and pairs that do not is neither). The legend sits below the axes."""
    use_style()
    figure, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(4.8, 6.2))
    _panel_labels(top, bottom)
    data = around_base(timeseries, base, ("theta0_over_pi",))
    if data is None:
        _note(top, "the base point is not in this sweep")
        return figure
    tau = data["tau"].values
    angles = data["theta0_over_pi"].values
    cmap = plt.get_cmap("viridis")  # up to 0.85 of it: its last yellows fade on white
    for i, angle in enumerate(angles):
        name = _theta0_label(angle)
        _seeds_and_mean((top, bottom), tau, data.sel(theta0_over_pi=angle), cmap(0.85 * i / max(len(angles) - 1, 1)), "-",
                        name)
    if len(angles) == 1:
        _note(top, "one theta0 in this sweep")
    _pair_axes(top, bottom, tau)
    top.set_title(_base_title(base, exclude=("theta0_over_pi",)))
    return figure


def phase_diagram(table: pd.DataFrame, base: dict, y: str, criterion: Criterion = Criterion()):
    """The fixed-point <cos theta> over (beta, y), y = "aspect" (bz/bx) or "Ly_over_bz".

    The columns are the scan's beta values and the rows its y values, each evenly spaced (the
    axes are piecewise linear between them, ticks at every value), so that a dense scan near
    the critical beta stays readable beside far pushers and neutral squirmers."""
    use_style()
    free = ("beta", "aspect") if y == "aspect" else ("beta", "Ly")
    rows = rows_around_base(table, base, free).copy()
    figure, ax = plt.subplots(figsize=(4.8, 3.6))
    if rows.empty:
        _note(ax, "the base point is not in this sweep")
        return figure
    rows["Ly_over_bz"] = rows["Ly"] / rows["bz"]
    betas, values = np.unique(rows["beta"]), np.unique(rows[y])
    uneven = _evenly_spaced(ax, "x", betas)
    _evenly_spaced(ax, "y", values)
    found = rows[rows["verdict"] == "yes"]
    missing = rows[rows["verdict"] == "no"]
    undecided = rows[rows["verdict"] == "undecided"]
    scatter = ax.scatter(
        found["beta"], found[y], c=found["cos_theta"], cmap="viridis", vmin=0.5, vmax=1.0, marker="s", s=150, edgecolors="k", linewidths=0.5
    )
    ax.scatter(missing["beta"], missing[y], marker="x", s=60, color="0.35", label="no fixed point")
    ax.scatter(undecided["beta"], undecided[y], marker="o", s=60, facecolors="none", edgecolors="0.35",
               label="undecided (too few seeds or spread too wide)")
    for _, row in found.iterrows():
        ax.annotate(f"{row['cos_theta']:.2f}", (row["beta"], row[y]), xytext=(0, 9), textcoords="offset points", ha="center", fontsize=6.5)
    figure.colorbar(scatter, ax=ax, label=r"fixed-point $\langle\cos\theta\rangle$")
    # The critical-beta marks sit on a line of their own a fixed distance below their row, so
    # they never cross a square or its label.
    below_row = mtransforms.offset_copy(ax.transData, fig=figure, y=-CRITICAL_MARK_OFFSET_PT, units="points")
    _critical_beta_marks(ax, table, base, y, rows, criterion, below_row)
    paper_betas = []
    if y == "aspect":
        label = r"paper's critical $\beta$"
        for aspect, beta_c in PAPER_CRITICAL_BETA.items():
            if not np.isclose(rows["aspect"], aspect).any():
                continue
            ax.plot([beta_c], [aspect], marker="|", markersize=11, markeredgewidth=1.6, color="tab:red",
                    linestyle="none", transform=below_row, label=label)
            if not betas[0] <= beta_c <= betas[-1]:  # no tick of the scan reads it off
                ax.annotate(f"{beta_c:g}", (beta_c, aspect), xycoords=below_row, xytext=(4, 0), textcoords="offset points",
                            ha="left", va="center", fontsize=6.5, color="tab:red")
            paper_betas.append(beta_c)
            label = None
        ax.set_ylabel(r"$b_z/b_x$")
    else:
        ax.axhline(PAPER_NO_FIXED_POINT_LY_OVER_BZ, color="tab:red", linestyle="--", linewidth=1.0,
                   label=rf"paper: none for $L_y/b_z \geq {PAPER_NO_FIXED_POINT_LY_OVER_BZ:g}$")
        ax.set_ylabel(r"$L_y/b_z$")
    ax.margins(x=0.6 / max(betas.size - 1, 1), y=0.6 / max(values.size - 1, 1))  # room for the outer squares
    if values.size == 1:
        ax.set_ylim(values[0] - 0.5, values[0] + 0.5)
    if paper_betas:  # the paper's marks in view, however far short of them the scan stops
        low, high = ax.get_xlim()
        pad = 0.1 * (high - low)
        ax.set_xlim(min(low, min(paper_betas) - pad), max(high, max(paper_betas) + pad))
    if y == "Ly_over_bz":  # the paper's line in view, however narrow the scanned slits
        low, high = ax.get_ylim()
        ax.set_ylim(low, max(high, PAPER_NO_FIXED_POINT_LY_OVER_BZ + 0.1 * (high - low)))
    ax.set_xlabel(r"$\beta = B_2/B_1$" + (" (the scan's values, evenly spaced)" if uneven else ""))
    # Below the axes, never over data.
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.17), ncol=2, fontsize=6.5)
    if values.size == 1:
        ax.set_title(f"only {y} = {values[0]:g} in this sweep; " + _base_title(base, exclude=free))
    else:
        ax.set_title(_base_title(base, exclude=free))
    return figure


def _evenly_spaced(ax, which, values):
    """Put `values` (sorted, distinct) evenly along axis `which` ("x" or "y") of `ax`: a
    piecewise-linear scale through them, continued beyond the ends with the end slopes, and a
    tick with its label at each value. Returns whether the scale differs from a linear one."""
    uneven = values.size >= 3 and not np.allclose(np.diff(values), values[1] - values[0])
    if uneven:
        index = np.arange(values.size, dtype=float)
        getattr(ax, f"set_{which}scale")(
            "function", functions=(lambda x: _extended_interp(x, values, index), lambda i: _extended_interp(i, index, values)))
    axis = getattr(ax, f"{which}axis")
    axis.set_major_locator(mticker.FixedLocator(values))
    # three decimals at most: a slit of 7 around bz = 6 reads 1.167, not 1.16667
    axis.set_major_formatter(mticker.FuncFormatter(lambda value, _: f"{round(value, 3):g}".replace("-", "\N{MINUS SIGN}")))
    axis.set_minor_locator(mticker.NullLocator())
    return uneven


def _extended_interp(x, xp, fp):
    """np.interp through (xp, fp), continued beyond both ends with the end segments' slopes (a
    scale must be invertible everywhere, margins included); with xp and fp swapped, its inverse."""
    x = np.asarray(x, dtype=float)
    below = fp[0] + (x - xp[0]) * (fp[1] - fp[0]) / (xp[1] - xp[0])
    above = fp[-1] + (x - xp[-1]) * (fp[-1] - fp[-2]) / (xp[-1] - xp[-2])
    return np.where(x < xp[0], below, np.where(x > xp[-1], above, np.interp(x, xp, fp)))


def _bar_ends(estimate, low, high, lo_edge, hi_edge):
    """The ends of a critical beta's error bar: its interval with an open (infinite) or far
    side drawn to the edge of the scan [lo_edge, hi_edge], but never past the estimate itself
    (a fit may put the estimate outside the scan: all seeds captured, or none)."""
    low = np.minimum(np.maximum(low, lo_edge), estimate)
    high = np.maximum(np.minimum(high, hi_edge), estimate)
    return low, high


def _critical_beta_marks(ax, table, base, y, rows, criterion, transform):
    """This sweep's critical beta per row of the diagram: the logistic fit's estimate and its
    interval at the criterion's confidence (analysis.critical_beta), a side that is open or past
    the scanned beta cut at the scan's edge (`_bar_ends`); drawn with `transform` (the line
    below each row)."""
    by = "aspect" if y == "aspect" else "Ly"
    bz = rows["bz"].iloc[0]
    lo_edge, hi_edge = rows["beta"].min(), rows["beta"].max()
    label = rf"critical $\beta$, this sweep ({100 * criterion.confidence:g} % interval)"
    for value, fit in critical_betas(table, base, by, criterion).items():
        row = value if y == "aspect" else value / bz
        low, high = _bar_ends(fit.estimate, fit.low, fit.high, lo_edge, hi_edge)
        ax.errorbar(fit.estimate, row, xerr=[[fit.estimate - low], [high - fit.estimate]], fmt="D", markersize=3.5,
                    color="k", capsize=2.5, linewidth=1.0, label=label, transform=transform)
        label = None


def capture_sensitivity(distances: pd.DataFrame, sensitivity: pd.DataFrame, criterion: Criterion):
    """How the critical beta depends on the capture criterion (analysis.capture_sensitivity).

    (a) Every seed's largest surface distance over the late window (criterion.late_fraction),
    in units of bx, against beta (evenly spaced), the capture distances of `sensitivity` as
    horizontal lines (the criterion's solid): a seed below a line is captured by that
    distance. (b) The critical beta with its profile-likelihood interval (at
    criterion.confidence) against the capture distance, one series per late fraction, beside
    the paper's value."""
    use_style()
    figure, (left, right) = plt.subplots(1, 2, figsize=(8.0, 3.6))
    _panel_labels(left, right)
    if distances.empty or sensitivity.empty:
        _note(left, "no seeds at the base point in this sweep")
        return figure
    betas = np.unique(distances["beta"])
    aspects = np.unique(distances["aspect"])
    uneven = _evenly_spaced(left, "x", betas)
    column = np.arange(betas.size, dtype=float)  # the seeds of a beta side by side, a fifth of a column wide
    positive = distances["late_max_over_bx"][distances["late_max_over_bx"] > 0]
    floor = 0.5 * positive.min() if len(positive) else 1e-3  # touching pairs (d_s = 0) drawn at the floor of a log axis
    for k, aspect in enumerate(aspects):
        rows = distances[np.isclose(distances["aspect"], aspect)]
        offset = 0.2 * (rows["seed"] - rows["seed"].mean()) / max(rows["seed"].max() - rows["seed"].min(), 1)
        x = _extended_interp(np.interp(rows["beta"], betas, column) + offset, column, betas) if betas.size > 1 else rows["beta"] + offset
        captured = rows["late_max_over_bx"] < criterion.capture_distance_over_bx
        color = plt.get_cmap("tab10")(k)
        label = rf"$b_z/b_x = {aspect:g}$" if aspects.size > 1 else "one seed"
        y = np.maximum(rows["late_max_over_bx"], floor)
        left.scatter(x[captured], y[captured], color=color, s=14, label=f"{label}, captured")
        left.scatter(x[~captured], y[~captured], facecolors="none", edgecolors=color, s=14,
                     label=f"{label}, not captured")
    left.set_yscale("log")
    for distance in np.unique(sensitivity["capture_distance_over_bx"]):
        own = np.isclose(distance, criterion.capture_distance_over_bx)
        left.axhline(distance, color="0.3", linestyle="-" if own else ":", linewidth=0.9 if own else 0.7)
        left.annotate(f"{distance:g}", (0.99, distance), xycoords=("axes fraction", "data"), xytext=(0, 1.5),
                      textcoords="offset points", ha="right", va="bottom", fontsize=6.5, color="0.3")
    left.set_xlabel(r"$\beta$" + (" (evenly spaced)" if uneven else ""))
    left.set_ylabel(rf"largest $d_s/b_x$, last {100 * criterion.late_fraction:g} % of the run")
    # one column under each panel: two columns of one panel's labels would reach into the other's
    left.legend(loc="upper center", bbox_to_anchor=(0.5, -0.17), ncol=1, fontsize=6.5,
                title="lines: capture distances (solid: the config's, which 'captured' means)", title_fontsize=6)

    late_fractions = np.unique(sensitivity["late_fraction"])
    lo_edge, hi_edge = betas.min(), betas.max()
    for k, aspect in enumerate(aspects):
        for m, late in enumerate(late_fractions):
            rows = sensitivity[np.isclose(sensitivity["aspect"], aspect) & np.isclose(sensitivity["late_fraction"], late)]
            rows = rows[np.isfinite(rows["critical_beta"])].sort_values("capture_distance_over_bx")
            if rows.empty:
                continue
            x = rows["capture_distance_over_bx"] * 1.06 ** (m - (late_fractions.size - 1) / 2)  # side by side
            low, high = _bar_ends(rows["critical_beta"], rows["critical_beta_low"], rows["critical_beta_high"], lo_edge,
                                  hi_edge)
            name = f"last {100 * late:g} %" + (rf", $b_z/b_x = {aspect:g}$" if aspects.size > 1 else "")
            right.errorbar(x, rows["critical_beta"], yerr=[rows["critical_beta"] - low, high - rows["critical_beta"]],
                           marker="os^vD"[m % 5], color=plt.get_cmap("tab10")(k + m * aspects.size), capsize=2.5,
                           linewidth=0.9, label=name)
        paper = PAPER_CRITICAL_BETA.get(float(aspect))
        if paper is not None:
            right.axhline(paper, color="tab:red", linestyle="--", linewidth=1.0,
                          label=r"paper's critical $\beta$" + (rf", $b_z/b_x = {aspect:g}$" if aspects.size > 1 else ""))
    right.set_xscale("log")
    ticks = np.unique(sensitivity["capture_distance_over_bx"])
    right.xaxis.set_major_locator(mticker.FixedLocator(ticks))
    right.xaxis.set_major_formatter(mticker.FuncFormatter(lambda value, _: f"{value:g}"))
    right.xaxis.set_minor_locator(mticker.NullLocator())
    right.set_xlabel(r"capture distance / $b_x$")
    right.set_ylabel(r"critical $\beta$")
    right.legend(loc="upper center", bbox_to_anchor=(0.5, -0.17), ncol=2, fontsize=6.5,
                 title=f"late windows (last % of the run); bars: {100 * criterion.confidence:g} % profile-likelihood\n"
                       "interval (open sides, and sides past the scan, cut at its edges)",
                 title_fontsize=6)
    figure.suptitle("the critical beta against the capture criterion", fontsize=9)
    return figure


def comparison(timeseries: xr.Dataset, base: dict, parameter: str, variant, labels: tuple[str, str]):
    """The base point (solid) against its variant `parameter` = `variant` (dashed), for every
    beta: <d_s> (top) and <cos theta> (bottom), means over seeds with each seed's series faint
    behind them (two bands per beta would hide each other, and a mean over pairs that lock and
    pairs that part is neither: the seeds show which). The legend sits below the axes: the
    seeds' lines leave no corner free."""
    use_style()
    figure, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(4.8, 6.2))
    _panel_labels(top, bottom)
    data = around_base(timeseries, base, ("beta", parameter))
    if data is None:
        _note(top, "the base point is not in this sweep")
        return figure
    tau = data["tau"].values
    base_value = canonical_point(base)[parameter]
    betas = data["beta"].values
    present = list(data[parameter].values)
    if variant not in present:  # the base alone compares nothing: a note, no lines under it
        _note(top, f"no runs with {labels[1]} in this sweep: nothing to compare")
        return figure
    for i, beta in enumerate(betas):
        color, _ = _beta_style(beta, i, len(betas))
        for value, linestyle, label in ((base_value, "-", labels[0]), (variant, "--", labels[1])):
            if value not in present:
                continue
            point = data.sel(beta=beta, **{parameter: value})
            _seeds_and_mean((top, bottom), tau, point, color, linestyle, _beta_label(beta) + f", {label}")
    _pair_axes(top, bottom, tau)
    top.set_title(_base_title(base, exclude=("beta", parameter)))
    return figure


def box_size(table: pd.DataFrame, base: dict):
    """Fixed-point <cos theta> (top) and cooperative speed / U0 (bottom) against Lx/bz, for
    every beta at the base point: Student-t intervals over the captured seeds; an open
    marker at the late-window mean over all seeds where no fixed point is established."""
    use_style()
    figure, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(4.8, 5.0))
    _panel_labels(top, bottom)
    rows = rows_around_base(table, base, ("beta", "L_factor"))
    if rows.empty:
        _note(top, "the base point is not in this sweep")
        return figure
    betas = np.unique(rows["beta"])
    for i, beta in enumerate(betas):
        color, _ = _beta_style(beta, i, len(betas))
        r = rows[np.isclose(rows["beta"], beta)].sort_values("L_factor")
        found = r[r["verdict"] == "yes"]
        for ax, name in ((top, "cos_theta"), (bottom, "speed")):
            err = np.vstack([found[name] - found[f"{name}_low"], found[f"{name}_high"] - found[name]])
            ax.errorbar(found["L_factor"], found[name], yerr=err, color=color, marker="o", capsize=3,
                        label=_beta_label(beta) if len(found) else None)
        missing = r[r["verdict"] != "yes"]
        top.scatter(missing["L_factor"], missing["cos_theta_all_seeds"], facecolors="none", edgecolors=color,
                    marker="o", label=f"{_beta_label(beta)}, no or undecided fixed point" if len(missing) else None)
    values = np.unique(rows["L_factor"])
    top.set_ylabel(r"fixed-point $\langle\cos\theta\rangle$")
    bottom.set_ylabel(r"cooperative speed / $U_0$")
    bottom.set_xlabel(r"box side $L_x/b_z = L_z/b_z$")
    # the legend goes in the lower panel, where its lines leave room (the upper one is full)
    bottom.legend(*top.get_legend_handles_labels(), loc="best", fontsize=6.5,
                  title="bars: 95 % t-interval over the captured seeds", title_fontsize=6)
    title = _base_title(base, exclude=("beta",))
    if values.size == 1:
        title = f"only Lx/bz = {values[0]:g} in this sweep; " + title
    top.set_title(title)
    return figure


def orientation_correlation(curves: list[dict]):
    """Left: <e(t).e(0)> against t, one curve per body, as the paper's Fig. 4 (data solid, the
    exponential fit dashed with its one-sigma band, the theory dotted). Right: the running
    Green-Kubo D_perp(t) over the theory's D_R (log t): where it has a plateau, the rate of
    the left panel has converged. Each dict holds `label`, `t`, `c`, `rate`, `rate_error`,
    `fit_time`, `theory` (2 D_R of Eq. 55) and `running` (D_perp(t) / D_R at the same t),
    optionally `running_until` (the longest t drawn on the right)."""
    use_style()
    figure, (left, right) = plt.subplots(1, 2, figsize=(8.0, 3.4), constrained_layout=True)
    _panel_labels(left, right)
    for i, curve in enumerate(curves):
        color = f"C{i}"
        t, rate, error = np.asarray(curve["t"]), curve["rate"], curve["rate_error"]
        left.plot(t, curve["c"], color=color, label=curve["label"])
        left.plot(t, np.exp(-rate * t), color=color, linestyle="--", linewidth=0.9,
                  label=rf"fit $t \leq {curve['fit_time']:g}$: $2D_R = {rate:.3g}$")
        left.fill_between(t, np.exp(-(rate + error) * t), np.exp(-(rate - error) * t), color=color, alpha=0.15,
                          linewidth=0)
        left.plot(t, np.exp(-curve["theory"] * t), color=color, linestyle=":",
                  label=rf"theory: $2D_R = {curve['theory']:.3g}$")
        shown = (t > 0) & (t <= curve.get("running_until", np.inf))
        right.plot(t[shown], np.asarray(curve["running"])[shown], color=color)
    right.axhline(1.0, color="0.5", linestyle=":", linewidth=0.9)
    right.set_xscale("log")
    for ax in (left, right):
        ax.set_xlabel(r"$t\,/\,\sqrt{m a^2/k_BT}$")
    left.set_ylabel(r"$\langle \mathbf{e}(t)\cdot\mathbf{e}(0)\rangle$")
    right.set_ylabel(r"$\int_0^t \langle\Omega_\perp(0)\Omega_\perp(s)\rangle ds \;/\; D_R^{\perp}$")
    left.legend(fontsize=6, title="bands: the fit's rate ± one standard error (block averages)", title_fontsize=6)
    return figure


def swim_speed_against_eccentricity(points: list[dict], e, theory):
    """The paper's Fig. 5: <e.U>/B1 against the eccentricity e (markers with one-sigma bars,
    one colour per beta) and the theory U0/B1 of Eq. 29 (`theory` at the eccentricities `e`,
    a line). Each point dict holds `e`, `u` (<e.U>/B1), `error`, `beta` and `runs` (how many
    runs it pools, written beside it)."""
    use_style()
    figure, ax = plt.subplots(figsize=(4.2, 3.2), constrained_layout=True)
    ax.plot(e, theory, color="black", linewidth=1.0, label="Eq. 29")
    betas = sorted({p["beta"] for p in points})
    for i, beta in enumerate(betas):
        mine = [p for p in points if p["beta"] == beta]
        # beta != 0 nudged sideways so that bars at the same e do not hide each other
        nudge = 0.01 * (i - betas.index(0.0)) if 0.0 in betas else 0.0
        ax.errorbar([p["e"] + nudge for p in mine], [p["u"] for p in mine], [p["error"] for p in mine],
                    linestyle="none", marker="o" if beta == 0 else "^",
                    color="black" if beta == 0 else f"C{i}",  # the paper's black dots
                    label=rf"simulation, $\beta = {beta:g}$")
        for p in mine:
            ax.annotate(f"{p['runs']}", (p["e"] + nudge, p["u"] + p["error"]), textcoords="offset points",
                        xytext=(0, 2), ha="center", fontsize=5, color="0.3")
    ax.set_xlabel("eccentricity $e$")
    ax.set_ylabel(r"$\langle \mathbf{e}\cdot\mathbf{U}\rangle / B_1$")
    ax.legend(fontsize=7, title="bars: one standard error (block averages);\nthe number above: runs pooled",
              title_fontsize=6)
    return figure


def body_frame_flow(rho_edges, z_edges, theory, measured, inside, bz, bx, title=""):
    """The (rho, z) half-plane around a squirmer, theory (left) beside measurement (right):
    colour = speed |v| (one log scale for both), arrows = direction (v_rho, v_z), the body in
    grey. `theory` and `measured` are (v_rho, v_z) pairs of (n_rho, n_z) arrays in the lab
    frame; `inside` masks the bins that touch the body (not drawn)."""
    from matplotlib.colors import LogNorm
    from matplotlib.patches import Ellipse

    use_style()
    figure, axes = plt.subplots(1, 2, sharey=True, figsize=(6.4, 4.2), constrained_layout=True)
    _panel_labels(*axes)
    rho = 0.5 * (rho_edges[1:] + rho_edges[:-1])
    z = 0.5 * (z_edges[1:] + z_edges[:-1])
    speeds = [np.where(inside, np.nan, np.hypot(*pair)) for pair in (theory, measured)]
    finite = np.concatenate([s_[np.isfinite(s_)] for s_ in speeds])
    norm = LogNorm(vmin=max(np.percentile(finite, 5), 1e-6), vmax=np.percentile(finite, 99.5))
    for ax, (v_rho, v_z), speed, label in zip(axes, (theory, measured), speeds, ("theory", "simulation")):
        mesh = ax.pcolormesh(rho_edges, z_edges, speed.T, norm=norm, cmap="viridis", shading="flat")
        scale = np.where(inside, np.nan, 1.0 / np.maximum(np.hypot(v_rho, v_z), 1e-30))
        ax.quiver(*np.meshgrid(rho, z, indexing="ij"), v_rho * scale, v_z * scale, color="white",
                  scale=14, width=0.006, headwidth=4, pivot="mid")
        ax.add_patch(Ellipse((0, 0), 2 * bx, 2 * bz, color="0.6", zorder=3))
        ax.set_xlim(rho_edges[0], rho_edges[-1])
        ax.set_ylim(z_edges[0], z_edges[-1])
        ax.set_aspect("equal")
        ax.set_xlabel(r"$\rho / a$")
        ax.set_title(label)
    axes[0].set_ylabel(r"$z / a$ (along $\mathbf{e}$)")
    figure.colorbar(mesh, ax=axes, label=r"$|\mathbf{v}| / \sqrt{k_BT/m}$", shrink=0.8)
    if title:
        figure.suptitle(title, fontsize=8)
    return figure


def _base_title(base: dict, exclude=()) -> str:
    base = canonical_point(base)
    parts = {
        "aspect": rf"$b_z/b_x = {base['aspect']:g}$",
        "bx": rf"$b_x = {base['bx']:g}$",
        "beta": rf"$\beta = {base['beta']:g}$",
        "Ly": rf"$L_y = {base['Ly']}$",
        "walls": "walls" if base["walls"] == "slit" else "periodic y",
        "theta0_over_pi": _theta0_label(base["theta0_over_pi"]),
    }
    return ", ".join(text for name, text in parts.items() if name not in exclude)


def _theta0_label(theta0_over_pi: float) -> str:
    """theta0 as a fraction of pi in mathtext, "$\\theta_0 = 3\\pi/8$"."""
    return rf"$\theta_0 = {angle_text(theta0_over_pi)}$".replace("pi", r"\pi")
