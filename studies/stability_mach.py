"""Stability sweep 1: the squirmer's swim speed as its surface Mach number grows.

A neutral spherical squirmer (β = 0) in a small periodic box of SRD+a fluid at the paper's
parameters; for each B1 the measured ⟨e·U⟩ over the Stokes (Keller–Wu) speed U0 = 2B1/3.
The ratio at small B1 is below 1 by the resolution and periodic-image errors of the small
box; what matters here is how it drifts as Ma = B1/c grows (c = sqrt(5kT/3)), so the
threshold is taken relative to the fit's own B1 → 0 limit (analysis.stability). Two radii
tell the Mach number (the same at equal B1) from the Reynolds number (∝ B1 R).

    python studies/stability_mach.py                # run the sweep, write CSV + figure
    python studies/stability_mach.py --plot-only    # redo the fit and figure from the CSV
    python studies/stability_mach.py --plot-only --data results/reference/stability   # from the stored CSV

Writes results/stability/mach.csv and mach.png. One thread (the machine is shared). Each run is
a scene file run by `python -m engine run` (results/stability/mach_runs/NAME.scene.yaml ->
NAME.nc: the body every step, the fluid's kinetic temperature with it).
"""

import argparse
import math
import pathlib
import sys
import warnings

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from analysis import stability  # noqa: E402
from analysis.bodies_validation import PAPER_VISCOSITY, trace_of_run  # noqa: E402
from analysis.statistics import block_mean  # noqa: E402
from analysis.theory import reynolds_number, swim_speed  # noqa: E402
from studies import tables  # noqa: E402

OUT = ROOT / "results" / "stability"
LEVEL = 0.05  # relative deviation of the swim speed taken as "broken"
BOX = {2.0: 12, 3.0: 16}  # periodic box side per sphere radius (minimum image needs L > 4.1 R)


def scene(radius, B1, steps, seed):
    from engine.scene import scene_from_dict

    L = BOX[radius]
    return scene_from_dict({
        "box": [L, L, L], "walls": "none",
        "fluid": {"density": 10, "collision": "srd+a", "angle": 130, "dt": 0.02, "thermostat": "mbs"},
        "run": {"steps": steps, "seed": seed, "sample_every": 1, "record": ["bodies", "kinetic_temperature"]},
        "bodies": [{"bz": radius, "bx": radius, "B1": B1, "beta": 0.0, "position": [L / 2] * 3,
                    "orientation": [1.0, 1.0, 1.0]}]})


def measure(radius, B1, steps, seed, discard):
    """(⟨e·U⟩, its block error, mean kinetic kT of the fluid, wall seconds) of one run.

    The kinetic kT = Σ|v − v̄|²/3(N − 1) over the fluid particles (run.record:
    kinetic_temperature, every step) includes the squirmer's own flow (a fraction of a percent
    at the largest B1): it shows whether the thermostat keeps up.
    """
    from studies.road import run_scene

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the fast end warns (Re, Ma, bx = 2): that is what we measure
        the_scene = scene(radius, B1, steps, seed)
    run, cost = run_scene(the_scene, OUT / "mach_runs", f"R{radius:g}_B{B1:g}_steps{steps}_s{seed}")
    wall = cost["first_step_s"] + cost["wall_s"]
    temperatures = run["kinetic_temperature"].values[1:]
    trace = trace_of_run(run).after(discard)
    along = np.einsum("tbk,tbk->tb", trace.axis, trace.velocity)[:, 0]
    mean, error = block_mean(along, 10)
    return mean, error, float(np.mean(temperatures)), wall


def sweep(args):
    import numba

    numba.set_num_threads(1)
    rows = []
    for radius in args.radii:
        for B1 in args.B1:
            # the noise of ⟨e·U⟩/U0 goes like 1/B1: the slowest swimmers run longer
            steps = int(args.steps * max(1.0, 0.1 / B1))
            u, ue, kT, wall = measure(radius, B1, steps, args.seed, args.discard)
            u0 = float(swim_speed(radius, radius, B1))
            row = {"radius": radius, "box": BOX[radius], "B1": B1,
                   "mach": stability.surface_mach_number(radius, radius, B1, 0.0),
                   "reynolds": float(reynolds_number(u0, radius, PAPER_VISCOSITY)),
                   "ratio": u / u0, "ratio_error": ue / u0, "kT_kinetic": kT,
                   "steps": steps, "seed": args.seed, "wall_s": round(wall, 1)}
            rows.append(row)
            print("  ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}" for k, v in row.items()),
                  flush=True)
    if args.append and (OUT / "mach.csv").exists():
        rows = read_rows(OUT) + rows
    tables.write_rows(OUT / "mach.csv", rows)


def read_rows(data):
    return sorted(tables.read_rows(data / "mach.csv"), key=lambda r: (-r["radius"], r["B1"]))


def analyse_and_plot(data):
    """The figure from the table in the folder `data`."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = read_rows(data)
    fig, ax = plt.subplots(figsize=(5.5, 4))
    ma_max = max(r["mach"] for r in rows)
    grid = np.linspace(0.0, ma_max, 200)
    for radius, marker in zip(sorted({r["radius"] for r in rows}), "os^"):
        sel = [r for r in rows if r["radius"] == radius]
        ma = np.array([r["mach"] for r in sel])
        ratio = np.array([r["ratio"] for r in sel])
        err = np.array([r["ratio_error"] for r in sel])
        # reversing B1 mirrors the flow, so the ratio is even in Ma: fit a line in Ma²
        threshold2, low2, high2, coef = stability.deviation_threshold(ma**2, ratio, err, LEVEL, degree=1,
                                                                      x_max=4.0 * ma_max**2)
        threshold, low, high = (math.sqrt(v) for v in (threshold2, low2, high2))
        limit = coef[-1]
        re_at = threshold * sel[0]["reynolds"] / sel[0]["mach"]  # Re ∝ B1 ∝ Ma at fixed radius
        print(f"R = {radius:g}: B1 -> 0 limit {limit:.3f}, slope in Ma² {coef[0] / limit:+.3f}; |deviation| = {LEVEL:.0%} at Ma = {threshold:.3f} "
              f"(68 %: {low:.3f} .. {high:.3f}), Re there = {re_at:.3f}")
        line = ax.errorbar(ma, ratio / limit, err / limit, fmt=marker, capsize=2,
                           label=f"R = {radius:g} (box {int(sel[0]['box'])}³): Ma* = {threshold:.2f}")
        ax.plot(grid, np.polyval(coef, grid**2) / limit, color=line[0].get_color(), lw=1)
        if np.isfinite(threshold):
            ax.axvline(threshold, color=line[0].get_color(), ls=":", lw=1)
    ax.axhspan(1 - LEVEL, 1 + LEVEL, color="0.9", zorder=0, label=f"±{LEVEL:.0%}")
    ax.set_xlabel("surface Mach number Ma = max|u_sq| / sqrt(5kT/3)")
    ax.set_ylabel("⟨e·U⟩ / U0, relative to its B1 → 0 limit")
    ax.set_title("neutral spherical squirmer, SRD+a, ρ = 10, h = 0.02", fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(OUT / "mach.png", dpi=130)
    print(f"wrote {OUT / 'mach.png'}")


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--radii", type=float, nargs="+", default=[3.0, 2.0], choices=sorted(BOX))
    p.add_argument("--B1", type=float, nargs="+", default=[0.1, 0.45, 1.0, 1.8, 2.5, 3.5])
    p.add_argument("--steps", type=int, default=4000, help="steps per run (more for B1 < 0.1)")
    p.add_argument("--discard", type=float, default=10.0, help="start-up time dropped (MPC units)")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--append", action="store_true", help="add the rows to an existing mach.csv")
    args = tables.parse_args(p, OUT)
    if not args.plot_only:
        sweep(args)
    analyse_and_plot(args.data)


if __name__ == "__main__":
    main()
