"""Where the flight's time goes: `fluid_pass.fly_range` with its loops switched off one by one.

    python benchmarks/profile_flight.py [--box 64 64 64] [--walls] [--repeats 7]

One thread, wall ns per particle (median of `repeats`, alternating the rows, the state
restored before each), over every particle of the box after three steps:

    fly_range         the three loops of a batch: the vector flight, the scalar fix-up
                      (particles it could not fly exactly, bounce-back from bodies), the
                      histogram of the next cells
    no histogram      the first two
    vector loop       the first alone

The variants are made from the engine's own source (`source_variant.py`), so they stay the
engine's loops; the row without the histogram is checked to leave the engine's state (the
vector loop alone cannot: it leaves the particles it could not fly where they were).
"""

import argparse
import time
import warnings

import numba
import numpy as np

from engine import fluid_pass
from engine.bench import _scene
from engine.scene import scene_from_dict
from engine.simulation import Simulation
from source_variant import variant_module

NO_FIXUP = ("            if not vector or cell[i] < 0:", "            break\n            if not vector or cell[i] < 0:")
NO_HISTOGRAM = ("            counts[cell[i]] += 1", "            break")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--box", type=int, nargs=3, default=[64, 64, 64])
    ap.add_argument("--walls", action="store_true")
    ap.add_argument("--repeats", type=int, default=7)
    args = ap.parse_args()
    numba.set_num_threads(1)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sim = Simulation(scene_from_dict(_scene(tuple(args.box), args.walls)))
    for _ in range(3):
        sim.do_step()
    state, n = sim.state.copy(), sim.n_particles
    near = np.zeros(sim.geometry.ncells, dtype=np.bool_)
    flight = fluid_pass.Flight(np.zeros(sim.geometry.ncells, dtype=np.int32), np.zeros(n, dtype=np.int32))
    shift = np.array(sim._shift)
    rows = [("fly_range", fluid_pass.fly_range),
            ("no histogram", variant_module(fluid_pass, [NO_HISTOGRAM], __file__).fly_range),
            ("vector loop", variant_module(fluid_pass, [NO_FIXUP, NO_HISTOGRAM], __file__).fly_range)]

    def run(fly_range):
        p = state.copy()
        flight.counts[:] = 0
        t0 = time.perf_counter()
        fly_range(p, 0, n, near, sim.geometry, sim.params, shift, sim._pack, sim._transfer, 0, flight)
        return time.perf_counter() - t0, p

    _, reference = run(fluid_pass.fly_range)
    for name, f in rows:  # compiles each; the rows that keep the fix-up loop leave the engine's state
        if name != "vector loop" and not np.array_equal(run(f)[1], reference):
            raise SystemExit(f"{name}: not the engine's flight")
    results = {name: [] for name, _ in rows}
    for _ in range(args.repeats):
        for name, f in rows:
            results[name].append(run(f)[0] * 1e9 / n)
    print(f"box {args.box}, walls {args.walls}: {n} particles, 1 thread, wall ns per particle, "
          f"median of {args.repeats}")
    for name, _ in rows:
        print(f"  {name:14s} {np.median(results[name]):7.2f}")


if __name__ == "__main__":
    main()
