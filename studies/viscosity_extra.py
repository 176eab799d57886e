"""Extra Poiseuille runs behind docs/records/validation_fluid.md: the wall slip's dependence on the
slit width and on the mean free path, and SRD+a's viscosity in a wider slit and with another seed.

    python studies/viscosity_extra.py [CASE ...] [--out DIR] [--threads N]

Each case is a scene file DIR/CASE.scene.yaml (default results/viscosity) run by `python -m
engine run` into DIR/CASE.nc (studies.road.run_scene) and analysed with
analysis.viscosity.poiseuille_viscosity; one summary line per case.
Without CASE names all run, cheapest first (about 4e9 particle-steps in all).
"""

import argparse
import math
import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))

from analysis.theory import srd_viscosity  # noqa: E402
from analysis.viscosity import poiseuille_viscosity  # noqa: E402
from studies.road import run_scene  # noqa: E402
from engine.scene import scene_from_dict  # noqa: E402

# name: (box, collision, density, angle, dt, force g, steps, sample_every, seed)
CASES = {
    # kinetic regime: mean free path 0.5 a, about 60 % of eta kinetic
    "srd_n10_a130_dt0.5": ((10, 10, 10), "srd", 10, 130, 0.5, 0.0035, 16000, 2, 12),
    # the wall velocity relative to v_max should halve when Ly doubles (a fixed slip length)
    "srd_n5_a130_dt0.1_ly20": ((10, 20, 10), "srd", 5, 130, 0.1, 0.00175, 40000, 10, 12),
    # SRD+a at the paper's parameters: another seed, and a slit twice as wide
    "srda_n10_a130_dt0.02_seed12": ((10, 10, 10), "srd+a", 10, 130, 0.02, 0.016, 100000, 50, 12),
    "srda_n10_a130_dt0.02_ly20": ((10, 20, 10), "srd+a", 10, 130, 0.02, 0.004, 120000, 50, 12),
}


def scene_of(name):
    box, collision, density, angle, dt, force, steps, every, seed = CASES[name]
    return scene_from_dict({
        "box": list(box), "walls": "slit",
        "fluid": {"density": density, "collision": collision, "angle": angle, "dt": dt, "kT": 1.0,
                  "thermostat": "mbs", "force": [force, 0.0, 0.0]},
        "run": {"steps": steps, "seed": seed, "sample_every": every},
    })


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("cases", nargs="*", metavar="CASE", help=f"any of {', '.join(CASES)}")
    parser.add_argument("--out", default="results/viscosity")
    parser.add_argument("--threads", type=int, default=1)
    args = parser.parse_args()
    unknown = [name for name in args.cases if name not in CASES]
    if unknown:
        parser.error(f"unknown case(s) {unknown}; choose from {list(CASES)}")
    for name in args.cases or list(CASES):
        scene = scene_of(name)
        run, cost = run_scene(scene, args.out, name, args.threads)
        result = poiseuille_viscosity(run)
        fl = scene.fluid
        theory = srd_viscosity(fl.density, fl.angle, fl.dt) if fl.collision == "srd" else math.nan
        print(f"{name}: {result.summary()} | SRD theory {theory:.4g} | {cost['wall_s']:.0f} s, "
              f"{cost['ns_per_particle_step']:.0f} ns per particle-step", flush=True)


if __name__ == "__main__":
    main()
