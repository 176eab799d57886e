"""The random grid shift of a step, and the counting sort that keeps particles in cell order.

The particles are stored in the cell order of the current step's shifted grid (the grid
itself: `geometry`). The fluid pass bins them into the next grid (`Binning`): each
particle's cell there, and per thread range of particles how many land in each cell;
`sort_by_cell` turns the counts into the next grid's cell starts and moves every particle
there. The sort is stable: the particles of a cell keep their relative order, so the result
is one permutation whatever the number of ranges, and a run does not depend on the thread
count.
"""

from collections import namedtuple

import numpy as np
from numba import njit, prange, uint64

from . import rng
from .geometry import cell_of, wrap_into

Binning = namedtuple("Binning", ["counts", "cell"])
Binning.__doc__ = """The particles binned into a grid: cell[i] (int32), the cell of particle i there, and
counts[t, c] (int32), how many particles of thread range t it holds (the counting sort's
histogram, zero between sorts)."""

MOVE_BATCH = 4096  # particles whose destinations are found before their rows are moved


def make_binning(nranges, ncells, n):
    return Binning(np.zeros((nranges, ncells), dtype=np.int32), np.zeros(n, dtype=np.int32))


@njit(cache=True)
def grid_shift(seed, step):
    """The random grid shift of a step, uniform in [0, 1)^3."""
    s = np.empty(3)
    s[0], s[1] = rng.uniform2(seed, rng.GRID_SHIFT, step, 0, 0)
    s[2], _ = rng.uniform2(seed, rng.GRID_SHIFT, step, 0, 1)
    return s


@njit(cache=True, parallel=True)
def into_grid_frame(p, geom, shift, bounds, binning):
    """Wrap positions p[0:3] (anywhere) into the frame of the grid shifted by `shift` and bin
    them there (`Binning`; range t: particles bounds[t] .. bounds[t + 1] - 1)."""
    s0, s1, s2 = shift[0], shift[1], shift[2]
    counts, cell = binning.counts, binning.cell
    for t in prange(counts.shape[0]):
        for i in range(bounds[t], bounds[t + 1]):
            p[0, i] = wrap_into(p[0, i], s0, geom.lx)
            if not geom.walls:
                p[1, i] = wrap_into(p[1, i], s1, geom.ly)
            p[2, i] = wrap_into(p[2, i], s2, geom.lz)
            c = cell_of(p[0, i], p[1, i], p[2, i], s0, s1, s2, geom)
            cell[i] = c
            counts[t, c] += 1


@njit(cache=True, parallel=True)
def sort_by_cell(src, dst, bounds, binning, cell_start):
    """Move the particles of src (6, n: position and velocity rows; a 7th row, a tag, goes
    along) into dst in the cell order of the grid they are binned into (`Binning`: range t
    holds particles bounds[t] .. bounds[t + 1] - 1).

    On exit cell_start[c] .. cell_start[c + 1] are the particles of cell c in dst, and the
    counts are zero again. Per batch of MOVE_BATCH particles, the destinations first (the
    running counts are a serial chain), then each row moved as one stream.
    """
    counts, cell = binning.counts, binning.cell
    nranges, ncells = counts.shape
    # exclusive prefix over (cell, range): range t of cell c starts after all earlier cells
    # and after ranges < t of the same cell
    total = 0
    for c in range(ncells):
        cell_start[c] = total
        for t in range(nranges):
            k = counts[t, c]
            counts[t, c] = total
            total += k
    cell_start[ncells] = total
    rows = src.shape[0]  # 6, or 7 with a particle tag (Simulation(track_particles=True))
    for t in prange(nranges):
        dest = np.empty(MOVE_BATCH, dtype=np.int64)
        for a in range(bounds[t], bounds[t + 1], MOVE_BATCH):
            ua = uint64(a)
            ub = uint64(min(bounds[t + 1], a + MOVE_BATCH))
            for i in range(ua, ub):
                c = cell[i]
                k = counts[t, c]
                counts[t, c] = k + 1
                dest[i - ua] = k
            for r in range(rows):
                for i in range(ua, ub):
                    dst[r, dest[i - ua]] = src[r, i]
    for t in prange(nranges):
        counts[t, :] = 0
