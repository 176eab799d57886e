"""The sums over a cell's particles from which every collision rule is computed.

One pass over the particles (fluid and ghosts) of a cell fills a small array; the
collision rule, its angular-momentum correction and the thermostat need nothing else.
Ghost particles therefore never have to be stored: they are added to the sums as they
are drawn.
"""

from numba import njit

NSUMS = 23


@njit(cache=True, inline="always")
def clear(acc):
    """Zero the sums (an element loop: a slice would cost a reference count per cell)."""
    for k in range(NSUMS):
        acc[k] = 0.0


@njit(cache=True, inline="always")
def add_particle(acc, u0, u1, u2, v0, v1, v2):
    """Add one particle (local position u, velocity v) to a cell's collision sums.

    Layout of acc: [0] count, [1:4] sum v, [4:7] sum u, [7:13] sum u u^T (xx yy zz xy xz yz),
    [13:22] sum u v^T (row-major), [22] sum |v|^2.
    """
    acc[0] += 1.0
    acc[1] += v0
    acc[2] += v1
    acc[3] += v2
    acc[4] += u0
    acc[5] += u1
    acc[6] += u2
    acc[7] += u0 * u0
    acc[8] += u1 * u1
    acc[9] += u2 * u2
    acc[10] += u0 * u1
    acc[11] += u0 * u2
    acc[12] += u1 * u2
    acc[13] += u0 * v0
    acc[14] += u0 * v1
    acc[15] += u0 * v2
    acc[16] += u1 * v0
    acc[17] += u1 * v1
    acc[18] += u1 * v2
    acc[19] += u2 * v0
    acc[20] += u2 * v1
    acc[21] += u2 * v2
    acc[22] += v0 * v0 + v1 * v1 + v2 * v2
