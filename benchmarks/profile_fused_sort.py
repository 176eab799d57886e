"""What fusing the counting sort into the fluid pass would save: the engine's sort-then-pass
against a pass that gathers each block's particles itself, timed side by side on one state.

    python benchmarks/profile_fused_sort.py [--box 64 64 64] [--walls] [--threads 1 2] [--repeats 7]

Both start from the same flown, binned, unsorted particles (the state between the engine's
pass and its sort) and end in the same flown, binned state one step later, bit for bit (checked):

    sort, then pass   the engine: `cells.sort_by_cell` moves every row into the cell order
                      (a scatter to memory), then `fluid_pass.collide_stream_bin` reads and
                      writes them again
    fused, by row     the engine's sort of the particles' numbers only, a permutation (one int64
                      per particle); the pass gathers a block's particles into the new buffer
                      just before its sums, so its sums, rules, collision and flight read them
                      from cache (one trip to memory per row, not two); row by row
    fused, by particle  the same, the six rows of a particle gathered together

Wall ns per particle-step, median of `repeats` alternating the rows. The fused pass is a
prototype (periodic and slit fluid, no bodies: the body cells, collided before the pass, would
need their particles gathered first); the engine is unchanged. Measured on 2026-12-24 (the
performance record): slower than the engine's sort-then-pass, in cache and from memory.
"""

import argparse
import time
import warnings

import numba
import numpy as np
from numba import njit, prange, uint64

from engine import cells, fluid_pass, walls
from engine.bench import _scene
from engine.cell_sums import NSUMS
from engine.collision import NRULE, block_rules
from engine.scene import scene_from_dict
from engine.simulation import Simulation
from engine.walls import ghost_scratch


@njit(cache=False, parallel=True)
def fused_pass(src, p, perm, cell_start, binning, geom, fluid, what, bodies, out, by_row):
    for t in prange(binning.counts.shape[0]):
        _fused_range(t, src, p, perm, cell_start, binning, geom, fluid, what, bodies, out, by_row)


@njit(cache=False, fastmath={"contract"}, error_model="numpy")
def _fused_range(t, src, p, perm, cell_start, binning, geom, fluid, what, bodies, out, by_row):
    """`fluid_pass._pass_range` with each block's particles gathered from src into p first:
    row by row (by_row), or the six rows of a particle together."""
    ncells = geom.ncells
    nchunks = out.profile.shape[0]
    nranges = binning.counts.shape[0]
    s0, s1, s2 = what.shift[0], what.shift[1], what.shift[2]
    B = fluid_pass.CELLS_PER_BLOCK
    sums = np.empty(NSUMS * B)
    rules = np.empty(NRULE * B)
    redo = np.empty(B, dtype=np.uint32)
    ghosts = ghost_scratch(B)
    flight = fluid_pass.Flight(binning.counts[t], binning.cell)
    rows = src.shape[0]
    ch_lo, ch_hi = fluid_pass.range_chunks(t, nranges, nchunks)
    for ch in range(ch_lo, ch_hi):
        c_chunk_lo, c_chunk_hi = fluid_pass.chunk_cells(ch, ncells)
        for c_lo in range(c_chunk_lo, c_chunk_hi, B):
            nc = min(B, c_chunk_hi - c_lo)
            lo = uint64(cell_start[c_lo])
            hi = uint64(cell_start[c_lo + nc])
            if by_row:
                for r in range(rows):
                    for k in range(lo, hi):
                        p[r, k] = src[r, perm[0, k]]
            else:
                for k in range(lo, hi):
                    i = perm[0, k]
                    for r in range(rows):
                        p[r, k] = src[r, i]
            fluid_pass.block_sums(p, cell_start, bodies.done, c_lo, nc, geom, s0, s1, s2, fluid.angular, sums,
                                  out.profile[ch])
            if geom.walls:
                fluid_pass.block_wall_ghosts(cell_start, bodies.done, c_lo, nc, geom, s1, fluid, what.step,
                                             what.wall_exp, sums, ghosts)
            block_rules(sums, rules, redo, nc, c_lo, what.step, fluid)
            fluid_pass.block_collide_fly(p, cell_start, c_lo, nc, geom, fluid, what, bodies, out, ch, sums, rules,
                                         flight)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--box", type=int, nargs=3, default=[64, 64, 64])
    ap.add_argument("--walls", action="store_true")
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--repeats", type=int, default=7)
    args = ap.parse_args()
    for threads in args.threads:
        numba.set_num_threads(threads)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            sim = Simulation(scene_from_dict(_scene(tuple(args.box), args.walls)))
        for _ in range(3):
            sim.do_step()
        # the state between a pass and its sort: flown and binned into the next grid (this_shift)
        this_shift = cells.grid_shift(sim.seed, sim.step + 1)
        sim._run_pass(this_shift, True, True, False)
        unsorted, cell, counts = sim.state.copy(), sim.binning.cell.copy(), sim.binning.counts.copy()
        bounds = sim._range_bounds()
        next_shift = cells.grid_shift(sim.seed, sim.step + 2)
        wall_exp = np.array(walls.layer_exp_minus_mean(this_shift[1], sim.geometry, sim.density)) if args.walls \
            else np.ones(2)
        what = fluid_pass.PassStep(sim.step + 1, this_shift, next_shift, wall_exp, True, True, False)
        bodies = fluid_pass.BodyCellFlags(sim._body_cells_now.flags, sim._body_cells_next.flags, sim._pack)
        n = sim.n_particles
        src = np.empty_like(unsorted)
        dst = np.empty_like(unsorted)
        # the permutation is the engine's own sort of the particles' numbers: perm[0, k] = the
        # particle that goes to place k
        numbers = np.arange(n, dtype=np.int64).reshape(1, n)
        perm = np.empty((1, n), dtype=np.int64)
        start = np.zeros_like(sim.cell_start)

        def restore():
            src[:] = unsorted
            sim.binning.cell[:] = cell
            sim.binning.counts[:] = counts
            sim.profile_partial[:] = 0.0

        def out():
            return fluid_pass.PassSums(sim.profile_partial, sim._momentum_partial, sim._heat_partial, sim._transfer)

        def engine():
            restore()
            t0 = time.perf_counter()
            cells.sort_by_cell(src, dst, bounds, sim.binning, start)
            fluid_pass.collide_stream_bin(dst, start, sim.binning, sim.geometry, sim.params, what, bodies, out())
            return time.perf_counter() - t0

        def fused(by_row):
            def run():
                restore()
                t0 = time.perf_counter()
                cells.sort_by_cell(numbers, perm, bounds, sim.binning, start)
                fused_pass(src, dst, perm, start, sim.binning, sim.geometry, sim.params, what, bodies, out(), by_row)
                return time.perf_counter() - t0
            return run

        rows = {"sort, then pass": engine, "fused, by row": fused(True), "fused, by particle": fused(False)}
        ends = []
        for name, f in rows.items():  # compile, and check that every row ends in the engine's state
            f()
            ends.append((dst.copy(), sim.binning.cell.copy(), sim.binning.counts.copy(), sim.profile_partial.copy()))
            if not all(np.array_equal(a, b) for a, b in zip(ends[0], ends[-1])):
                raise SystemExit(f"{name}: does not end in the engine's state")
        times = {name: [] for name in rows}
        for _ in range(args.repeats):  # alternate, so that drifts of a shared machine hit every row
            for name, f in rows.items():
                times[name].append(f() * 1e9 / n)
        print(f"box {args.box}, walls {args.walls}, {threads} thread(s): {n} particles, wall ns per particle-step, "
              f"median of {args.repeats}; every row ends in the engine's state (checked)")
        base = np.median(times["sort, then pass"])
        for name in rows:
            t = np.median(times[name])
            print(f"  {name:20s} {t:7.2f}   ({t / base:.3f}x)")


if __name__ == "__main__":
    main()
