"""The collision-cell grid: random grid shift, cell indices, and the counting sort by cell.

Cells are cubes of side a = 1. Every step the whole grid is shifted by a vector s drawn
uniformly in [0, 1)^3 (Ihle & Kroll's remedy for the broken Galilean invariance when the
mean free path is short). A particle at r lies in the cell floor(r - s).

Along y a slit (walls at y = 0 and y = Ly) has Ly + 1 cell layers: layer j covers
[j - 1 + s_y, j + s_y), so the first and last layers are cut by the walls. A periodic
direction of length L has L layers and wraps.

Cell numbers run x fastest: c = (iz * ncy + iy) * ncx + ix.

The sort is a stable counting sort. Particles are split into `nranges` contiguous index
ranges (one per thread); each range counts its own histogram, so no two threads write
the same counter, and because the sort is stable the result is the same permutation
for any number of ranges: the run does not depend on the thread count.
"""

import math

import numpy as np
from numba import njit, prange

from . import rng


CHUNK = 16384  # particles per fixed work chunk; thread ranges are whole chunks


@njit(cache=True, inline="always")
def index_range(t, nranges, n):
    """Particles [lo, hi) of range t: whole chunks, so that a chunk never has two owners."""
    nchunks = (n + CHUNK - 1) // CHUNK
    lo = min(n, (t * nchunks // nranges) * CHUNK)
    hi = min(n, ((t + 1) * nchunks // nranges) * CHUNK)
    return lo, hi


class CellGrid:
    """Shape of the cell grid of a box (integers in cells) with or without slit walls."""

    def __init__(self, box, walls):
        self.box = np.asarray(box, dtype=np.float64)
        self.walls = bool(walls)
        lx, ly, lz = (int(b) for b in box)
        self.shape = (lx, ly + 1 if self.walls else ly, lz)  # (ncx, ncy, ncz)
        self.ncells = self.shape[0] * self.shape[1] * self.shape[2]


@njit(cache=True)
def grid_shift(seed, step):
    """The random grid shift of a step, uniform in [0, 1)^3."""
    s = np.empty(3)
    s[0], s[1] = rng.uniform2(seed, rng.GRID_SHIFT, step, 0, 0)
    s[2], _ = rng.uniform2(seed, rng.GRID_SHIFT, step, 0, 1)
    return s


@njit(cache=True, inline="always")
def cell_of(x0, x1, x2, s, ncx, ncy, ncz, walls):
    """Cell number of a position under the grid shift s."""
    # x in [0, L) and s in [0, 1): x - s + 1 > 0, so truncation is the floor, and the only
    # periodic image needed is layer -1 -> L - 1
    ix = int(x0 - s[0] + 1.0) - 1
    if ix < 0:
        ix += ncx
    elif ix >= ncx:  # x just below L rounds up when 1 is added
        ix -= ncx
    iz = int(x2 - s[2] + 1.0) - 1
    if iz < 0:
        iz += ncz
    elif iz >= ncz:
        iz -= ncz
    iy = int(x1 - s[1] + 1.0)  # layer j covers [j - 1 + s, j + s)
    if walls:
        if iy >= ncy:  # y == Ly exactly with s == 0
            iy = ncy - 1
    else:
        iy -= 1
        if iy < 0:
            iy += ncy
        elif iy >= ncy:
            iy -= ncy
    return (iz * ncy + iy) * ncx + ix


@njit(cache=True, parallel=True)
def build_cell_lists(cell, counts, cell_start, perm):
    """Stable counting sort: perm lists the particles of cell c in cell_start[c]:cell_start[c+1].

    `counts` (nranges, ncells) holds each index range's histogram on entry (filled by the
    binning pass) and is zeroed on exit, ready for the next step.
    """
    n = cell.shape[0]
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
    for t in prange(nranges):
        lo, hi = index_range(t, nranges, n)
        for i in range(lo, hi):
            c = cell[i]
            k = counts[t, c]
            perm[k] = i
            counts[t, c] = k + 1
    for t in prange(nranges):
        counts[t, :] = 0


@njit(cache=True, parallel=True)
def gather(perm, src, dst):
    """dst[k] = src[perm[k]]: rows into cell order, so that cells are contiguous in memory."""
    for k in prange(perm.shape[0]):
        i = perm[k]
        dst[k, 0] = src[i, 0]
        dst[k, 1] = src[i, 1]
        dst[k, 2] = src[i, 2]
