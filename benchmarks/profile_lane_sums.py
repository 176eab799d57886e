"""The cell sums with four cells in the lanes of a vector, against the engine's `block_sums`.

    NUMBA_SLP_VECTORIZE=1 python benchmarks/profile_lane_sums.py [--box 64 64 64] [--repeats 7]

The engine sums a cell's ≈ 10 particles in scalar registers, in order (`fluid_pass.block_sums`).
Summing four consecutive cells at once, one cell to a lane, keeps each cell's order, so the
sums are the same bits; the lanes are a vector. Two steps per group of four cells:

    tile fill   the four cells' particles copied into a scratch tile, particle k of lane l at
                k * 4 + l for each row (u = x - cell corner, v, and the profile's "above the
                bin edge" flag), zero past a lane's count (adding 0.0 changes no sum)
    lane sums   the 23 sums and the profile's 4, four lanes at a time, read from the tile

One thread, wall ns per particle (median of `repeats`, alternating): the engine's block_sums,
the lane version, and its tile fill alone; and whether the sums and the profile are the same
bits (checked on every cell).

numba has no vector types: the lane sums are written out as four scalars per sum (the source
is generated below), which LLVM's SLP vectoriser packs into vectors. numba switches SLP off by
default since 0.57 (numba PR #8852: miscompilations); `NUMBA_SLP_VECTORIZE=1` turns it on for
this process. Without it the lane sums stay scalar. Measured on 2026-12-24 (the performance
record): with SLP the lane sums take ≈ 1.5 ns, but the tile fill alone costs what the engine's
whole block_sums does, so the lanes are slower. The engine is unchanged.
"""

import argparse
import time
import warnings

import numba
import numpy as np
from numba import njit, uint64

from engine import fluid_pass
from engine.bench import _scene
from engine.cell_sums import N, NSUMS, U, UU, UV, V, V2
from engine.fluid_pass import cell_indices, next_cell, profile_bins
from engine.scene import scene_from_dict
from engine.simulation import Simulation

LANES = 4
KMAX = 64  # a lane's particles in the tile, at most (a cell with more is refused)
ROWS = 7  # u0 u1 u2 v0 v1 v2 up
H = NSUMS  # the profile's 4 sums (sum of up * v, sum of up) follow the 23 cell sums

# (tile rows read, [(sum, slot, expression)]) for each of the three loops: at most 9 running sums
# per loop, each a four-lane vector (9 of the 16 vector registers)
_LOOPS = [
    ([("w0", 3), ("w1", 4), ("w2", 5), ("up", 6)],
     [("a0", V + 0, "w0"), ("a1", V + 1, "w1"), ("a2", V + 2, "w2"), ("q2", V2, "w0 * w0 + w1 * w1 + w2 * w2"),
      ("h0", H + 0, "up * w0"), ("h1", H + 1, "up * w1"), ("h2", H + 2, "up * w2"), ("hn", H + 3, "up")]),
    ([("u0", 0), ("u1", 1), ("u2", 2)],
     [("b0", U + 0, "u0"), ("b1", U + 1, "u1"), ("b2", U + 2, "u2"), ("e00", UU + 0, "u0 * u0"),
      ("e11", UU + 1, "u1 * u1"), ("e22", UU + 2, "u2 * u2"), ("e01", UU + 3, "u0 * u1"),
      ("e02", UU + 4, "u0 * u2"), ("e12", UU + 5, "u1 * u2")]),
    ([("u0", 0), ("u1", 1), ("u2", 2), ("w0", 3), ("w1", 4), ("w2", 5)],
     [(f"m{a}{b}", UV + 3 * a + b, f"u{a} * w{b}") for a in range(3) for b in range(3)]),
]


def _lane_sums_source():
    """def lane_sums(tile, nmax, acc): the loops of _LOOPS, each sum as LANES scalars."""
    lines = ["def lane_sums(tile, nmax, acc):"]
    for rows, sums in _LOOPS:
        names = [r for r, _ in rows]
        for s, _, _ in sums:
            lines += [f"    {s}_{lane} = 0.0" for lane in range(LANES)]
        lines.append("    for k in range(uint64(0), uint64(nmax)):")
        lines.append(f"        b = k * uint64({LANES})")
        for r, row in rows:
            lines += [f"        {r}_{lane} = tile[uint64({row * KMAX * LANES + lane}) + b]" for lane in range(LANES)]
        for s, _, expr in sums:
            for lane in range(LANES):
                e = " ".join(f"{t}_{lane}" if t in names else t for t in expr.split())
                lines.append(f"        {s}_{lane} += {e}")
        for s, slot, _ in sums:
            lines += [f"    acc[{slot * LANES + lane}] = {s}_{lane}" for lane in range(LANES)]
    return "\n".join(lines)


_namespace = {"uint64": uint64}
exec(_lane_sums_source(), _namespace)
lane_sums = njit(inline="always", fastmath={"contract"}, error_model="numpy")(_namespace["lane_sums"])


@njit(fastmath={"contract"}, error_model="numpy")
def block_sums_lanes(p, cell_start, done, c_lo, nc, geom, s0, s1, s2, sums, profile, tile, acc, fill_only):
    """`fluid_pass.block_sums` (angular sums on), four cells at a time in the lanes."""
    B = fluid_pass.CELLS_PER_BLOCK
    nbins = profile.shape[0]
    walls_y = 1.0 if geom.walls else 0.0
    ix, iy, iz = cell_indices(c_lo, geom)
    row_lo = np.zeros(4)
    row_hi = np.zeros(4)
    corner = np.empty((3, LANES))
    edges = np.empty(LANES)
    starts = np.zeros(LANES, dtype=np.int64)
    counts = np.zeros(LANES, dtype=np.int64)
    for g in range(0, nc, LANES):
        ng = min(LANES, nc - g)
        jx, jy, jz = ix, iy, iz
        nmax = 0
        for lane in range(LANES):
            counts[lane] = 0
            if lane < ng:
                c = c_lo + g + lane
                starts[lane] = cell_start[c]
                counts[lane] = cell_start[c + 1] - cell_start[c]
                corner[0, lane] = jx + s0
                corner[1, lane] = jy - walls_y + s1
                corner[2, lane] = jz + s2
                edges[lane] = np.floor(corner[1, lane]) + 1.0
                jx, jy, jz = next_cell(jx, jy, jz, geom)
            nmax = max(nmax, counts[lane])
        if nmax > KMAX:
            raise ValueError("a cell holds more particles than the tile")
        for lane in range(LANES):
            for k in range(counts[lane]):
                i = starts[lane] + k
                y = p[1, i]
                tile[(0 * KMAX + k) * LANES + lane] = p[0, i] - corner[0, lane]
                tile[(1 * KMAX + k) * LANES + lane] = y - corner[1, lane]
                tile[(2 * KMAX + k) * LANES + lane] = p[2, i] - corner[2, lane]
                tile[(3 * KMAX + k) * LANES + lane] = p[3, i]
                tile[(4 * KMAX + k) * LANES + lane] = p[4, i]
                tile[(5 * KMAX + k) * LANES + lane] = p[5, i]
                tile[(6 * KMAX + k) * LANES + lane] = 1.0 if y >= edges[lane] else 0.0
            for k in range(counts[lane], nmax):
                for r in range(ROWS):
                    tile[(r * KMAX + k) * LANES + lane] = 0.0
        if not fill_only:
            lane_sums(tile, nmax, acc)
        for lane in range(ng):  # as block_sums does after each cell's loops, in cell order
            j = g + lane
            c = c_lo + j
            n = float(counts[lane])
            h0, h1, h2, hn = acc[(H + 0) * LANES + lane], acc[(H + 1) * LANES + lane], \
                acc[(H + 2) * LANES + lane], acc[(H + 3) * LANES + lane]
            row_lo[0] += acc[(V + 0) * LANES + lane] - h0
            row_lo[1] += acc[(V + 1) * LANES + lane] - h1
            row_lo[2] += acc[(V + 2) * LANES + lane] - h2
            row_lo[3] += n - hn
            row_hi[0] += h0
            row_hi[1] += h1
            row_hi[2] += h2
            row_hi[3] += hn
            sums[N * B + j] = 0.0 if done[c] else n
            for s in range(1, NSUMS):
                sums[s * B + j] = acc[s * LANES + lane]
            ix, iy, iz = next_cell(ix, iy, iz, geom)
            if ix == 0 or j == nc - 1:
                lo_bin, hi_bin = profile_bins(edges[lane], nbins, geom.walls)
                for k in range(4):
                    if lo_bin >= 0:
                        profile[lo_bin, k] += row_lo[k]
                    profile[hi_bin, k] += row_hi[k]
                    row_lo[k] = 0.0
                    row_hi[k] = 0.0


ENGINE, LANE, FILL = 0, 1, 2


@njit
def every_block(which, p, cell_start, done, geom, shift, profile, keep):
    """The sums of every block by `which`; keep (NSUMS, ncells), unless empty, gets them all."""
    B = fluid_pass.CELLS_PER_BLOCK
    sums = np.zeros(NSUMS * B)
    tile = np.zeros(ROWS * KMAX * LANES)
    acc = np.zeros((NSUMS + 4) * LANES)
    for c_lo in range(0, geom.ncells, B):
        nc = min(B, geom.ncells - c_lo)
        if which == ENGINE:
            fluid_pass.block_sums(p, cell_start, done, c_lo, nc, geom, shift[0], shift[1], shift[2], True, sums,
                                  profile)
        else:
            block_sums_lanes(p, cell_start, done, c_lo, nc, geom, shift[0], shift[1], shift[2], sums, profile,
                             tile, acc, which == FILL)
        if keep.shape[1] > 0:
            for s in range(NSUMS):
                for j in range(nc):
                    keep[s, c_lo + j] = sums[s * B + j]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--box", type=int, nargs=3, default=[64, 64, 64])
    ap.add_argument("--repeats", type=int, default=7)
    args = ap.parse_args()
    numba.set_num_threads(1)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sim = Simulation(scene_from_dict(_scene(tuple(args.box), False)))
    for _ in range(3):
        sim.do_step()
    geom, done, shift, n = sim.geometry, sim._body_cells_now.flags, sim._shift, sim.n_particles
    kept = {}
    for which in (ENGINE, LANE):
        keep = np.zeros((NSUMS, geom.ncells))
        profile = np.zeros_like(sim.profile_partial[0])
        every_block(which, sim.state, sim.cell_start, done, geom, shift, profile, keep)
        kept[which] = keep, profile
    same = all(np.array_equal(a.view(np.int64), b.view(np.int64)) for a, b in zip(kept[ENGINE], kept[LANE]))
    profile = np.zeros_like(sim.profile_partial[0])
    none = np.zeros((NSUMS, 0))
    times = {ENGINE: [], LANE: [], FILL: []}
    for _ in range(args.repeats):
        for which in times:
            t0 = time.perf_counter()
            every_block(which, sim.state, sim.cell_start, done, geom, shift, profile, none)
            times[which].append((time.perf_counter() - t0) * 1e9 / n)
    t = {w: float(np.median(v)) for w, v in times.items()}
    print(f"box {args.box}: {n} particles, SLP vectoriser {'on' if numba.config.SLP_VECTORIZE else 'OFF'}; "
          f"1 thread, wall ns per particle, median of {args.repeats}")
    print(f"  engine block_sums   {t[ENGINE]:7.2f}")
    print(f"  four cells in lanes {t[LANE]:7.2f}   (tile fill alone {t[FILL]:.2f}, so the lane sums "
          f"{t[LANE] - t[FILL]:.2f})")
    print(f"  the same bits: {same}")


if __name__ == "__main__":
    main()
