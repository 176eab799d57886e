"""The box, decided once: its lengths, the collision-cell grid, and what is periodic.

One `Geometry` value is built from the scene and passed to every kernel that needs to know
where things are: streaming (periodic wrap, slit walls), the cell index of a position,
the corner of a cell, the wall ghosts of cut cells and the coupling to bodies (minimum
image). It is a named tuple of plain numbers, so numba compiles its fields as scalars.

Cells are cubes of side a = 1. Every step the whole grid is shifted by a vector s drawn
uniformly in [0, 1)^3 (Ihle & Kroll's remedy for the broken Galilean invariance when the
mean free path is short); a particle at r lies in the cell floor(r - s). Positions are kept
in the current grid's frame, [s, L + s) along periodic axes, so that no cell straddles a
periodic face (`cell_of`, `wrap_into`). A periodic direction
of length L has L layers and wraps. Along y a slit (walls at y = 0 and y = Ly) has Ly + 1
layers: layer j covers [j - 1 + s_y, j + s_y), so the first and last layers are cut by the
walls. Cell numbers run x fastest: c = (iz * ncy + iy) * ncx + ix.
"""

import math
from collections import namedtuple

import numpy as np
from numba import njit

from .intrinsics import trunc

Geometry = namedtuple("Geometry", ["lx", "ly", "lz", "ncx", "ncy", "ncz", "ncells", "walls"])
Geometry.__doc__ = """Box lengths (lx, ly, lz), cell grid (ncx, ncy, ncz), ncells, and walls (a slit
normal to y) or not (periodic in y)."""


def make_geometry(box, walls):
    """The Geometry of a box (side lengths in cells) with or without slit walls."""
    lx, ly, lz = (float(b) for b in box)
    ncx, ncy, ncz = int(lx), int(ly) + 1 if walls else int(ly), int(lz)
    return Geometry(lx, ly, lz, ncx, ncy, ncz, ncx * ncy * ncz, bool(walls))


def box_lengths(geom):
    return np.array([geom.lx, geom.ly, geom.lz])


@njit(cache=True, inline="always")
def wrap(xa, length):
    """Periodic image in [0, L); a particle never flies a whole box length in one step."""
    if xa >= length:
        xa -= length
        if xa >= length:  # only for absurd velocities; keeps the result right regardless
            xa -= length * math.floor(xa / length)
    elif xa < 0.0:
        xa += length
        if xa < 0.0:
            xa -= length * math.floor(xa / length)
        if xa >= length:  # -1e-17 + L rounds to L
            xa = 0.0
    return xa


@njit(cache=True, inline="always")
def nearest(d, length, periodic):
    """Minimum image of a separation d along an axis of length L (unchanged if not periodic)."""
    if periodic:
        if d > 0.5 * length:
            d -= length
        elif d < -0.5 * length:
            d += length
    return d


def minimum_image(separation, box, periodic):
    """Nearest periodic image of separation vectors (..., 3) in a box (3,) that is periodic
    along the axes where periodic (3,) is true; a new float64 array. The one copy for numpy
    code (the scene checks, the bodies' inside test, the analysis); kernels use `nearest`."""
    separation = np.array(separation, dtype=np.float64)
    box = np.asarray(box, dtype=np.float64)
    periodic = np.asarray(periodic, dtype=bool)
    shift = np.where(periodic, box * np.round(separation / np.where(periodic, box, 1.0)), 0.0)
    return separation - shift


@njit(cache=True, inline="always")
def wrap_into(xa, origin, length):
    """Periodic image in [origin, origin + L)."""
    return wrap(xa - origin, length) + origin


@njit(cache=True, inline="always")
def _index(w, n):
    """The integer part of w in [0, n], clamped to n - 1 (w == n only by rounding or at a
    wall), as a float: cell numbers are formed in float arithmetic (exact below 2^53), which
    AVX2 vector loops have and 64-bit integer multiplication they do not."""
    i = trunc(w)
    return n - 1.0 if i >= n else i


@njit(cache=True, inline="always")
def cell_of(x0, x1, x2, s0, s1, s2, geom):
    """Cell number (int32) of a position kept in the frame of the grid shifted by s.

    Positions along periodic axes are kept in [s, L + s) (`wrap_into`), so that a cell is
    never split by the periodic face and x - s needs no image; along a slit's y they lie in
    [0, Ly] and layer j covers [j - 1 + s_y, j + s_y).
    """
    ncx, ncy = float(geom.ncx), float(geom.ncy)
    ix = _index(x0 - s0, ncx)
    iz = _index(x2 - s2, float(geom.ncz))
    if geom.walls:
        iy = _index(x1 - s1 + 1.0, ncy)
    else:
        iy = _index(x1 - s1, ncy)
    return np.int32((iz * ncy + iy) * ncx + ix)


@njit(cache=True, inline="always")
def cell_of_box_position(x0, x1, x2, s0, s1, s2, geom):
    """Cell number of a position given anywhere (periodic axes wrapped first)."""
    if not geom.walls:
        x1 = wrap_into(x1, s1, geom.ly)
    return cell_of(wrap_into(x0, s0, geom.lx), x1, wrap_into(x2, s2, geom.lz), s0, s1, s2, geom)


@njit(cache=True, inline="always")
def cell_layer(c, geom):
    """The y layer of cell c."""
    return (c // geom.ncx) % geom.ncy


@njit(cache=True, inline="always")
def cell_corner(c, s0, s1, s2, geom):
    """Lower corner of cell c of the shifted grid (slit layer j starts at j - 1 + s_y)."""
    ix = c % geom.ncx
    iy = (c // geom.ncx) % geom.ncy
    iz = c // (geom.ncx * geom.ncy)
    y0 = iy - 1 + s1 if geom.walls else iy + s1
    return ix + s0, y0, iz + s2


@njit(cache=True, inline="always")
def wall_fraction(iy, shift_y, geom):
    """Fraction of cell layer iy (covering [iy - 1 + s_y, iy + s_y)) that lies inside a wall."""
    lo = iy - 1 + shift_y
    inside = min(lo + 1.0, geom.ly) - max(lo, 0.0)
    if inside < 0.0:
        inside = 0.0
    return 1.0 - inside


@njit(cache=True, inline="always")
def wall_part(iy, shift_y, geom):
    """The wall part of layer iy in local coordinates, u_y in [lo, hi); hi <= lo if none.

    Below y = 0 it is [0, -bottom), above y = Ly it is [Ly - bottom, 1), bottom = iy - 1 + s_y.
    """
    bottom = iy - 1 + shift_y
    if bottom < 0.0:
        return 0.0, min(1.0, -bottom)
    return max(0.0, geom.ly - bottom), 1.0


@njit(cache=True, inline="always")
def is_cut_layer(iy, geom):
    """Only the first and last layers of a slit are cut by its walls."""
    return geom.walls and (iy == 0 or iy == geom.ncy - 1)
