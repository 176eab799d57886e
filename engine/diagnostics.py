"""Observables of the fluid's current state, reduced in a fixed order (bit-identical for any
thread count)."""

import numpy as np
from numba import njit, prange

CHUNK = 16384  # particles per partial sum


@njit(cache=True, parallel=True)
def fluid_momentum(p):
    """Total fluid momentum (m = 1) of the particles p (6, n: position and velocity rows):
    per-chunk sums, then a serial sum over chunks."""
    n = p.shape[1]
    nchunks = (n + CHUNK - 1) // CHUNK
    partial = np.zeros((nchunks, 3))
    for ch in prange(nchunks):
        for i in range(ch * CHUNK, min(n, (ch + 1) * CHUNK)):
            partial[ch, 0] += p[3, i]
            partial[ch, 1] += p[4, i]
            partial[ch, 2] += p[5, i]
    total = np.zeros(3)
    for ch in range(nchunks):
        total += partial[ch]
    return total


@njit(cache=True)
def reduce_profile(profile_partial):
    """Mean velocity per y bin from the per-chunk sums (v_x, v_y, v_z, count)."""
    nchunks, nbins, _ = profile_partial.shape
    total = np.zeros((nbins, 4))
    for ch in range(nchunks):
        total += profile_partial[ch]
    out = np.full((nbins, 3), np.nan)
    for b in range(nbins):
        if total[b, 3] > 0:
            out[b] = total[b, :3] / total[b, 3]
    return out
