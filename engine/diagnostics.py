"""Sampled observables of the fluid, reduced in a fixed order (bit-identical for any thread count)."""

import numpy as np
from numba import njit, prange

from .cells import CHUNK


@njit(cache=True, parallel=True)
def fluid_momentum(v):
    """Total fluid momentum (m = 1): per-chunk sums, then a serial sum over chunks."""
    n = v.shape[0]
    nchunks = (n + CHUNK - 1) // CHUNK
    partial = np.zeros((nchunks, 3))
    for ch in prange(nchunks):
        for i in range(ch * CHUNK, min(n, (ch + 1) * CHUNK)):
            partial[ch, 0] += v[i, 0]
            partial[ch, 1] += v[i, 1]
            partial[ch, 2] += v[i, 2]
    total = np.zeros(3)
    for ch in range(nchunks):
        total += partial[ch]
    return total


@njit(cache=True)
def cell_temperature(cell_e2, cell_dof):
    """kT from the cells' relative kinetic energies: sum |v - v_cm|^2 / sum 3(N_c - 1).

    This is the estimator the cell-level thermostat controls; flow does not bias it.
    """
    e2 = 0.0
    dof = 0.0
    for c in range(cell_e2.shape[0]):
        e2 += cell_e2[c]
        dof += cell_dof[c]
    return e2 / dof if dof > 0.0 else np.nan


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
