"""The random grid shift of a step, and the counting sort that keeps particles in cell order.

The particles are stored in the cell order of the current step's shifted grid (the grid
itself: `geometry`). The fluid pass counts, per thread range of particles, how many of them
land in each cell of the next grid (`counts[t, c]`); `sort_by_cell` turns the counts into
the next grid's cell starts and moves every particle there. The sort is stable: the
particles of a cell keep their relative order, so the result is one permutation whatever
the number of ranges, and a run does not depend on the thread count.
"""

import numpy as np
from numba import njit, prange, uint64

from . import rng
from .geometry import cell_of, wrap_into


@njit(cache=True)
def grid_shift(seed, step):
    """The random grid shift of a step, uniform in [0, 1)^3."""
    s = np.empty(3)
    s[0], s[1] = rng.uniform2(seed, rng.GRID_SHIFT, step, 0, 0)
    s[2], _ = rng.uniform2(seed, rng.GRID_SHIFT, step, 0, 1)
    return s


@njit(cache=True, parallel=True)
def into_grid_frame(p, geom, shift, bounds, counts):
    """Wrap positions p[:, 0:3] (anywhere) into the frame of the grid shifted by `shift`, and
    count them: counts[t, c] = how many particles bounds[t] .. bounds[t + 1] - 1 lie in cell c."""
    s0, s1, s2 = shift[0], shift[1], shift[2]
    for t in prange(counts.shape[0]):
        for i in range(bounds[t], bounds[t + 1]):
            p[i, 0] = wrap_into(p[i, 0], s0, geom.lx)
            if not geom.walls:
                p[i, 1] = wrap_into(p[i, 1], s1, geom.ly)
            p[i, 2] = wrap_into(p[i, 2], s2, geom.lz)
            counts[t, cell_of(p[i, 0], p[i, 1], p[i, 2], s0, s1, s2, geom)] += 1


@njit(cache=True, parallel=True)
def sort_by_cell(src, dst, bounds, counts, cell_start, geom, shift):
    """Move the particles of src (n, 6: position, velocity; a 7th column, a tag, goes along) into dst in the cell order of the
    grid shifted by `shift` (positions already in its frame).

    bounds[t] .. bounds[t + 1] are the particles that range t counted into counts[t]; on
    exit cell_start[c] .. cell_start[c + 1] are the particles of cell c in dst, and counts
    is zero again.
    """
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
    s0, s1, s2 = shift[0], shift[1], shift[2]
    columns = src.shape[1]  # 6, or 7 with a particle tag (Simulation(track_particles=True))
    for t in prange(nranges):
        for i in range(uint64(bounds[t]), uint64(bounds[t + 1])):
            c = cell_of(src[i, 0], src[i, 1], src[i, 2], s0, s1, s2, geom)
            k = counts[t, c]
            counts[t, c] = k + 1
            for a in range(6):
                dst[k, a] = src[i, a]
            if columns > 6:
                dst[k, 6] = src[i, 6]
    for t in prange(nranges):
        counts[t, :] = 0
