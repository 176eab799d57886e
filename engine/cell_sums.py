"""The sums over a cell's particles from which every collision rule is computed.

One pass over the particles (fluid and ghosts) of a cell gives 23 numbers; the collision
rule, its angular-momentum correction and the thermostat need nothing else. Ghost
particles therefore never have to be stored: they are added to the sums as they are drawn.

The sums of a block of cells live in one flat scratch array, sum k of cell j at
``k * stride + j``, so that the per-cell rule is a loop over j that vectorises.
"""

from numba import njit

# the 23 sums of a cell, with u the position in the cell and v the velocity
N = 0  # particle count
V = 1  # sum v: 1, 2, 3
U = 4  # sum u: 4, 5, 6
UU = 7  # sum u u^T: xx yy zz xy xz yz at 7..12
UV = 13  # sum u_a v_b, row-major (a, b) at 13..21
V2 = 22  # sum |v|^2
NSUMS = 23


@njit(cache=True, inline="always")
def add_particle(s, j, stride, u0, u1, u2, v0, v1, v2):
    """Add one particle (local position u, velocity v) to the sums of cell j."""
    s[N * stride + j] += 1.0
    s[(V + 0) * stride + j] += v0
    s[(V + 1) * stride + j] += v1
    s[(V + 2) * stride + j] += v2
    s[(U + 0) * stride + j] += u0
    s[(U + 1) * stride + j] += u1
    s[(U + 2) * stride + j] += u2
    s[(UU + 0) * stride + j] += u0 * u0
    s[(UU + 1) * stride + j] += u1 * u1
    s[(UU + 2) * stride + j] += u2 * u2
    s[(UU + 3) * stride + j] += u0 * u1
    s[(UU + 4) * stride + j] += u0 * u2
    s[(UU + 5) * stride + j] += u1 * u2
    s[(UV + 0) * stride + j] += u0 * v0
    s[(UV + 1) * stride + j] += u0 * v1
    s[(UV + 2) * stride + j] += u0 * v2
    s[(UV + 3) * stride + j] += u1 * v0
    s[(UV + 4) * stride + j] += u1 * v1
    s[(UV + 5) * stride + j] += u1 * v2
    s[(UV + 6) * stride + j] += u2 * v0
    s[(UV + 7) * stride + j] += u2 * v1
    s[(UV + 8) * stride + j] += u2 * v2
    s[V2 * stride + j] += v0 * v0 + v1 * v1 + v2 * v2
