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


@njit(cache=True, parallel=True)
def kinetic_temperature(p, geom):
    """sum |v - u|^2 / (3 (N - n_bins)) over the fluid particles p (6, n; m = 1), u the mean
    velocity of a particle's bin: in a slit the layers across y one cell wide (the walls and
    the forces make a flow profile u(y)), in a periodic box one bin (the mean velocity: the
    sum an energy-conserving collision keeps fixed). From per-chunk sums of v, |v|^2 and counts
    per bin, reduced in a fixed order: sum |v - u|^2 = sum |v|^2 - n |u|^2 per bin."""
    n = p.shape[1]
    nbins = int(geom.ly) if geom.walls else 1
    nchunks = (n + CHUNK - 1) // CHUNK
    partial = np.zeros((nchunks, nbins, 5))  # sum v_x, v_y, v_z, sum |v|^2, count
    for ch in prange(nchunks):
        for i in range(ch * CHUNK, min(n, (ch + 1) * CHUNK)):
            b = 0
            if nbins > 1:
                b = min(max(int(p[1, i]), 0), nbins - 1)  # y in (0, Ly) between the walls
            vx, vy, vz = p[3, i], p[4, i], p[5, i]
            partial[ch, b, 0] += vx
            partial[ch, b, 1] += vy
            partial[ch, b, 2] += vz
            partial[ch, b, 3] += vx * vx + vy * vy + vz * vz
            partial[ch, b, 4] += 1.0
    total = np.zeros((nbins, 5))
    for ch in range(nchunks):
        total += partial[ch]
    deviation, filled = 0.0, 0
    for b in range(nbins):
        count = total[b, 4]
        if count > 0.0:
            filled += 1
            deviation += total[b, 3] - (total[b, 0] ** 2 + total[b, 1] ** 2 + total[b, 2] ** 2) / count
    dof = 3.0 * (n - filled)
    return deviation / dof if dof > 0.0 else np.nan
