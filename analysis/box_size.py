"""The pair scene's box-size study: the fixed point against the box side, and its cost.

`markdown(fixed_points, costs)` makes one Markdown row per (beta, Lx/bz) of a sweep over
`L_factor` (config/box_size.yaml): whether a fixed point exists, its <cos theta> and speed
with their Student-t intervals, the difference of <cos theta> from the largest box's, and the
engine's wall time per run, from the runs' own cost records (`run.cost.json`, whose labels
name their grid point). The workflow writes it as `<outputs>/box_size.md` whenever the sweep
varies L_factor (rule box_size_table).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from analysis.sweep import GRID_PARAMETERS, canonical_point, point_path, point_of_run


def converged_difference(rows: pd.DataFrame) -> pd.DataFrame:
    """Per beta, <cos theta> minus its value in the largest box, and the half-widths of the two
    Student-t intervals added in quadrature (an interval for the difference, seeds independent)."""
    out = []
    for _, group in rows.groupby("beta"):
        group = group.sort_values("L_factor")
        ref = group.iloc[-1]
        half = lambda r: 0.5 * (r["cos_theta_high"] - r["cos_theta_low"])  # noqa: E731
        for _, r in group.iterrows():
            both = r["fixed_point"] and ref["fixed_point"]
            out.append({**r.to_dict(),
                        "delta_cos_theta": r["cos_theta"] - ref["cos_theta"] if both else np.nan,
                        "delta_half_width": float(np.hypot(half(r), half(ref))) if both else np.nan})
    return pd.DataFrame(out)


def seconds_by_point(costs: list[dict]) -> dict[str, list[float]]:
    """Engine wall seconds of the timed steps (the first, compiling step apart) per grid point
    (its path), from the runs' cost records and the grid point their labels name."""
    out = {}
    for cost in costs:
        point, _ = point_of_run(cost["labels"])
        out.setdefault(point_path(point), []).append(cost["wall_s"])
    return out


def markdown(fixed_points: pd.DataFrame, costs: list[dict]) -> str:
    rows = converged_difference(fixed_points)
    seconds = seconds_by_point(costs)
    lines = ["| β | Lx/bz | captured | fixed point | ⟨cos θ⟩ [95 %] | Δ vs largest box | speed / U0 [95 %] | engine s per run |",
             "|---|---|---|---|---|---|---|---|"]
    for _, r in rows.sort_values(["beta", "L_factor"]).iterrows():
        cos = f"{r['cos_theta']:.3f} [{r['cos_theta_low']:.3f}, {r['cos_theta_high']:.3f}]"
        speed = f"{r['speed']:.2f} [{r['speed_low']:.2f}, {r['speed_high']:.2f}]"
        delta = "" if np.isnan(r["delta_cos_theta"]) else f"{r['delta_cos_theta']:+.3f} ± {r['delta_half_width']:.3f}"
        point = point_path(canonical_point({k: r[k] for k in GRID_PARAMETERS}))
        cost = f"{np.median(seconds[point]):.0f}" if point in seconds else "?"
        lines.append(f"| {r['beta']:g} | {r['L_factor']:g} | {int(r['captured'])}/{int(r['seeds'])} | "
                     f"{'yes' if r['fixed_point'] else 'no'} | {cos} | {delta} | {speed} | {cost} |")
    return "\n".join(lines) + "\n"
