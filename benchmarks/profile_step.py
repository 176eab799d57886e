"""Where the time of one MPC step goes: CPU time per kernel, in ns per particle-step.

    python benchmarks/profile_step.py [--box 64 64 64] [--walls] [--steps 10] [--threads 1]

CPU time (time.process_time) rather than wall time, so that a single-threaded profile stays
meaningful on a shared machine; with more threads it sums over threads.
"""

import argparse
import time
import warnings

import numba
import numpy as np


def main():
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--box", type=int, nargs=3, default=[64, 64, 64])
    p.add_argument("--walls", action="store_true")
    p.add_argument("--collision", default="srd+a")
    p.add_argument("--thermostat", default="mbs")
    p.add_argument("--steps", type=int, default=10)
    p.add_argument("--threads", type=int, default=1)
    args = p.parse_args()
    numba.set_num_threads(args.threads)
    warnings.simplefilter("ignore")
    from engine import cells, collision, streaming
    from engine.bench import _scene
    from engine.simulation import Simulation

    sim = Simulation(_scene(args.box, args.walls, collision=args.collision, thermostat=args.thermostat))
    for _ in range(21):  # compile, and pass one reorder by cell
        sim.do_step()
    ncx, ncy, ncz = sim.grid.shape
    v3, m33, g4 = sim._no_bodies
    parts = {"grid shift": [], "stream + bin": [], "counting sort": [], "collide + thermostat": [],
             "reorder (amortised)": []}
    for _ in range(args.steps):
        t = [time.process_time()]
        shift = cells.grid_shift(sim.seed, sim.step)
        t.append(time.process_time())
        streaming.stream_and_bin(sim.x, sim.v, sim.dt, sim.force, sim.box, sim.walls, shift, ncx, ncy, ncz,
                                 sim.cell, sim.counts, sim.profile_partial, 0, v3, m33, v3, m33, v3, v3, g4,
                                 sim.transfer_stream)
        t.append(time.process_time())
        cells.build_cell_lists(sim.cell, sim.counts, sim.cell_start, sim.perm)
        t.append(time.process_time())
        collision.collide(sim.x, sim.v, sim.perm, sim.cell_start, shift, ncx, ncy, sim.box, sim.walls,
                          sim.angular, sim.thermostat, sim.cos_a, sim.sin_a, sim.density, sim.kT, sim.seed,
                          sim.step, False, sim.cell_e2, sim.cell_dof, sim.skip)
        t.append(time.process_time())
        sim._reorder_by_cell()
        t.append(time.process_time())
        sim.step += 1
        n = sim.n_particles
        for (name, values), a, b in zip(parts.items(), t[:-1], t[1:]):
            scale = 1.0 / 20.0 if name.startswith("reorder") else 1.0  # done every 20 steps in a run
            values.append(scale * (b - a) * 1e9 / n)
    total = 0.0
    print(f"box {args.box}, walls {args.walls}, {args.collision}, thermostat {args.thermostat}, "
          f"{sim.n_particles} particles, {args.threads} thread(s); CPU ns per particle-step (median of {args.steps})")
    for name, values in parts.items():
        m = float(np.median(values))
        total += m
        print(f"  {name:24s} {m:8.2f}")
    print(f"  {'total':24s} {total:8.2f}")


if __name__ == "__main__":
    main()
