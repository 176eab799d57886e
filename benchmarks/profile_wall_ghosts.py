"""Where the wall ghosts' time goes: `walls.add_block_wall_ghosts` with its later stages switched off.

    python benchmarks/profile_wall_ghosts.py [--box 48 7 48] [--shift 0.5] [--calls 2000]

One thread, the first 128 cut cells of the slit's grid (one block's worth), the grid shifted by
`shift` along y, density 10; the same call repeated. Variants of the kernel, made from its
source text with the stages after a point removed (the script stops if that text has
changed), each row adding one stage:

    count blocks        the Philox block of every cut cell's ghost count
    + counts            the counts (Poisson inversion of each cell's wall volume)
    + batch fill        the counters of every ghost's two blocks
    + ghost blocks      those blocks (`rng.blocks_at`)
    + positions, normals  positions and the ziggurat's rectangle, a vector loop
    + exact normals     the exact sampler for the undecided few (a scan of the batch)
    + sums              the ghosts added to their cells' 23 sums (`cell_sums.add_rows`)

A benchmark, not a run: the variants give wrong sums by design.
"""

import argparse
import math
import time

import numpy as np
from numba import njit

STAGES = ["count blocks", "+ counts", "+ batch fill", "+ ghost blocks", "+ positions, normals", "+ exact normals",
          "+ sums"]
from source_variant import variant_module  # benchmarks/source_variant.py (scripts run from their folder)


def _variant_module():
    """engine/walls.py with a `mode` argument: the stages after stage `mode` are skipped."""
    from engine import walls

    edits = [
        ("def add_block_wall_ghosts(s, stride, ncut, shift_y, geom, density, kT, seed, step, wall_exp, scratch):",
         "def add_block_wall_ghosts(s, stride, ncut, shift_y, geom, density, kT, seed, step, wall_exp, scratch, mode):"),
        ("    rng.blocks_at(words, seed, rng.WALL_GHOSTS, step, index, draw, ncut)\n    for k in range(ncut):",
         "    rng.blocks_at(words, seed, rng.WALL_GHOSTS, step, index, draw, ncut)\n    if mode == 0:\n"
         "        return\n    for k in range(ncut):"),
        ("        elif k < ncut:\n", "        elif k < ncut and mode >= 2:\n"),
        ("            rng.blocks_at(words, seed, rng.WALL_GHOSTS, step, index, draw, 2 * n)\n",
         "            if mode >= 3:\n                rng.blocks_at(words, seed, rng.WALL_GHOSTS, step, index, draw, 2 * n)\n"),
        ("            _ghosts_from_words(values, words, n)\n",
         "            if mode >= 4:\n                _ghosts_from_words(values, words, n)\n"),
        ("            _finish_normals(values, words, index, draw, n, seed, step)\n",
         "            if mode >= 5:\n                _finish_normals(values, words, index, draw, n, seed, step)\n"),
        ("                add_rows(s, cols[q], stride, values, GB, g, g + count[q], sd)\n",
         "                if mode >= 6:\n                    add_rows(s, cols[q], stride, values, GB, g, g + count[q], sd)\n"),
    ]
    return variant_module(walls, edits, "profile_wall_ghosts")


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--box", type=int, nargs=3, default=[48, 7, 48])
    p.add_argument("--shift", type=float, default=0.5)
    p.add_argument("--calls", type=int, default=2000)
    args = p.parse_args()
    import numba

    numba.set_num_threads(1)
    from engine.cell_sums import NSUMS
    from engine.geometry import make_geometry, wall_fraction

    walls = _variant_module()
    geom = make_geometry(tuple(args.box), True)
    density, B = 10.0, 128
    wall_exp = np.array([math.exp(-density * wall_fraction(0, args.shift, geom)),
                         math.exp(-density * wall_fraction(geom.ncy - 1, args.shift, geom))])
    cut = np.array([c for c in range(geom.ncells) if (c // geom.ncx) % geom.ncy in (0, geom.ncy - 1)][:B])
    scratch = walls.ghost_scratch(B)
    scratch.cells[:len(cut)] = cut
    scratch.layers[:len(cut)] = (cut // geom.ncx) % geom.ncy
    scratch.cols[:len(cut)] = np.arange(len(cut))
    sums = np.zeros(NSUMS * B)
    kernel = walls.add_block_wall_ghosts

    @njit
    def repeat(n, mode, sums, ncut, shift, geom, wall_exp, scratch):
        for step in range(n):
            kernel(sums, B, ncut, shift, geom, density, 1.0, np.uint32(11), step, wall_exp, scratch, mode)

    def calls(n, mode):
        repeat(n, mode, sums, len(cut), args.shift, geom, wall_exp, scratch)

    ghosts = 0.0
    for step in range(100):  # the mean number of ghosts per call
        sums[:] = 0.0
        walls.add_block_wall_ghosts(sums, B, len(cut), args.shift, geom, density, 1.0, np.uint32(11), step,
                                    wall_exp, scratch, len(STAGES) - 1)
        ghosts += sums[:B].sum() / 100
    print(f"box {args.box}, shift {args.shift}: {len(cut)} cut cells, {ghosts:.0f} ghosts per call; "
          f"1 thread, best of 5 x {args.calls} calls")
    for mode, name in enumerate(STAGES):
        calls(1, mode)
        best = min(_timed(calls, args.calls, mode) for _ in range(5))
        print(f"  {name:22s} {1e9 * best / args.calls / ghosts:6.1f} ns per ghost "
              f"{1e9 * best / args.calls / len(cut):7.1f} ns per cut cell")


def _timed(f, n, mode):
    t0 = time.perf_counter()
    f(n, mode)
    return time.perf_counter() - t0


if __name__ == "__main__":
    main()
