"""Stability sweep 5: how fast the fluid warms with the thermostat off (`thermostat: none`).

The MPC collision (SRD and SRD+a) conserves kinetic energy exactly, so a periodic fluid alone
keeps its temperature to rounding; what heats (or cools) it is what feeds energy in or
exchanges it with a bath: the squirming surface, a body's bounce-back and ghost particles
(drawn at kT, so they also act as a local bath), the body force on the fluid, and the walls'
bounce-back and virtual particles (drawn at kT). Scenes, all with `thermostat: none`, SRD+a at
the paper's fluid (ρ = 10, α = 130°, h = 0.02, kT = 1):

* fluid: a periodic 16³ box, nothing else: plain SRD (the control: conserves energy) and
  SRD+a (two seeds);
* squirmer: config/scenes/squirmer.yaml shrunk, bz = 4, bx = 2 in 18³, B1 = 0.05 (as the
  paper) and B1 = 0.2, β = 0; B1 = 0.2 also with plain SRD; passive: the same with B1 = 0;
* slit: config/scenes/slit_poiseuille.yaml (20 × 10 × 10, g = 0.005), and g = 0.02 (also srd).

Two temperatures, sampled every 10 steps (run.record: fluid, kinetic_temperature): the cell
estimator the thermostat would control (Σ|v − v_cell|² / Σ3(N_c − 1); flow does not bias it,
but it fluctuates by ~1e-3 as particles regroup into cells), and the kinetic temperature
⟨|v − u|²⟩/3 about the mean flow (the profile u(y), bins of one cell in y, in a slit; the mean
velocity in a periodic box), which for an isolated fluid is conserved exactly and so shows the
energy exchange with little noise. Each scene is a scene file run by `python -m engine run`
(results/stability/thermostat_runs/NAME.scene.yaml -> NAME.nc). The drift rate is the slope of a straight line through the
kinetic temperature after the first DISCARD time units, its error from 8 block slopes.

    python studies/stability_thermostat.py                # ~2.5 min (one thread, shared machine)
    python studies/stability_thermostat.py --plot-only
    python studies/stability_thermostat.py --plot-only --data results/reference/stability   # from the stored CSVs

Writes results/stability/thermostat.csv (rates), thermostat_traces.csv and thermostat.png.
"""

import argparse
import math
import pathlib
import re
import sys
import warnings

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from studies import tables  # noqa: E402

OUT = ROOT / "results" / "stability"
FLUID = {"density": 10, "collision": "srd+a", "angle": 130, "dt": 0.02, "kT": 1.0, "thermostat": "none"}
SAMPLE_EVERY = 10
DISCARD = 2.0  # time units before the fit (the bodies start at rest, the slit flow from zero)


def _body(B1, L):
    return {"bz": 4.0, "bx": 2.0, "B1": B1, "beta": 0.0, "position": [L / 2] * 3, "orientation": [1, 0, 1]}


def scenes(steps):
    run = {"steps": steps, "seed": 7, "sample_every": SAMPLE_EVERY, "record": ["fluid", "kinetic_temperature"]}
    srd = {**FLUID, "collision": "srd"}
    periodic = {"walls": "none", "fluid": FLUID, "run": run}
    slit = {"box": [20, 10, 10], "walls": "slit", "run": run}
    return {
        "fluid 16³, srd": {**periodic, "box": [16] * 3, "fluid": srd},
        "fluid 16³, srd+a": {**periodic, "box": [16] * 3},
        "fluid 16³, srd+a, seed 8": {**periodic, "box": [16] * 3, "run": {**run, "seed": 8}},
        "passive spheroid 4×2 in 18³": {**periodic, "box": [18] * 3, "bodies": [_body(0.0, 18)]},
        "squirmer B1 = 0.05 in 18³": {**periodic, "box": [18] * 3, "bodies": [_body(0.05, 18)]},
        "squirmer B1 = 0.2 in 18³": {**periodic, "box": [18] * 3, "bodies": [_body(0.2, 18)]},
        "squirmer B1 = 0.2 in 18³, srd": {**periodic, "box": [18] * 3, "bodies": [_body(0.2, 18)], "fluid": srd},
        "slit g = 0.005 (slit_poiseuille)": {**slit, "fluid": {**FLUID, "force": [0.005, 0, 0]}},
        "slit g = 0.02": {**slit, "fluid": {**FLUID, "force": [0.02, 0, 0]}},
        "slit g = 0.02, srd": {**slit, "fluid": {**srd, "force": [0.02, 0, 0]}},
    }


def trace(name, scene_dict):
    """(times, cell kT, kinetic kT) every SAMPLE_EVERY steps of one run, and its wall seconds:
    the scene run by `python -m engine run` (studies.road.run_scene), its samples read from
    the run file (the t = 0 state left out: no collision has measured the cell kT there)."""
    from studies.road import run_scene
    from engine.scene import scene_from_dict

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # "thermostat none ... heats up" is what is measured here
        scene = scene_from_dict(scene_dict)
    run, cost = run_scene(scene, OUT / "thermostat_runs", file_name(name))
    return (run["time"].values[1:], run["temperature"].values[1:], run["kinetic_temperature"].values[1:],
            cost["first_step_s"] + cost["wall_s"])


def file_name(name):
    """A scene's name as a file name: 'fluid 16³, srd+a' -> 'fluid_16_srd_a'."""
    return re.sub(r"[^A-Za-z0-9.]+", "_", name).strip("_")


def drift(t, kT, lag=1.0):
    """(rate, its error, intercept, random-walk diffusivity D_T) of kT(t) after DISCARD.

    kT(t) is a straight line plus a random walk (SRD+a does not conserve energy collision by
    collision): D_T = var[kT(t + lag) − kT(t)] / lag from the increments, and the rate from a
    least-squares line, whose error for a random walk of duration T is sqrt(D_T / T) (the
    independent-noise formula would claim far too much).
    """
    keep = t >= DISCARD
    t, kT = t[keep], kT[keep]
    slope, intercept = np.polyfit(t, kT, 1)
    k = max(1, int(round(lag / (t[1] - t[0]))))
    increments = kT[k:] - kT[:-k] - slope * (t[k:] - t[:-k])
    diffusivity = float(np.var(increments) / (t[k] - t[0]))
    duration = t[-1] - t[0]
    noise = float(np.std(kT - (slope * t + intercept)))  # white-noise floor for rules that conserve energy
    error = max(math.sqrt(diffusivity / duration), noise * math.sqrt(12.0 / t.size) / duration)
    return float(slope), error, float(intercept), diffusivity


def sweep(steps):
    import numba

    numba.set_num_threads(1)
    rates, traces = [], []
    for name, scene_dict in scenes(steps).items():
        t, cell_kT, kT, wall = trace(name, scene_dict)
        rate, error, intercept, diffusivity = drift(t, kT)
        rates.append(dict(scene=name, steps=steps, duration=float(t[-1]), kT_start=float(kT[0]), kT_end=float(kT[-1]),
                          rate_per_time=rate, rate_error=error, intercept=intercept, diffusivity=diffusivity,
                          rms_change_per_100=math.sqrt(100 * diffusivity), wall_s=round(wall, 1)))
        traces += [dict(scene=name, time=a, kT=b, cell_kT=c) for a, b, c in zip(t, kT, cell_kT)]
        print(f"{name:34s} dkT/dt = {rate:+.2e} ± {error:.1e} per time unit; random walk D_T = {diffusivity:.2e} "
              f"(rms {math.sqrt(100 * diffusivity):.3f} per 100 time units); kT {kT[0]:.5f} -> {kT[-1]:.5f}; {wall:.0f} s",
              flush=True)
    tables.write_rows(OUT / "thermostat.csv", rates)
    tables.write_rows(OUT / "thermostat_traces.csv", traces)


def read(path):
    return tables.read_rows(path, text=("scene",))


def plot(data):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rates = {r["scene"]: r for r in read(data / "thermostat.csv")}
    traces = read(data / "thermostat_traces.csv")
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for name, r in rates.items():
        sel = [row for row in traces if row["scene"] == name]
        t = np.array([row["time"] for row in sel])
        line, = ax.plot(t, [row["kT"] - 1.0 for row in sel], lw=0.8, ls="-" if "srd+a" in name or ", srd" not in name else "-.",
                        label=f"{name}: {r['rate_per_time']:+.1e} ± {r['rate_error']:.0e} /time")
        fit = t >= DISCARD
        ax.plot(t[fit], r["intercept"] + r["rate_per_time"] * t[fit] - 1.0, color=line.get_color(), ls="--", lw=0.8)
    ax.set_xlabel("time (MPC units; h = 0.02)")
    ax.set_ylabel("kinetic temperature ⟨|v − u|²⟩/3 − 1")
    ax.axhline(0.0, color="0.5", lw=0.5)
    ax.legend(fontsize=6.5)
    ax.set_title(f"thermostat: none — SRD+a unless “srd”, ρ = 10, α = 130°; dashed: linear fit after t = {DISCARD:g}", fontsize=9)
    fig.tight_layout()
    fig.savefig(OUT / "thermostat.png", dpi=130)
    print(f"wrote {OUT / 'thermostat.png'}")


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--steps", type=int, default=1000, help="steps per scene (time = 0.02 * steps)")
    args = tables.parse_args(p, OUT)
    if not args.plot_only:
        sweep(args.steps)
    plot(args.data)


if __name__ == "__main__":
    main()
