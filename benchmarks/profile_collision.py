"""Why the collision costs what it does: its pieces timed alone, 1 thread, CPU time.

    python benchmarks/profile_collision.py [--box 64 64 64] [--repeats 7]

Prints ns per particle (per cell, for the per-cell random numbers) for
  - a flat read of every position and velocity (the memory floor of one pass),
  - the 23 collision sums of `cell_sums.add_particle`, in cell order with identity
    permutation (pure arithmetic), and as the engine runs it (one step after a reorder),
  - the collide kernel for SRD / SRD+a with and without the MBS thermostat,
  - the per-cell random numbers: one Philox block, the rotation axis, the Gamma draw,
  - the collide kernel (SRD+a + MBS) compiled with and without FMA contraction, timed
    alternately in the same process (the engine compiles it with fastmath={"contract"}).
"""

import argparse
import time
import warnings

import numba
import numpy as np
from numba import njit, prange

from engine import rng
from engine.cell_sums import NSUMS, add_particle, clear
from engine.collision import cell_corner, local_coordinate


@njit(cache=True, parallel=True)
def flat_read(x, v, out):
    n = x.shape[0]
    for b in prange((n + 16383) // 16384):
        s = 0.0
        for i in range(b * 16384, min(n, (b + 1) * 16384)):
            s += x[i, 0] + x[i, 1] + x[i, 2] + v[i, 0] + v[i, 1] + v[i, 2]
        out[b] = s


@njit(cache=True, parallel=True)
def cell_sums_only(x, v, perm, cell_start, shift, ncx, ncy, box, out):
    ncells = cell_start.shape[0] - 1
    for b in prange((ncells + 255) // 256):
        acc = np.empty(NSUMS)
        for c in range(b * 256, min(ncells, (b + 1) * 256)):
            clear(acc)
            k0, k1, k2 = cell_corner(c, ncx, ncy, shift, False)
            for k in range(cell_start[c], cell_start[c + 1]):
                i = perm[k]
                add_particle(acc, local_coordinate(x[i, 0], k0, box[0]),
                             local_coordinate(x[i, 1], k1, box[1]),
                             local_coordinate(x[i, 2], k2, box[2]), v[i, 0], v[i, 1], v[i, 2])
            out[c] = acc[22] + acc[7]


@njit(cache=True, parallel=True)
def philox_only(ncells, out):
    for c in prange(ncells):
        r0, r1, r2, r3 = rng.philox4x32(c, 5, 0, 0, 1, rng.ROTATION_AXIS)
        out[c] = r0 + r1


@njit(cache=True, parallel=True)
def axis_only(ncells, out):
    for c in prange(ncells):
        n0, n1, n2 = rng.unit_vector(1, rng.ROTATION_AXIS, 5, c, 0)
        out[c] = n0 + n1 + n2


@njit(cache=True, parallel=True)
def gamma_only(ncells, shape, out):
    for c in prange(ncells):
        out[c] = rng.gamma(shape, 1, rng.THERMOSTAT, 5, c, 0)


def cpu_ns(f, per, repeats, *args):
    f(*args)
    times = []
    for _ in range(repeats):
        t0 = time.process_time()
        f(*args)
        times.append(time.process_time() - t0)
    return 1e9 * float(np.median(times)) / per


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--box", type=int, nargs=3, default=[64, 64, 64])
    p.add_argument("--repeats", type=int, default=7)
    args = p.parse_args()
    numba.set_num_threads(1)
    warnings.simplefilter("ignore")
    from engine import cells, collision
    from engine.bench import _scene
    from engine.simulation import SORT_EVERY, Simulation

    sim = Simulation(_scene(args.box, False))
    while sim.step % SORT_EVERY != SORT_EVERY - 1:  # stop one step before a reorder...
        sim.do_step()
    sim.do_step()  # ...then take the step that reorders: the lists are one step old below
    n, ncells = sim.n_particles, sim.grid.ncells
    ncx, ncy, _ = sim.grid.shape
    shift = cells.grid_shift(sim.seed, sim.step - 1)
    out = np.zeros(max(ncells, n // 16384 + 1))
    r = args.repeats
    print(f"box {args.box}, {n} particles, {ncells} cells, 1 thread; CPU ns (median of {r})")
    print(f"  flat read of x and v                {cpu_ns(flat_read, n, r, sim.x, sim.v, out):7.1f} per particle")
    ident = np.arange(n, dtype=np.int32)
    even = np.linspace(0, n, ncells + 1).astype(np.int32)
    print(f"  cell sums, identity order           "
          f"{cpu_ns(cell_sums_only, n, r, sim.x, sim.v, ident, even, shift, ncx, ncy, sim.box, out):7.1f} per particle")
    # the engine's order: rebuild this step's lists on the reordered arrays
    from engine import streaming
    v3, m33, g4 = sim._no_bodies
    shift = cells.grid_shift(sim.seed, sim.step)
    streaming.stream_and_bin(sim.x, sim.v, sim.dt, sim.force, sim.box, sim.walls, shift, ncx, ncy,
                             sim.grid.shape[2], sim.cell, sim.counts, sim.profile_partial, 0, v3, m33, v3,
                             m33, v3, v3, g4, sim.transfer_stream)
    cells.build_cell_lists(sim.cell, sim.counts, sim.cell_start, sim.perm)
    print(f"  cell sums, engine order             "
          f"{cpu_ns(cell_sums_only, n, r, sim.x, sim.v, sim.perm, sim.cell_start, shift, ncx, ncy, sim.box, out):7.1f}"
          " per particle")
    for angular in (False, True):
        for thermostat in (False, True):
            args_c = (sim.x, sim.v, sim.perm, sim.cell_start, shift, ncx, ncy, sim.box, False, angular,
                      thermostat, sim.cos_a, sim.sin_a, sim.density, sim.kT, sim.seed, sim.step, False,
                      sim.cell_e2, sim.cell_dof, sim.skip)
            name = f"collide {'srd+a' if angular else 'srd'}{' + mbs' if thermostat else ''}"
            print(f"  {name:36s}{cpu_ns(collision.collide, n, r, *args_c):7.1f} per particle")
    print(f"  one Philox block (vectorised loop)  {cpu_ns(philox_only, ncells, r, ncells, out):7.1f} per cell")
    print(f"  rotation axis (unit_vector)         {cpu_ns(axis_only, ncells, r, ncells, out):7.1f} per cell")
    args_c = (sim.x, sim.v, sim.perm, sim.cell_start, shift, ncx, ncy, sim.box, False, True, True,
              sim.cos_a, sim.sin_a, sim.density, sim.kT, sim.seed, sim.step, False, sim.cell_e2,
              sim.cell_dof, sim.skip)
    variants = {"without FMA contraction": njit(parallel=True)(collision.collide.py_func),
                "with FMA contraction": njit(parallel=True, fastmath={"contract"})(collision.collide.py_func)}
    v0 = sim.v.copy()
    ab = {name: [] for name in variants}
    for repeat in range(r + 1):
        for name, kernel in variants.items():
            sim.v[:] = v0
            t0 = time.process_time()
            kernel(*args_c)
            if repeat:  # the first round compiles
                ab[name].append(1e9 * (time.process_time() - t0) / n)
    for name, values in ab.items():
        print(f"  collide srd+a + mbs, {name:24s}{float(np.median(values)):7.1f} per particle")
    shape = 1.5 * (sim.density - 1.0)
    print(f"  MBS Gamma draw, shape {shape:4.1f}          {cpu_ns(gamma_only, ncells, r, ncells, shape, out):7.1f} per cell")


if __name__ == "__main__":
    main()
