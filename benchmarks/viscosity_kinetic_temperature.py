"""The particles' kinetic temperature against the thermostat's cell estimator (docs/records/validation_fluid.md).

    python benchmarks/viscosity_kinetic_temperature.py [--snapshots 1000]

For SRD and SRD+a, in a slit with and without the Poiseuille force and in a periodic box,
10 × 10 × 10 cells at density 10, 130°, dt 0.02, MBS thermostat: after 3000 steps, every
second step, (i) kT from the particles, sum |v − u_bin|² / (3 (N − nbins)) with u_bin the mean
velocity of the particle's y bin, and (ii) the engine's `temperature()` (relative velocities
in the collision cells after the thermostat, ghosts included). Prints means ± standard errors
(successive snapshots are nearly independent: the thermostat redraws every cell's energy).
"""

import argparse

import numba
import numpy as np

from engine.scene import scene_from_dict
from engine.simulation import Simulation

SETUPS = [("srd+a", "slit", 0.016), ("srd+a", "slit", 0.0), ("srd+a", "none", 0.0),
          ("srd", "slit", 0.036), ("srd", "none", 0.0)]


def kinetic_temperature(sim):
    nbins = int(sim.box[1])
    b = np.minimum(sim.x[:, 1].astype(np.int64), nbins - 1)
    count = np.bincount(b, minlength=nbins)
    total = 0.0
    for a in range(3):
        mean = np.bincount(b, weights=sim.v[:, a], minlength=nbins) / count
        total += np.sum((sim.v[:, a] - mean[b]) ** 2)
    return total / (3.0 * (sim.n_particles - nbins))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--snapshots", type=int, default=1000)
    parser.add_argument("--threads", type=int, default=1)
    args = parser.parse_args()
    numba.set_num_threads(args.threads)
    for collision, walls, force in SETUPS:
        scene = scene_from_dict({
            "box": [10, 10, 10], "walls": walls,
            "fluid": {"density": 10, "collision": collision, "angle": 130, "dt": 0.02, "kT": 1.0,
                      "thermostat": "mbs", "force": [force, 0.0, 0.0]},
            "run": {"steps": 1, "seed": 5, "sample_every": 1},
        })
        sim = Simulation(scene)
        for _ in range(3000):
            sim.do_step()
        kinetic, cell = [], []
        for _ in range(args.snapshots):
            sim.do_step()
            sim.do_step(sample=True)
            kinetic.append(kinetic_temperature(sim))
            cell.append(sim.temperature())
        root_n = np.sqrt(args.snapshots)
        print(f"{collision:6s} walls {walls:5s} force {force:5.3f}: kinetic {np.mean(kinetic):.5f} ± "
              f"{np.std(kinetic) / root_n:.5f}, cell estimator {np.mean(cell):.5f} ± {np.std(cell) / root_n:.5f}",
              flush=True)


if __name__ == "__main__":
    main()
