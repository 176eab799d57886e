"""The MPC fluid's particles and their initial state."""

import math

import numpy as np
from numba import njit, prange

from . import rng


@njit(cache=True, parallel=True)
def _draw_uniform_fluid(x, v, box, kT, seed):
    sd = math.sqrt(kT)
    for i in prange(x.shape[0]):
        u0, u1 = rng.uniform2(seed, rng.INITIAL_FLUID, 0, i, 0)
        u2, _ = rng.uniform2(seed, rng.INITIAL_FLUID, 0, i, 1)
        w0, w1 = rng.normal2(seed, rng.INITIAL_FLUID, 0, i, 2)
        w2, _ = rng.normal2(seed, rng.INITIAL_FLUID, 0, i, 3)
        x[i, 0] = u0 * box[0]
        x[i, 1] = u1 * box[1]
        x[i, 2] = u2 * box[2]
        v[i, 0] = sd * w0
        v[i, 1] = sd * w1
        v[i, 2] = sd * w2


def initial_fluid(box, density, kT, seed, excluded=None):
    """Particles uniform in the box at the mean density, Maxwell-Boltzmann velocities.

    The mean velocity is removed so that the fluid starts at rest. `excluded(x) -> bool
    mask` removes particles inside bodies; the count is fixed first (density x box volume)
    and the survivors keep their draws, so the state depends only on the scene and seed.
    """
    box = np.asarray(box, dtype=np.float64)
    n = int(round(density * box[0] * box[1] * box[2]))
    x = np.empty((n, 3))
    v = np.empty((n, 3))
    _draw_uniform_fluid(x, v, box, float(kT), np.uint32(seed))
    if excluded is not None:
        keep = ~excluded(x)
        x = x[keep]
        v = v[keep]
    # start in cell order (unshifted grid), so that the first sort into the shifted grid moves
    # particles only between neighbouring cells
    order = np.argsort(_unshifted_cell(x, box), kind="stable")
    x = np.ascontiguousarray(x[order])
    v = np.ascontiguousarray(v[order])
    v -= v.mean(axis=0)
    return x, v


def _unshifted_cell(x, box):
    nx, ny = int(box[0]), int(box[1])
    i = np.minimum(x.astype(np.int64), np.asarray(box, dtype=np.int64) - 1)
    return (i[:, 2] * ny + i[:, 1]) * nx + i[:, 0]
