"""The MPC streaming step (Eq. 34), fused with the binning of the following collision.

Each particle flies ballistically for one step h under the constant body force f
(exact for a constant force: r += v h + f h^2/2, v += f h), bounces back from slit walls,
wraps through periodic faces, and is assigned to its cell of the next (shifted) grid.
The same pass adds its velocity to the running y-profile of the sampling interval.

Kolmogorov forcing adds f_x = A sin(k y) (periodic y only), taken at the start-of-step y in
the same flight formula. Along the flight y moves by v_y h, so this is exact up to a relative
O((k v_y h)^2) in the impulse (below 1e-4 for k = 2π/16, h = 0.02, kT = 1); the O(k v_y h)
term averages out over ±v_y. When the forcing is absent the two arguments are omitted: numba
then compiles a version with the default amplitude 0 folded in, i.e. without the branch.

Work is split in fixed chunks of particles: the partial sums of the profile belong to a
chunk, not to a thread, so every sum is added in the same order whatever the thread count.
"""

import math

from numba import njit, prange

from .cells import CHUNK, cell_of, index_range
from .coupling import bounce_off_bodies
from .walls import bounce_back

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


@njit(cache=True, parallel=True)
def stream_and_bin(x, v, h, force, box, walls, shift, ncx, ncy, ncz,
                   cell, counts, profile_partial,
                   nb, C_new, D_new, C_half, D_half, U_half, W_half, geom, transfer,
                   kolmogorov_amplitude=0.0, kolmogorov_wavenumber=0.0):
    """Stream every particle, bounce it off walls and bodies, and bin it.

    cell[i] receives the particle's cell, counts[t, c] the histogram of index range t (the
    ranges of `cells.build_cell_lists`), profile_partial[chunk, y bin] the sums
    (v_x, v_y, v_z, 1) of the particles of a chunk per y bin of width 1. With nb > 0
    bodies, a particle that ends inside one is bounced off its squirming surface
    (coupling.bounce_off_bodies) and transfer[chunk, body] collects what it received.
    A non-zero kolmogorov_amplitude A adds A sin(kolmogorov_wavenumber y) to f_x (no walls).
    """
    n = x.shape[0]
    nranges = counts.shape[0]
    nbins = profile_partial.shape[1]
    lx, ly, lz = box[0], box[1], box[2]
    f0, f1, f2 = force[0], force[1], force[2]
    hh = 0.5 * h * h
    kolmogorov = kolmogorov_amplitude != 0.0
    for t in prange(nranges):
        lo, hi = index_range(t, nranges, n)
        for i in range(lo, hi):
            fx = f0
            if kolmogorov:
                fx += kolmogorov_amplitude * math.sin(kolmogorov_wavenumber * x[i, 1])
            # free flight, exact for a constant force
            x0 = x[i, 0] + v[i, 0] * h + fx * hh
            x1 = x[i, 1] + v[i, 1] * h + f1 * hh
            x2 = x[i, 2] + v[i, 2] * h + f2 * hh
            v0 = v[i, 0] + fx * h
            v1 = v[i, 1] + f1 * h
            v2 = v[i, 2] + f2 * h
            if walls and (x1 < 0.0 or x1 > ly):  # rare: resolve the crossing in the arrays
                x[i, 0], x[i, 1], x[i, 2] = x0, x1, x2
                v[i, 0], v[i, 1], v[i, 2] = v0, v1, v2
                bounce_back(x, v, i, h, fx, f1, f2, ly)
                x0, x1, x2 = x[i, 0], x[i, 1], x[i, 2]
                v0, v1, v2 = v[i, 0], v[i, 1], v[i, 2]
            elif not walls:
                x1 = wrap(x1, ly)
            x0 = wrap(x0, lx)
            x2 = wrap(x2, lz)
            x[i, 0], x[i, 1], x[i, 2] = x0, x1, x2
            v[i, 0], v[i, 1], v[i, 2] = v0, v1, v2
            if nb > 0:
                if bounce_off_bodies(x, v, i, h, box, not walls, nb, C_new, D_new, C_half, D_half,
                                     U_half, W_half, geom, transfer, i // CHUNK):
                    x0 = wrap(x[i, 0], lx)
                    x2 = wrap(x[i, 2], lz)
                    x1 = min(max(x[i, 1], 0.0), ly) if walls else wrap(x[i, 1], ly)
                    x[i, 0], x[i, 1], x[i, 2] = x0, x1, x2
                    v0, v1, v2 = v[i, 0], v[i, 1], v[i, 2]
            c = cell_of(x0, x1, x2, shift, ncx, ncy, ncz, walls)
            cell[i] = c
            counts[t, c] += 1
            b = int(x1)
            if b >= nbins:
                b = nbins - 1
            ch = i // CHUNK
            profile_partial[ch, b, 0] += v0
            profile_partial[ch, b, 1] += v1
            profile_partial[ch, b, 2] += v2
            profile_partial[ch, b, 3] += 1.0
