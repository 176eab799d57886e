"""Snakemake script: table.csv -> one Pareto plot per observable, |error| against cost (PNG + PDF).

Each setting is a point with its statistical error bar; the Pareto front (no other setting is
cheaper and closer to the reference, analysis.speed_accuracy.pareto_front) is joined by a line;
the tolerance is a dashed line.
"""

from pathlib import Path

import matplotlib
import matplotlib.ticker

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from analysis import speed_accuracy as sa  # noqa: E402

plt.style.use(Path("analysis/style.mplstyle").resolve())
table = pd.read_csv(snakemake.input[0])  # noqa: F821
tolerances = snakemake.params.tolerances  # noqa: F821
cost_column = snakemake.params.cost  # noqa: F821
COST_LABEL = {"core_s_per_time_unit": "cost: core-seconds (threads × wall) per unit simulated time",
              "cpu_s_per_time_unit": "cost: CPU seconds per unit simulated time"}


def label(row):
    if row["kind"] == "poiseuille":
        text = f"n{row['density']:g} dt{row['dt']:g}"
    else:
        text = f"bx{row['bx']:g}"
    return text + (f" {int(row['threads'])}T" if row["threads"] > 1 else "")


def colour_key(row):
    return row["density"] if row["kind"] == "poiseuille" else row["bx"]


for name, png, pdf in zip(snakemake.params.observables, snakemake.output.png, snakemake.output.pdf):  # noqa: F821
    rows = table[table["observable"] == name].reset_index(drop=True)
    cost = rows[cost_column].to_numpy()
    error = rows["error"].abs().to_numpy()
    front = sa.pareto_front(cost, error)
    fig, ax = plt.subplots()
    keys = sorted({colour_key(r) for _, r in rows.iterrows()})
    colours = {k: plt.cm.viridis(i / max(1, len(keys) - 1) * 0.85) for i, k in enumerate(keys)}
    kind = rows["kind"].iloc[0]
    for key in keys:
        part = rows[[colour_key(r) == key for _, r in rows.iterrows()]]
        ax.errorbar(part[cost_column], part["error"].abs(), yerr=part["error_uncertainty"], fmt="o",
                    color=colours[key], capsize=2, label=(f"{key:g} particles/cell" if kind == "poiseuille" else f"bx = {key:g}"))
    order = np.argsort(cost[front])
    ax.plot(cost[front][order], error[front][order], "-", color="0.3", lw=0.9, zorder=0, label="Pareto front")
    ax.plot(cost[front], error[front], "o", mfc="none", mec="k", ms=9, mew=0.9)
    for i, row in rows.iterrows():
        ax.annotate(label(row), (cost[i], error[i]), textcoords="offset points", xytext=(4, 3), fontsize=6)
    tolerance = tolerances.get(name)
    if tolerance is not None:
        ax.axhline(tolerance, ls="--", color="C3", lw=0.9, label=f"tolerance {100 * tolerance:g} %")
    what, against = sa.OBSERVABLES[name]
    ax.set_xscale("log")
    ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    ax.set_ylim(bottom=0)
    ax.set_xlabel(COST_LABEL[cost_column])
    ax.set_ylabel("|relative difference| vs finest setting" if "finest" in against else "|relative error| vs theory")
    ax.set_title(f"{what}\n(against {against}; {snakemake.params.grid} grid)")  # noqa: F821
    ax.legend(loc="best")
    fig.savefig(png)
    fig.savefig(pdf)
    plt.close(fig)
