"""Stability sweep 2: the MPC time step h — viscosity, self-diffusion and Schmidt number.

For each collision rule (srd, srd+a) and time step h, one periodic 16³ box of fluid at
density 10, α = 130°, with the thermostat, started with a shear wave v_x = A sin(k y):

* viscosity η from the wave's decay, A(t) = A0 exp(−η k² t/ρ) (an exact solution of the
  Navier–Stokes equation, so the amplitude does not matter except through heating, which the
  thermostat removes); compared with the plain-SRD formula (analysis.theory.srd_viscosity);
* self-diffusion D from the mean-square displacement along y and z (not along the flow),
  compared with the molecular-chaos formula (analysis.theory.srd_self_diffusion);
* the Schmidt number Sc = η/(ρ D) from the two measured values.

    python studies/stability_timestep.py                # run, write CSV + figure
    python studies/stability_timestep.py --plot-only
    python studies/stability_timestep.py --plot-only --data results/reference/stability   # from the stored CSV

Writes results/stability/timestep.csv and timestep.png. One thread (the machine is shared).
Each run is a scene file run by `python -m engine run` (results/stability/timestep_runs/): the
shear wave is the scene's fluid.shear_wave, its amplitude and the mean-square displacement
(every particle followed step by step, run.record: displacement) are recorded every step.
"""

import argparse
import math
import pathlib
import sys
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from analysis import stability  # noqa: E402
from analysis.theory import srd_self_diffusion, srd_viscosity  # noqa: E402
from studies import tables  # noqa: E402

OUT = ROOT / "results" / "stability"
L = 16
DENSITY = 10.0
ANGLE = 130.0
# Initial shear-wave amplitude: large, because the mode's own thermal fluctuation (rms
# sqrt(2kT/(N m)) = 0.007 here, correlated over the decay time) is what limits the fit; the
# wave is divergence free (no compression) and its shear rate A k = 0.2 is small against 1/h.
AMPLITUDE = 0.5
NOISE_FLOOR = 0.05  # the fit stops where A(t) falls below this (7 times the thermal rms)


def scene(collision, dt, seed, steps):
    """The periodic box with the initial shear wave (fluid.shear_wave), recording every step
    the wave's amplitude and the particles' mean-square displacement (run.record)."""
    from engine.scene import scene_from_dict

    return scene_from_dict({
        "box": [L, L, L], "walls": "none",
        "fluid": {"density": DENSITY, "collision": collision, "angle": ANGLE, "dt": dt, "thermostat": "mbs",
                  "shear_wave": {"amplitude": AMPLITUDE, "mode": 1}},
        "run": {"steps": steps, "seed": seed, "sample_every": 1, "record": ["shear_wave", "displacement"]}})


def measure(collision, dt, seed, steps):
    """(η, its error, D, its error, steps) of one run: shear-wave decay and transverse MSD,
    from the run file of `python -m engine run` (results/stability/timestep_runs/)."""
    from studies.road import run_scene

    k = 2.0 * math.pi / L
    # run at least until the wave has decayed to the noise floor, and long enough for the MSD
    decay_time = DENSITY / (srd_viscosity(DENSITY, ANGLE, dt) * (0.5 if collision == "srd+a" else 1.0) * k * k)
    steps = max(steps, int(2.0 * math.log(AMPLITUDE / NOISE_FLOOR) * decay_time / dt))
    run, _ = run_scene(scene(collision, dt, seed, steps), OUT / "timestep_runs",
                       f"{collision.replace('+', '')}_dt{dt:g}_s{seed}_steps{steps}")
    t = run["time"].values
    # the projection on sin(k y) at the end of each step: A = 2⟨v_x sin(k y)⟩
    amplitude = run["shear_wave_amplitude"].values
    msd = run["mean_square_displacement"].values[:, 1:].sum(axis=1)  # along y and z, not along the flow
    # skip the first 20 % of the decay: the kinetic stress needs a few free flights to build up
    start = int(np.nonzero(amplitude < 0.8 * AMPLITUDE)[0][0])
    rate, rate_err = stability.exponential_decay_rate(t[start:] - t[start], amplitude[start:], NOISE_FLOOR)
    eta = rate * DENSITY / (k * k)
    # D from the slope of the MSD over the second half of the run (after the velocity decorrelates)
    half = steps // 2
    slopes = np.diff(msd[half:]) / np.diff(t[half:])
    D = float(np.mean(slopes)) / 4.0  # two transverse directions
    blocks = np.array_split(slopes, 8)
    D_err = float(np.std([b.mean() for b in blocks], ddof=1) / math.sqrt(len(blocks))) / 4.0
    return eta, eta * rate_err / rate, D, D_err, steps


def sweep(args):
    import numba

    numba.set_num_threads(1)
    rows = []
    for collision in args.collisions:
        for dt in args.dt:
            for seed in range(1, args.seeds + 1):
                started = time.monotonic()
                eta, eta_err, D, D_err, steps = measure(collision, dt, seed, args.steps)
                eta_theory = float(srd_viscosity(DENSITY, ANGLE, dt))
                D_theory = float(srd_self_diffusion(DENSITY, ANGLE, dt))
                row = {"collision": collision, "dt": dt, "seed": seed, "steps": steps,
                       "mean_free_path": dt, "eta": eta, "eta_error": eta_err, "eta_srd_formula": eta_theory,
                       "D": D, "D_error": D_err, "D_srd_formula": D_theory,
                       "schmidt": stability.schmidt_number(eta, DENSITY, D),
                       "schmidt_srd_formula": stability.schmidt_number(eta_theory, DENSITY, D_theory),
                       "wall_s": round(time.monotonic() - started, 1)}
                rows.append(row)
                print("  ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}" for k, v in row.items()),
                      flush=True)
    tables.write_rows(OUT / "timestep.csv", rows)


def read_rows(data):
    return tables.read_rows(data / "timestep.csv", text=("collision",))


def seed_means(rows, key):
    """dt, mean and standard error over seeds of rows[key], one entry per dt."""
    dts = sorted({r["dt"] for r in rows})
    values = [[r[key] for r in rows if r["dt"] == dt] for dt in dts]
    means = np.array([np.mean(v) for v in values])
    errors = np.array([np.std(v, ddof=1) / math.sqrt(len(v)) if len(v) > 1 else np.nan for v in values])
    return np.array(dts), means, errors


def analyse_and_plot(data, sc_threshold):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = read_rows(data)
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.8))
    for collision, marker in (("srd", "o"), ("srd+a", "s")):
        sel = [r for r in rows if r["collision"] == collision]
        if not sel:
            continue
        dt, eta, eta_e = seed_means(sel, "eta")
        _, D, D_e = seed_means(sel, "D")
        eta_f = np.array([srd_viscosity(DENSITY, ANGLE, h) for h in dt])
        D_f = np.array([srd_self_diffusion(DENSITY, ANGLE, h) for h in dt])
        sc = eta / (DENSITY * D)
        sc_e = sc * np.hypot(eta_e / eta, D_e / D)
        axes[0].errorbar(dt, eta / eta_f - 1, eta_e / eta_f, fmt=marker, capsize=2, label=collision)
        axes[1].errorbar(dt, D / D_f - 1, D_e / D_f, fmt=marker, capsize=2, label=collision)
        axes[2].errorbar(dt, sc, sc_e, fmt=marker, capsize=2, label=f"{collision} (measured η, D)")
        for h, a, b, c in zip(dt, eta / eta_f - 1, D / D_f - 1, sc):
            print(f"{collision:6s} dt={h:<5g} eta/formula-1={a:+.3f}  D/formula-1={b:+.3f}  Sc={c:.2f}")
    grid = np.geomspace(min(r["dt"] for r in rows), max(r["dt"] for r in rows), 100)
    axes[2].plot(grid, [stability.schmidt_number(srd_viscosity(DENSITY, ANGLE, h), DENSITY,
                                                 srd_self_diffusion(DENSITY, ANGLE, h)) for h in grid],
                 "k-", lw=1, label="srd formulas")
    axes[2].axhline(sc_threshold, color="r", ls=":", label=f"warning: Sc < {sc_threshold:g}")
    for ax, label in zip(axes, ("η / η_SRD formula − 1", "D / D_molecular chaos − 1", "Sc = η / (ρ D)")):
        ax.set_xscale("log")
        ax.set_xlabel("time step h (= mean free path λ/a)")
        ax.set_ylabel(label)
        ax.legend(fontsize=8)
    axes[0].axhspan(-0.05, 0.05, color="0.9", zorder=0)
    axes[2].set_yscale("log")
    fig.suptitle(f"MPC fluid, ρ = {DENSITY:g}, α = {ANGLE:g}°, box {L}³, MBS thermostat", fontsize=9)
    fig.tight_layout()
    fig.savefig(OUT / "timestep.png", dpi=130)
    print(f"wrote {OUT / 'timestep.png'}")


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--collisions", nargs="+", default=["srd", "srd+a"], choices=["srd", "srd+a"])
    p.add_argument("--dt", type=float, nargs="+", default=[0.02, 0.05, 0.1, 0.2, 0.35, 0.5, 0.7, 1.0])
    p.add_argument("--seeds", type=int, default=3)
    p.add_argument("--steps", type=int, default=300, help="minimum steps per run")
    p.add_argument("--sc-threshold", type=float, default=5.0, help="drawn on the figure (engine/regimes.py)")
    args = tables.parse_args(p, OUT)
    if not args.plot_only:
        sweep(args)
    analyse_and_plot(args.data, args.sc_threshold)


if __name__ == "__main__":
    main()
