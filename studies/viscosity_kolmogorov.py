"""Viscosity of the MPC fluid from Kolmogorov flow (periodic box, no walls), SRD and SRD+a.

    python studies/viscosity_kolmogorov.py [CASE ...] [--threads 1] [--out DIR] [--seed 1]
    python studies/viscosity_kolmogorov.py --list

Every case is the paper's fluid (density 10, α = 130°, h = 0.02, MBS thermostat, kT = 1) in a
box 16 × Ly × 16 with the force f_x = A sin(2π y/Ly) (mode 1) and A chosen for a velocity
amplitude u ≈ 0.05 (0.1 in the linearity check). Two heights, Ly = 16 and 32, show the
wavenumber dependence of η. Each case prints η ± its block-averaging error and the references
(docs/theory.md): the SRD formula 41.17 and an independent Kolmogorov measurement 40.3 ± 0.2
for SRD; for SRD+a the independent Kolmogorov 17.59 ± 0.09, the paper's 17.8 and this engine's
Poiseuille value 18.49 ± 0.09 (docs/records/validation_fluid.md). Each run is a scene file
DIR/NAME_THERMOSTAT.scene.yaml run by `python -m engine run` into NAME_THERMOSTAT.nc
(studies.road.run_scene; DIR from --out, default results/viscosity; re-analyse with
``kolmogorov_viscosity(engine.io.read_run(path))``).

Run lengths: the noise of u is the thermal fluctuation of the forced mode, variance 2kT/(ρV)
per sample and correlation time τ_k = ρ/(η k²), so P particle-steps give a relative error of
about sqrt(4 kT τ_k/(P h u²)); the lengths below aim at 0.4-0.85 %.
"""

import argparse
import math
import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))

# name: (collision, Ly, target velocity amplitude u, steps, sample_every)
CASES = {
    "srda_ly16": ("srd+a", 16, 0.05, 300_000, 50),  # 0.4 % (estimate of the docstring)
    "srd_ly16": ("srd", 16, 0.05, 120_000, 50),  # 0.5 %
    "srda_ly32": ("srd+a", 32, 0.05, 200_000, 50),  # 0.85 %
    "srd_ly32": ("srd", 32, 0.05, 120_000, 50),  # 0.7 %
    "srda_ly16_u0.1": ("srd+a", 16, 0.10, 80_000, 50),  # 0.5 %; linearity: same η at twice the flow
}
DENSITY, ANGLE, DT, LX, LZ = 10.0, 130.0, 0.02, 16, 16
SRDA_ESTIMATE = 18.0  # only to choose A for the target u (η enters u = ρ A/(η k²))
REFERENCES = {
    "srd": "formula {formula:.4g}; independent Kolmogorov 40.3 ± 0.2",
    "srd+a": "independent Kolmogorov 17.59 ± 0.09; paper 17.8; this engine's Poiseuille 18.49 ± 0.09",
}


def scene_of(name, seed, thermostat="mbs", steps=None):
    from analysis.theory import srd_viscosity
    from engine.scene import scene_from_dict

    collision, ly, u, case_steps, every = CASES[name]
    steps = steps or case_steps
    eta = srd_viscosity(DENSITY, ANGLE, DT) if collision == "srd" else SRDA_ESTIMATE
    k = 2.0 * math.pi / ly
    amplitude = round(u * eta * k * k / DENSITY, 6)
    return scene_from_dict({
        "box": [LX, ly, LZ], "walls": "none",
        "fluid": {"density": DENSITY, "collision": collision, "angle": ANGLE, "dt": DT, "kT": 1.0,
                  "thermostat": thermostat, "kolmogorov": {"amplitude": amplitude, "mode": 1}},
        "run": {"steps": steps, "seed": seed, "sample_every": every},
    })


def measure(name, seed, out, threads, thermostat="mbs", steps=None):
    from analysis.theory import srd_viscosity
    from analysis.viscosity import kolmogorov_viscosity
    from studies.road import run_scene

    scene = scene_of(name, seed, thermostat, steps)
    run, cost = run_scene(scene, out, f"{name}_{thermostat}", threads)
    result = kolmogorov_viscosity(run)
    fl = scene.fluid
    temperature = run["temperature"].values[1:]  # the first sample is t = 0, before any collision
    print(f"{name}: thermostat {thermostat}; kT from {temperature[0]:.4f} to {temperature[-1]:.4f}")
    print(f"{name}: {result.summary()}")
    print(f"{name}: A = {fl.kolmogorov.amplitude}, box {list(scene.box)}, {cost['particles']} particles, "
          f"{scene.run.steps} steps, seed {seed}, {cost['wall_s']:.0f} s wall "
          f"({cost['ns_per_particle_step']:.0f} ns per particle-step, {cost['threads']} thread(s))")
    print(f"{name}: ETA = {result.viscosity:.4f} +- {result.viscosity_error:.4f}   references: "
          + REFERENCES[fl.collision].format(formula=srd_viscosity(fl.density, fl.angle, fl.dt)), flush=True)
    return result


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("cases", nargs="*", help="case names (default: all)")
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--out", default="results/viscosity", help="directory of the scene and run files")
    p.add_argument("--thermostat", choices=["mbs", "none"], default="mbs",
                   help="none: the fluid heats viscously (the script prints kT at start and end)")
    p.add_argument("--steps", type=int, default=None, help="override the case's run length")
    p.add_argument("--list", action="store_true", help="list the cases and exit")
    args = p.parse_args()
    if args.list:
        for name in CASES:
            print(name, CASES[name], scene_of(name, args.seed).fluid.kolmogorov)
        return
    unknown = [c for c in args.cases if c not in CASES]
    if unknown:
        p.error(f"unknown case(s) {unknown}; known: {list(CASES)}")
    for name in args.cases or list(CASES):
        measure(name, args.seed, args.out, args.threads, args.thermostat, args.steps)


if __name__ == "__main__":
    main()
