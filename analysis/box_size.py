"""The pair scene's box-size study: the fixed point against the box side, and its cost.

    python -m analysis.box_size [results/box_size]

reads a sweep's `aggregate/fixed_points.csv` (a sweep over `L_factor`, e.g. config/box_size.yaml)
and the cost records of its runs (`run.cost.json`), and prints one Markdown row per (beta, Lx/bz): whether a fixed
point exists, its <cos theta> and speed with their Student-t intervals, the difference of
<cos theta> from the largest box's, and the engine's wall time per run.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pandas as pd

from analysis.sweep import GRID_PARAMETERS, canonical_point, run_path
from engine.io import read_cost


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


def run_seconds(runs: Path, row: pd.Series, seeds: int) -> list[float]:
    """Engine wall seconds of the timed steps (the first, compiling step apart) of every seed of
    the grid point of `row` that has a cost record (`run.cost.json`) under the sweep's run folder `runs`."""
    point = canonical_point({k: row[k] for k in GRID_PARAMETERS})
    paths = [runs / run_path(point, seed) / "run.cost.json" for seed in range(seeds)]
    costs = [read_cost(path) for path in paths if path.exists()]
    return [cost["wall_s"] for cost in costs]


def markdown(results: Path, runs: Path = Path("results/runs")) -> str:
    table = pd.read_csv(results / "aggregate" / "fixed_points.csv")
    rows = converged_difference(table)
    lines = ["| β | Lx/bz | captured | fixed point | ⟨cos θ⟩ [95 %] | Δ vs largest box | speed / U0 [95 %] | engine s per run |",
             "|---|---|---|---|---|---|---|---|"]
    for _, r in rows.sort_values(["beta", "L_factor"]).iterrows():
        cos = f"{r['cos_theta']:.3f} [{r['cos_theta_low']:.3f}, {r['cos_theta_high']:.3f}]"
        speed = f"{r['speed']:.2f} [{r['speed_low']:.2f}, {r['speed_high']:.2f}]"
        delta = "" if np.isnan(r["delta_cos_theta"]) else f"{r['delta_cos_theta']:+.3f} ± {r['delta_half_width']:.3f}"
        seconds = run_seconds(runs, r, int(r["seeds"]))
        cost = f"{np.median(seconds):.0f}" if seconds else "?"
        lines.append(f"| {r['beta']:g} | {r['L_factor']:g} | {int(r['captured'])}/{int(r['seeds'])} | "
                     f"{'yes' if r['fixed_point'] else 'no'} | {cos} | {delta} | {speed} | {cost} |")
    return "\n".join(lines)


if __name__ == "__main__":
    print(markdown(Path(sys.argv[1] if len(sys.argv) > 1 else "results/box_size")))
