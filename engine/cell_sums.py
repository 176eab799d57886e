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


@njit(cache=True, fastmath={"contract"}, error_model="numpy")
def add_rows(s, j, stride, rows, width, lo, hi, scale):
    """Add particles lo .. hi - 1 of `rows` to the sums of cell j, in order: particle k has the
    local position (rows[k], rows[width + k], rows[2 width + k]) and the velocity `scale` times
    (rows[3 width + k], rows[4 width + k], rows[5 width + k]).

    The same sums as `add_particle` for each row in turn, bit for bit, but held in registers
    over the rows, in three groups of at most nine (more do not fit the vector registers).
    """
    if hi <= lo:
        return
    n = s[N * stride + j]
    a0, a1, a2 = s[(V + 0) * stride + j], s[(V + 1) * stride + j], s[(V + 2) * stride + j]
    b0, b1, b2 = s[(U + 0) * stride + j], s[(U + 1) * stride + j], s[(U + 2) * stride + j]
    q2 = s[V2 * stride + j]
    for k in range(lo, hi):
        u0, u1, u2 = rows[k], rows[width + k], rows[2 * width + k]
        v0, v1, v2 = scale * rows[3 * width + k], scale * rows[4 * width + k], scale * rows[5 * width + k]
        n += 1.0
        a0 += v0
        a1 += v1
        a2 += v2
        b0 += u0
        b1 += u1
        b2 += u2
        q2 += v0 * v0 + v1 * v1 + v2 * v2
    s[N * stride + j] = n
    s[(V + 0) * stride + j], s[(V + 1) * stride + j], s[(V + 2) * stride + j] = a0, a1, a2
    s[(U + 0) * stride + j], s[(U + 1) * stride + j], s[(U + 2) * stride + j] = b0, b1, b2
    s[V2 * stride + j] = q2
    e00, e11, e22 = s[(UU + 0) * stride + j], s[(UU + 1) * stride + j], s[(UU + 2) * stride + j]
    e01, e02, e12 = s[(UU + 3) * stride + j], s[(UU + 4) * stride + j], s[(UU + 5) * stride + j]
    for k in range(lo, hi):
        u0, u1, u2 = rows[k], rows[width + k], rows[2 * width + k]
        e00 += u0 * u0
        e11 += u1 * u1
        e22 += u2 * u2
        e01 += u0 * u1
        e02 += u0 * u2
        e12 += u1 * u2
    s[(UU + 0) * stride + j], s[(UU + 1) * stride + j], s[(UU + 2) * stride + j] = e00, e11, e22
    s[(UU + 3) * stride + j], s[(UU + 4) * stride + j], s[(UU + 5) * stride + j] = e01, e02, e12
    m00, m01, m02 = s[(UV + 0) * stride + j], s[(UV + 1) * stride + j], s[(UV + 2) * stride + j]
    m10, m11, m12 = s[(UV + 3) * stride + j], s[(UV + 4) * stride + j], s[(UV + 5) * stride + j]
    m20, m21, m22 = s[(UV + 6) * stride + j], s[(UV + 7) * stride + j], s[(UV + 8) * stride + j]
    for k in range(lo, hi):
        u0, u1, u2 = rows[k], rows[width + k], rows[2 * width + k]
        v0, v1, v2 = scale * rows[3 * width + k], scale * rows[4 * width + k], scale * rows[5 * width + k]
        m00 += u0 * v0
        m01 += u0 * v1
        m02 += u0 * v2
        m10 += u1 * v0
        m11 += u1 * v1
        m12 += u1 * v2
        m20 += u2 * v0
        m21 += u2 * v1
        m22 += u2 * v2
    s[(UV + 0) * stride + j], s[(UV + 1) * stride + j], s[(UV + 2) * stride + j] = m00, m01, m02
    s[(UV + 3) * stride + j], s[(UV + 4) * stride + j], s[(UV + 5) * stride + j] = m10, m11, m12
    s[(UV + 6) * stride + j], s[(UV + 7) * stride + j], s[(UV + 8) * stride + j] = m20, m21, m22
