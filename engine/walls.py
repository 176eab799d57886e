"""No-slip slit walls at y = 0 and y = Ly (Lamura et al., Europhys. Lett. 56, 319 (2001)).

Two ingredients make the walls no-slip:

* bounce-back in the streaming step: a particle that crosses a wall within the step is
  put back at the crossing point with its velocity reversed, and streams on for the rest
  of the step;
* ghost particles in the collision step: the part of every cut cell that lies inside a
  wall is filled with virtual particles at the fluid's mean density with Maxwell-Boltzmann
  velocities of zero mean. Without them the cut cells average over fewer particles and the
  wall slips. Their positions matter for SRD+a (inertia tensor), so they are explicit
  points, drawn anew every step as a Poisson process of the fluid density in the wall
  region (expected count density x wall volume of the cell). Their velocity change is
  discarded: the wall is infinitely heavy. They exist only as terms of their cell's sums.

The fluid pass adds the ghosts of a block's cut cells in batches (`add_block_wall_ghosts`):
their Philox blocks and normals are drawn in vector loops, then added to each cell's sums in
the order of the one-cell path (`add_wall_ghosts`, which body cells use), bit for bit.
"""

import math
from collections import namedtuple

import numpy as np
from numba import njit, uint64

from . import rng
from .cell_sums import add_particle, add_rows
from .geometry import wall_part


@njit(cache=True, inline="always")
def bounce_back(x0, x1, x2, v0, v1, v2, h, f0, f2, ly):
    """Resolve a crossing of y = 0 or y = Ly during the step just streamed.

    (x, v) is the free-flight end point and velocity, from the start velocity v - f h (the
    force f lies in the x-z plane: a force along y is refused with walls, so the flight along
    y is straight). At the crossing time t*, from the straight flight along y, the velocity
    is reversed; the particle flies on for h - t*. Returns the new (x, v).
    """
    wall = 0.0 if x1 < 0.0 else ly
    y_start = x1 - v1 * h
    t_hit = (wall - y_start) / v1  # in [0, h]
    rest = h - t_hit
    # x and z: uniformly accelerated by f, reversed at t*
    a0 = v0 - f0 * h
    xh0 = x0 - a0 * h - 0.5 * f0 * h * h + a0 * t_hit + 0.5 * f0 * t_hit * t_hit
    vh0 = -(a0 + f0 * t_hit)
    a2 = v2 - f2 * h
    xh2 = x2 - a2 * h - 0.5 * f2 * h * h + a2 * t_hit + 0.5 * f2 * t_hit * t_hit
    vh2 = -(a2 + f2 * t_hit)
    y = wall - v1 * rest  # reversed along y
    # guard against round-off leaving the particle a hair outside
    if y < 0.0:
        y = 0.0
    elif y > ly:
        y = ly
    return (xh0 + vh0 * rest + 0.5 * f0 * rest * rest, y, xh2 + vh2 * rest + 0.5 * f2 * rest * rest,
            vh0 + f0 * rest, -v1, vh2 + f2 * rest)


GHOST_BATCH = rng.BATCH // 2  # ghosts of one batch: two Philox blocks each
# per ghost g of a batch, values[slot * GHOST_BATCH + g]: its local position u and standard
# normals w (outputs), the wall part of its layer (inputs), and whether all three normals
# came from the ziggurat's rectangle (1.0) or need its exact sampler (0.0)
_U0, _U1, _U2, _W0, _W1, _W2, _LO, _WIDTH, _OK = range(9)
_NSLOTS = 9

GhostScratch = namedtuple("GhostScratch", ["words", "index", "draw", "values", "count", "cells", "layers", "cols"])
GhostScratch.__doc__ = """Scratch of the batched wall ghosts: a batch of Philox blocks (`rng.blocks_at`)
with their counters (cell index, draw), the values of its ghosts, and per cut cell its ghost
count, cell number, y layer (the caller's, which walks the layers anyway: from the cell number
it takes two integer divisions) and column in the sums."""


@njit(cache=True)
def ghost_scratch(max_cells):
    """Scratch for batches of up to max_cells cut cells."""
    return GhostScratch(np.empty(4 * rng.BATCH, dtype=np.uint32), np.empty(rng.BATCH, dtype=np.int64),
                        np.empty(rng.BATCH, dtype=np.int64), np.empty(_NSLOTS * GHOST_BATCH),
                        np.empty(max_cells, dtype=np.int64), np.empty(max_cells, dtype=np.int64),
                        np.empty(max_cells, dtype=np.int64), np.empty(max_cells, dtype=np.int64))


@njit(cache=True, inline="always")
def _ghost_count(u, iy, shift_y, geom, density, wall_exp):
    """(count, u_lo, width) of a cut cell in layer iy from its first uniform: a Poisson number
    of ghosts, uniform in u_y in [u_lo, u_lo + width) (`geometry.wall_part`). Every cell of a
    layer has the same wall volume, so exp(-mean) (wall_exp) comes in per layer."""
    u_lo, u_hi = wall_part(iy, shift_y, geom)
    width = u_hi - u_lo
    if width <= 0.0:
        return 0, u_lo, width
    e = wall_exp[0] if iy == 0 else wall_exp[1]
    return rng.poisson_from_uniform(u, density * width, e), u_lo, width


@njit(cache=True, inline="always")
def _add_ghost(s, j, stride, r0, r1, r2, r3, q0, q1, u_lo, width, sd, seed, step, c, draw):
    """Add the ghost drawn from blocks draw (r) and draw + 1 (q) of cell c to column j: its
    position from three words of the first block, its velocity's three normals (ziggurat)
    from the first block's fourth word and two of the second's."""
    w0 = rng.normal_from_word(r3, seed, rng.WALL_GHOSTS, step, c, draw, 3)
    w1 = rng.normal_from_word(q0, seed, rng.WALL_GHOSTS, step, c, draw + 1, 0)
    w2 = rng.normal_from_word(q1, seed, rng.WALL_GHOSTS, step, c, draw + 1, 1)
    add_particle(s, j, stride, rng.unit_from_word(r0), u_lo + width * rng.unit_from_word(r1),
                 rng.unit_from_word(r2), sd * w0, sd * w1, sd * w2)


@njit(cache=True, fastmath={"contract"})
def add_wall_ghosts(s, j, stride, c, iy, shift_y, geom, density, kT, seed, step, wall_exp):
    """Add the ghost particles of cut cell c (layer iy) to the sums of column j.

    A Poisson(density x wall volume) number of points, uniform in the wall part of the cell,
    with Maxwell-Boltzmann velocities of zero mean: a Poisson process of the fluid density in
    the wall region. Positions are in the cell's local coordinates u in [0, 1)^3. Ghost g
    takes the blocks at draws 1 + 2g and 2 + 2g, after the count's block at draw 0; the
    batched `add_block_wall_ghosts` draws the same numbers.
    """
    u, _ = rng.uniform2(seed, rng.WALL_GHOSTS, step, c, 0)
    count, u_lo, width = _ghost_count(u, iy, shift_y, geom, density, wall_exp)
    sd = math.sqrt(kT)
    draw = 1
    for _ in range(count):
        r0, r1, r2, r3 = rng.words4(seed, rng.WALL_GHOSTS, step, c, draw)
        q0, q1, _, _ = rng.words4(seed, rng.WALL_GHOSTS, step, c, draw + 1)
        _add_ghost(s, j, stride, r0, r1, r2, r3, q0, q1, u_lo, width, sd, seed, step, c, draw)
        draw += 2


@njit(cache=True, fastmath={"contract"}, error_model="numpy")
def _ghosts_from_words(values, words, n):
    """Ghosts g < n of a batch from their blocks 2g and 2g + 1 (see `_add_ghost`): positions
    in the wall part and the normals' rectangle path; slot _OK says whether they are final."""
    GB = GHOST_BATCH
    for kk in range(uint64(0), uint64(n)):
        g = np.int64(kk)
        r0, r1, r2, r3 = rng.block_words(words, 2 * g)
        q0, q1, _, _ = rng.block_words(words, 2 * g + 1)
        w0, ok0 = rng.normal_rectangle(r3)
        w1, ok1 = rng.normal_rectangle(q0)
        w2, ok2 = rng.normal_rectangle(q1)
        values[_U0 * GB + g] = rng.unit_from_word(r0)
        values[_U1 * GB + g] = values[_LO * GB + g] + values[_WIDTH * GB + g] * rng.unit_from_word(r1)
        values[_U2 * GB + g] = rng.unit_from_word(r2)
        values[_W0 * GB + g] = w0
        values[_W1 * GB + g] = w1
        values[_W2 * GB + g] = w2
        values[_OK * GB + g] = 1.0 if ok0 & ok1 & ok2 else 0.0


@njit(cache=True)
def _finish_normals(values, words, index, draw, n, seed, step):
    """The exact ziggurat for the ~4 % of ghosts whose rectangle test left a normal undecided."""
    GB = GHOST_BATCH
    for g in range(n):
        if values[_OK * GB + g] == 0.0:
            c, d = index[2 * g], draw[2 * g]
            _, _, _, r3 = rng.block_words(words, 2 * g)
            q0, q1, _, _ = rng.block_words(words, 2 * g + 1)
            values[_W0 * GB + g] = rng.normal_from_word(r3, seed, rng.WALL_GHOSTS, step, c, d, 3)
            values[_W1 * GB + g] = rng.normal_from_word(q0, seed, rng.WALL_GHOSTS, step, c, d + 1, 0)
            values[_W2 * GB + g] = rng.normal_from_word(q1, seed, rng.WALL_GHOSTS, step, c, d + 1, 1)


@njit(cache=True, fastmath={"contract"}, error_model="numpy")
def add_block_wall_ghosts(s, stride, ncut, shift_y, geom, density, kT, seed, step, wall_exp, scratch):
    """`add_wall_ghosts` for the ncut cut cells scratch.cells[:ncut] (layers scratch.layers,
    columns scratch.cols), drawn in batches of vector loops: the same numbers, and within a cell the ghosts are added
    in the same order, so the sums are the same to the last bit.
    """
    if ncut == 0:
        return
    GB = GHOST_BATCH
    words, index, draw, values, count, cells, layers, cols = scratch
    for k in range(ncut):  # the count's block of every cut cell
        index[k] = cells[k]
        draw[k] = 0
    rng.blocks_at(words, seed, rng.WALL_GHOSTS, step, index, draw, ncut)
    for k in range(ncut):
        u = rng.unit_from_words(words[k], words[rng.BATCH + k])
        count[k], _, _ = _ghost_count(u, layers[k], shift_y, geom, density, wall_exp)
    sd = math.sqrt(kT)
    first = 0  # cut cells first .. k - 1 have their ghosts in the pending batch
    n = 0
    for k in range(ncut + 1):
        need = count[k] if k < ncut else 0
        if k == ncut or n + need > GB:
            rng.blocks_at(words, seed, rng.WALL_GHOSTS, step, index, draw, 2 * n)
            _ghosts_from_words(values, words, n)
            _finish_normals(values, words, index, draw, n, seed, step)
            g = 0
            for q in range(first, k):
                add_rows(s, cols[q], stride, values, GB, g, g + count[q], sd)
                g += count[q]
            first = k
            n = 0
        if k < ncut and need > GB:  # more ghosts than a batch holds: one at a time
            add_wall_ghosts(s, cols[k], stride, cells[k], layers[k], shift_y, geom,
                            density, kT, seed, step, wall_exp)
            first = k + 1
        elif k < ncut:
            u_lo, u_hi = wall_part(layers[k], shift_y, geom)
            for g in range(need):
                index[2 * n] = index[2 * n + 1] = cells[k]
                draw[2 * n] = 1 + 2 * g
                draw[2 * n + 1] = 2 + 2 * g
                values[_LO * GB + n] = u_lo
                values[_WIDTH * GB + n] = u_hi - u_lo
                n += 1


@njit(cache=True)
def layer_exp_minus_mean(shift_y, geom, density):
    """exp(-density x wall volume) of the bottom and top layers' cells (Poisson's p(0))."""
    lo0, hi0 = wall_part(0, shift_y, geom)
    lo1, hi1 = wall_part(geom.ncy - 1, shift_y, geom)
    return math.exp(-density * max(hi0 - lo0, 0.0)), math.exp(-density * max(hi1 - lo1, 0.0))
