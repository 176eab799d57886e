"""The particles' kinetic temperature against the thermostat's cell estimator (docs/records/validation_fluid.md).

    python studies/viscosity_kinetic_temperature.py [--snapshots 1000]

For SRD and SRD+a, in a slit with and without the Poiseuille force and in a periodic box,
10 × 10 × 10 cells at density 10, 130°, dt 0.02, MBS thermostat: after 3000 steps, every
second step, (i) the kinetic temperature of the particles (run.record: kinetic_temperature,
Σ|v − u|² / 3(N − n_bins) with u the mean velocity of the particle's y layer in a slit and
the mean velocity in the periodic box) and (ii) the engine's cell estimator `temperature`
(relative velocities in the collision cells after the thermostat, ghosts included). Each
setup is a scene file run by `python -m engine run` (--out, default
results/viscosity_kinetic_temperature/: NAME.scene.yaml -> NAME.nc). Prints means ± standard
errors (successive snapshots are nearly independent: the thermostat redraws every cell's
energy).
"""

import argparse
import pathlib
import sys

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from studies.road import run_scene  # noqa: E402
from engine.scene import scene_from_dict  # noqa: E402

OUT = ROOT / "results" / "viscosity_kinetic_temperature"
SETUPS = [("srd+a", "slit", 0.016), ("srd+a", "slit", 0.0), ("srd+a", "none", 0.0),
          ("srd", "slit", 0.036), ("srd", "none", 0.0)]
EQUILIBRATION_STEPS = 3000


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--snapshots", type=int, default=1000)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--out", type=pathlib.Path, default=OUT, help="the folder of the scene and run files "
                        "(default: results/viscosity_kinetic_temperature/)")
    args = parser.parse_args()
    for collision, walls, force in SETUPS:
        scene = scene_from_dict({
            "box": [10, 10, 10], "walls": walls,
            "fluid": {"density": 10, "collision": collision, "angle": 130, "dt": 0.02, "kT": 1.0,
                      "thermostat": "mbs", "force": [force, 0.0, 0.0]},
            "run": {"steps": EQUILIBRATION_STEPS + 2 * args.snapshots, "seed": 5, "sample_every": 2,
                    "record": ["fluid", "kinetic_temperature"]},
        })
        name = f"{collision.replace('+', '')}_{walls}_force{force:g}_n{args.snapshots}"
        run, _ = run_scene(scene, args.out, name, threads=args.threads)
        after = run["time"].values > EQUILIBRATION_STEPS * scene.fluid.dt
        kinetic, cell = run["kinetic_temperature"].values[after], run["temperature"].values[after]
        root_n = np.sqrt(kinetic.size)
        print(f"{collision:6s} walls {walls:5s} force {force:5.3f}: kinetic {np.mean(kinetic):.5f} ± "
              f"{np.std(kinetic) / root_n:.5f}, cell estimator {np.mean(cell):.5f} ± {np.std(cell) / root_n:.5f}",
              flush=True)


if __name__ == "__main__":
    main()
