"""The fluid's pass of a step: collide every cell, then stream its particles and bin them.

Particles are stored in the cell order of the current (shifted) grid, one row per component
(x, y, z, vx, vy, vz) of one array p (6, n), so a cell's particles are the contiguous columns
cell_start[c] .. cell_start[c + 1] and a loop over particles reads six streams. One pass
over fixed blocks of CELLS_PER_BLOCK cells does, for each block,

1. the cell sums (`cell_sums`), in registers, plus the wall ghosts of cut cells
   (`walls.add_block_wall_ghosts`), and the running velocity profile (the particles'
   velocities after streaming, before colliding);
2. the collision rules of the block's cells (`collision.block_rules`, a vectorised loop);
3. the collision of each particle (Eq. 35), cell by cell;
4. the flight of the block's particles for the next step (Eq. 34: r += v h + f h^2/2,
   v += f h, exact for a constant force), bounce-back from the slit walls and from bodies,
   the periodic wrap, and the particle's cell in the next step's grid, counted in the
   histogram of the counting sort (`cells.sort_by_cell` then moves it there).

The flight belongs to the next step: the state between passes is "streamed and binned, not
yet collided", and a run starts with a flight (`collide=False`). Cells that touch a body are
collided beforehand with their body ghosts (`coupling.collide_body_cells`; `done` flags
them); here their particles only fly. Kolmogorov forcing adds f_x = A sin(k y) (periodic y
only), taken at the start-of-flight y: exact up to a relative O((k v_y h)^2) in the impulse
(below 1e-4 for k = 2 pi/16, h = 0.02, kT = 1); the O(k v_y h) term averages out over +-v_y.

Work is split into fixed chunks of blocks (`blocks_per_chunk`: a function of the grid alone);
a thread takes whole chunks, and every partial sum (profile, momentum, temperature, momentum
given to bodies) belongs to a chunk, added in a fixed order: the result is the same for any
thread count.
"""

import math
from collections import namedtuple

import numpy as np
from numba import njit, prange, uint64

from .cell_sums import N, NSUMS, U, UU, UV, V, V2
from .collision import BLOCK_CELLS, NO_COLLISION, NRULE, R_E2, R_KAPPA, block_rules, cell_rule, collided
from .coupling import bounce_off_bodies
from .geometry import cell_of, is_cut_layer, wrap_into
from .walls import add_block_wall_ghosts, bounce_back, ghost_scratch

PassStep = namedtuple("PassStep", ["step", "shift", "next_shift", "wall_exp", "collide", "stream", "sample"])
PassStep.__doc__ = """What one pass does: the step, the current and the next grid's shifts, exp(-mean) of
the wall ghosts' counts in the bottom and top layers (`walls.layer_exp_minus_mean`), and
whether it collides (False only for a run's first flight), streams and samples."""

Flight = namedtuple("Flight", ["counts", "cell"])
Flight.__doc__ = """Where a thread range's flight bins its particles (`cells.Binning`): its histogram
counts[c'] of the next grid's cells and every particle's next cell cell[i]."""

BodyCellFlags = namedtuple("BodyCellFlags", ["done", "near_body", "pack"])
BodyCellFlags.__doc__ = """The bodies as the pass sees them: done[c], cell c of the current grid was collided
already (`coupling.collide_body_cells`); near_body[c'], a particle ending in next-grid cell c'
may be inside a body; pack, the bodies' rows (`coupling`; no rows: no bodies)."""

PassSums = namedtuple("PassSums", ["profile", "momentum", "heat", "transfer"])
PassSums.__doc__ = """The pass's partial sums, one row per chunk: profile[ch, y bin] += (sum v, count);
with `sample`, momentum[ch] += sum of collided v and heat[ch] += (sum |v_rel'|^2, degrees of
freedom); transfer[ch, body] += what bounced particles gave the body."""

CELLS_PER_BLOCK = BLOCK_CELLS  # cells whose rules are computed in one vector loop (a constant: see block_rules)
MAX_BLOCKS_PER_CHUNK = 8  # blocks per fixed work unit (the unit of partial sums and threads), at most
MIN_CHUNKS = 32  # chunks a grid is cut into at least, where it has the blocks: threads then share it evenly
FLIGHT_BATCH = 4096  # particles flown before their next cells are counted


@njit(cache=True, inline="always")
def blocks_per_chunk(ncells):
    """Blocks per chunk: 8 for large grids, fewer where 8 would leave fewer than MIN_CHUNKS
    chunks (a small grid in 4 chunks of 8 blocks gave one of two threads 16 blocks and the
    other 11). A function of the grid alone, so the partial sums, and the bytes of a run, do
    not depend on the thread count."""
    nblocks = (ncells + CELLS_PER_BLOCK - 1) // CELLS_PER_BLOCK
    return max(1, min(MAX_BLOCKS_PER_CHUNK, nblocks // MIN_CHUNKS))


@njit(cache=True, inline="always")
def n_chunks(ncells):
    nblocks = (ncells + CELLS_PER_BLOCK - 1) // CELLS_PER_BLOCK
    per = blocks_per_chunk(ncells)
    return (nblocks + per - 1) // per


@njit(cache=True, inline="always")
def chunk_cells(ch, ncells):
    """Cells [lo, hi) of chunk ch."""
    per = CELLS_PER_BLOCK * blocks_per_chunk(ncells)
    return min(ncells, ch * per), min(ncells, (ch + 1) * per)


@njit(cache=True, inline="always")
def range_chunks(t, nranges, nchunks):
    """Chunks [lo, hi) of thread range t: contiguous, so each range is a contiguous
    interval of cells and of particles (the counting sort's stability needs that)."""
    return t * nchunks // nranges, (t + 1) * nchunks // nranges


@njit(cache=True, inline="always")
def fly(x0, x1, x2, v0, v1, v2, geom, fluid, t0, t1, t2):
    """One step's flight under the body force, bounce-back from slit walls, and the periodic
    wrap into the frame of the next grid (shifted by t)."""
    h = fluid.dt
    fx = fluid.f0
    if fluid.kolmogorov_amplitude != 0.0:
        fx += fluid.kolmogorov_amplitude * math.sin(fluid.kolmogorov_wavenumber * x1)
    hh = 0.5 * h * h
    x0 = x0 + v0 * h + fx * hh
    x1 = x1 + v1 * h + fluid.f1 * hh
    x2 = x2 + v2 * h + fluid.f2 * hh
    v0 = v0 + fx * h
    v1 = v1 + fluid.f1 * h
    v2 = v2 + fluid.f2 * h
    if geom.walls:
        if x1 < 0.0 or x1 > geom.ly:  # rare
            x0, x1, x2, v0, v1, v2 = bounce_back(x0, x1, x2, v0, v1, v2, h, fx, fluid.f2, geom.ly)
    else:
        x1 = wrap_into(x1, t1, geom.ly)
    return wrap_into(x0, t0, geom.lx), x1, wrap_into(x2, t2, geom.lz), v0, v1, v2


@njit(cache=True, inline="always")
def cell_indices(c, geom):
    ix = c % geom.ncx
    iy = (c // geom.ncx) % geom.ncy
    return ix, iy, c // (geom.ncx * geom.ncy)


@njit(cache=True, inline="always")
def next_cell(ix, iy, iz, geom):
    """(ix, iy, iz) of the cell after (ix, iy, iz): x fastest (no division per cell)."""
    ix += 1
    if ix == geom.ncx:
        ix = 0
        iy += 1
        if iy == geom.ncy:
            iy = 0
            iz += 1
    return ix, iy, iz


@njit(cache=True, parallel=True)
def collide_stream_bin(p, cell_start, binning, geom, fluid, what, bodies, out):
    """The pass described in the module docstring, over every cell.

    p (6, n): positions and velocities, in the cell order and the frame of the grid shifted
    by what.shift; they leave in the frame of the next grid (what.next_shift), binned into
    its cells (`cells.Binning`; counts[t] is thread range t's histogram). what: `PassStep`; bodies:
    `BodyCellFlags`; out: `PassSums`.
    """
    for t in prange(binning.counts.shape[0]):
        _pass_range(t, p, cell_start, binning, geom, fluid, what, bodies, out)


@njit(cache=True, fastmath={"contract"}, error_model="numpy")
def _pass_range(t, p, cell_start, binning, geom, fluid, what, bodies, out):
    """The pass over the chunks of thread range t (`range_chunks`)."""
    ncells = geom.ncells
    nchunks = out.profile.shape[0]
    nranges = binning.counts.shape[0]
    s0, s1, s2 = what.shift[0], what.shift[1], what.shift[2]
    B = CELLS_PER_BLOCK
    sums = np.empty(NSUMS * B)
    rules = np.empty(NRULE * B)
    redo = np.empty(B, dtype=np.uint32)
    ghosts = ghost_scratch(B)
    flight = Flight(binning.counts[t], binning.cell)
    ch_lo, ch_hi = range_chunks(t, nranges, nchunks)
    for ch in range(ch_lo, ch_hi):
        c_chunk_lo, c_chunk_hi = chunk_cells(ch, ncells)
        for c_lo in range(c_chunk_lo, c_chunk_hi, B):
            nc = min(B, c_chunk_hi - c_lo)
            if what.collide:
                block_sums(p, cell_start, bodies.done, c_lo, nc, geom, s0, s1, s2, fluid.angular, sums,
                           out.profile[ch])
                if geom.walls:
                    block_wall_ghosts(cell_start, bodies.done, c_lo, nc, geom, s1, fluid, what.step, what.wall_exp,
                                      sums, ghosts)
                block_rules(sums, rules, redo, nc, c_lo, what.step, fluid)
            block_collide_fly(p, cell_start, c_lo, nc, geom, fluid, what, bodies, out, ch, sums, rules, flight)


@njit(cache=True, fastmath={"contract"}, error_model="numpy")
def block_collide_fly(p, cell_start, c_lo, nc, geom, fluid, what, bodies, out, ch, sums, rules, flight):
    """Collide the particles of cells c_lo .. c_lo + nc - 1 (chunk ch) by their rules (unless
    what.collide is False), fly them into the next grid (if what.stream) and count them into
    its cells.

    Two loops: the collision cell by cell (a cell's rule held in registers), then the flight
    over the block's particles as one range (`fly_range`, binning into the thread's `Flight`).
    Separate, each loop keeps its values in registers (together they did not: 24 against 16 ns
    per particle, one thread).
    """
    B = CELLS_PER_BLOCK
    s0, s1, s2 = what.shift[0], what.shift[1], what.shift[2]
    collide, sample = what.collide, what.sample
    heat, momentum = out.heat[ch], out.momentum[ch]
    walls_y = 1.0 if geom.walls else 0.0  # a slit's layer j starts at j - 1 + s_y
    if collide or sample:
        ix, iy, iz = cell_indices(c_lo, geom)
        for j in range(nc):
            c = c_lo + j
            start = uint64(cell_start[c])
            end = uint64(cell_start[c + 1])
            k0, k1, k2 = ix + s0, iy - walls_y + s1, iz + s2
            ix, iy, iz = next_cell(ix, iy, iz, geom)
            kappa = rules[R_KAPPA * B + j] if collide else -1.0
            if sample and kappa >= 0.0:
                heat[0] += rules[R_E2 * B + j]
                heat[1] += 3.0 * (sums[N * B + j] - 1.0)
            if kappa >= 0.0:
                rule = cell_rule(rules, j, B, kappa, k0, k1, k2)
            else:
                rule = NO_COLLISION
            if sample:  # the momentum's running sum keeps this loop scalar (in order)
                m0 = m1 = m2 = 0.0
                for i in range(start, end):
                    w0, w1, w2 = collided(rule, p[0, i], p[1, i], p[2, i], p[3, i], p[4, i], p[5, i])
                    m0 += w0
                    m1 += w1
                    m2 += w2
                    p[3, i], p[4, i], p[5, i] = w0, w1, w2
                momentum[0] += m0
                momentum[1] += m1
                momentum[2] += m2
            elif kappa >= 0.0:  # a vector loop
                for i in range(start, end):
                    p[3, i], p[4, i], p[5, i] = collided(rule, p[0, i], p[1, i], p[2, i], p[3, i], p[4, i], p[5, i])
    if what.stream:
        fly_range(p, cell_start[c_lo], cell_start[c_lo + nc], bodies.near_body, geom, fluid, what.next_shift,
                  bodies.pack, out.transfer, ch, flight)


@njit(cache=True, inline="always")
def wrap_once(xa, origin, length):
    """`wrap_into` for a particle that moved less than a box length since it was last inside
    [origin, origin + L), as selects (a vector loop can take it), and whether it had not:
    then the result is not used (the caller takes `wrap_into`)."""
    d = xa - origin
    above = d >= length
    below = d < 0.0
    w = d - length if above else (d + length if below else d)
    far = (above & (w >= length)) | (below & (w < 0.0))
    w = 0.0 if below & (w >= length) else w  # -1e-17 + L rounds to L (as `wrap`)
    return w + origin, far


@njit(cache=True, inline="always")
def back_into_grid(x0, x1, x2, t0, t1, t2, geom):
    """A particle bounced off a body, back into the frame of the grid shifted by t (periodic
    wrap; inside a slit's walls), and its cell there."""
    x0 = wrap_into(x0, t0, geom.lx)
    x2 = wrap_into(x2, t2, geom.lz)
    if geom.walls:
        x1 = min(max(x1, 0.0), geom.ly)
    else:
        x1 = wrap_into(x1, t1, geom.ly)
    return x0, x1, x2, cell_of(x0, x1, x2, t0, t1, t2, geom)


@njit(cache=True, fastmath={"contract"}, error_model="numpy")
def fly_range(p, lo, hi, near_body, geom, fluid, next_shift, pack, transfer, ch, flight):
    """Fly particles lo .. hi - 1 into the next grid (`fly`, bounce-back from bodies) and bin
    them into its cells (`Flight`), FLIGHT_BATCH at a time.

    Three loops per batch: the flight as a vector loop (`fly` with `wrap_once`, for a constant
    force), which leaves the particles it cannot fly exactly (a slit wall crossed, a periodic
    box length crossed) where they were, marked with the cell -1 (a select per row, where
    keeping every start in scratch cost 8 % of the flight); a scalar loop that flies the
    marked ones by `fly` and bounces the ones ending near a body; the histogram. Every
    particle ends as `fly` and `bounce_off_bodies` leave it, in the same order. Kolmogorov
    forcing (a sine of y) takes `fly` for every particle.
    """
    t0, t1, t2 = next_shift[0], next_shift[1], next_shift[2]
    has_bodies = pack.shape[0] > 0
    vector = fluid.kolmogorov_amplitude == 0.0
    h = fluid.dt
    hh = 0.5 * h * h
    f0, f1, f2 = fluid.f0, fluid.f1, fluid.f2
    walls = geom.walls
    counts, cell = flight.counts, flight.cell
    for a in range(lo, hi, FLIGHT_BATCH):
        ua = uint64(a)
        ub = uint64(min(hi, a + FLIGHT_BATCH))
        if vector:
            for i in range(ua, ub):
                y0, y1, y2, u0, u1, u2 = p[0, i], p[1, i], p[2, i], p[3, i], p[4, i], p[5, i]
                x0 = y0 + u0 * h + f0 * hh
                x1 = y1 + u1 * h + f1 * hh
                x2 = y2 + u2 * h + f2 * hh
                x0, far0 = wrap_once(x0, t0, geom.lx)
                x2, far2 = wrap_once(x2, t2, geom.lz)
                if walls:
                    out = (x1 < 0.0) | (x1 > geom.ly)
                else:
                    x1, out = wrap_once(x1, t1, geom.ly)
                c = cell_of(x0, x1, x2, t0, t1, t2, geom)
                stay = far0 | far2 | out  # flown by `fly` in the next loop, from where it is
                cell[i] = np.int32(-1) if stay else c
                p[0, i] = y0 if stay else x0
                p[1, i] = y1 if stay else x1
                p[2, i] = y2 if stay else x2
                p[3, i] = u0 if stay else u0 + f0 * h
                p[4, i] = u1 if stay else u1 + f1 * h
                p[5, i] = u2 if stay else u2 + f2 * h
        for i in range(ua, ub):
            if not vector or cell[i] < 0:
                x0, x1, x2, w0, w1, w2 = fly(p[0, i], p[1, i], p[2, i], p[3, i], p[4, i], p[5, i], geom, fluid,
                                             t0, t1, t2)
                cn = cell_of(x0, x1, x2, t0, t1, t2, geom)
            elif has_bodies and near_body[cell[i]]:
                x0, x1, x2, w0, w1, w2 = p[0, i], p[1, i], p[2, i], p[3, i], p[4, i], p[5, i]
                cn = cell[i]
            else:
                continue
            if has_bodies and near_body[cn]:
                hit, x0, x1, x2, w0, w1, w2 = bounce_off_bodies(
                    x0, x1, x2, w0, w1, w2, fluid.dt, geom, pack, transfer, ch)
                if hit:
                    x0, x1, x2, cn = back_into_grid(x0, x1, x2, t0, t1, t2, geom)
            cell[i] = cn
            p[0, i], p[1, i], p[2, i] = x0, x1, x2
            p[3, i], p[4, i], p[5, i] = w0, w1, w2
        for i in range(ua, ub):
            counts[cell[i]] += 1


@njit(cache=True, inline="always")
def profile_bins(edge, nbins, walls):
    """The two y bins of the profile that a layer of cells spans, the layer's particles below
    `edge` (an integer y) going to the lower, the others to the upper: edge - 1 and edge; the
    upper of the last layer is bin 0 if periodic, the last bin in a slit (whose first layer
    has no lower bin: -1)."""
    lo_bin = int(edge) - 1
    hi_bin = lo_bin + 1
    if hi_bin >= nbins:
        hi_bin = nbins - 1 if walls else 0
    return lo_bin, hi_bin


@njit(cache=True, fastmath={"contract"}, error_model="numpy")
def block_sums(p, cell_start, done, c_lo, nc, geom, s0, s1, s2, angular, sums, profile):
    """The sums of cells c_lo .. c_lo + nc - 1 into columns 0 .. nc - 1 of `sums` (a count of 0
    for cells done already), and their particles' velocities into the y profile (nbins, 4).

    Three loops of at most 11 running sums each: more do not stay in the 16 vector registers
    of an AVX2 machine, and sums spilled to memory become chains of store-load latencies.
    The profile is summed per row of cells (one y layer) and added once per row.
    """
    B = CELLS_PER_BLOCK
    nbins = profile.shape[0]
    walls_y = 1.0 if geom.walls else 0.0
    ix, iy, iz = cell_indices(c_lo, geom)
    row_lo = np.zeros(4)  # the row's (sum v, count) below and above its bin edge
    row_hi = np.zeros(4)
    for j in range(nc):
        c = c_lo + j
        start = uint64(cell_start[c])
        end = uint64(cell_start[c + 1])
        k0, k1, k2 = ix + s0, iy - walls_y + s1, iz + s2
        edge = math.floor(k1) + 1.0  # particles above it go to the upper y bin
        a0 = a1 = a2 = q2 = 0.0
        h0 = h1 = h2 = hn = 0.0
        for i in range(start, end):
            w0, w1, w2 = p[3, i], p[4, i], p[5, i]
            a0 += w0
            a1 += w1
            a2 += w2
            q2 += w0 * w0 + w1 * w1 + w2 * w2
            up = 1.0 if p[1, i] >= edge else 0.0
            hn += up
            h0 += up * w0
            h1 += up * w1
            h2 += up * w2
        n = float(end - start)
        b0 = b1 = b2 = 0.0
        e00 = e11 = e22 = e01 = e02 = e12 = 0.0
        m00 = m01 = m02 = m10 = m11 = m12 = m20 = m21 = m22 = 0.0
        if angular:
            for i in range(start, end):
                u0, u1, u2 = p[0, i] - k0, p[1, i] - k1, p[2, i] - k2
                b0 += u0
                b1 += u1
                b2 += u2
                e00 += u0 * u0
                e11 += u1 * u1
                e22 += u2 * u2
                e01 += u0 * u1
                e02 += u0 * u2
                e12 += u1 * u2
            for i in range(start, end):
                u0, u1, u2 = p[0, i] - k0, p[1, i] - k1, p[2, i] - k2
                w0, w1, w2 = p[3, i], p[4, i], p[5, i]
                m00 += u0 * w0
                m01 += u0 * w1
                m02 += u0 * w2
                m10 += u1 * w0
                m11 += u1 * w1
                m12 += u1 * w2
                m20 += u2 * w0
                m21 += u2 * w1
                m22 += u2 * w2
        row_lo[0] += a0 - h0
        row_lo[1] += a1 - h1
        row_lo[2] += a2 - h2
        row_lo[3] += n - hn
        row_hi[0] += h0
        row_hi[1] += h1
        row_hi[2] += h2
        row_hi[3] += hn
        sums[N * B + j] = 0.0 if done[c] else n
        sums[(V + 0) * B + j] = a0
        sums[(V + 1) * B + j] = a1
        sums[(V + 2) * B + j] = a2
        sums[(U + 0) * B + j] = b0
        sums[(U + 1) * B + j] = b1
        sums[(U + 2) * B + j] = b2
        sums[(UU + 0) * B + j] = e00
        sums[(UU + 1) * B + j] = e11
        sums[(UU + 2) * B + j] = e22
        sums[(UU + 3) * B + j] = e01
        sums[(UU + 4) * B + j] = e02
        sums[(UU + 5) * B + j] = e12
        sums[(UV + 0) * B + j] = m00
        sums[(UV + 1) * B + j] = m01
        sums[(UV + 2) * B + j] = m02
        sums[(UV + 3) * B + j] = m10
        sums[(UV + 4) * B + j] = m11
        sums[(UV + 5) * B + j] = m12
        sums[(UV + 6) * B + j] = m20
        sums[(UV + 7) * B + j] = m21
        sums[(UV + 8) * B + j] = m22
        sums[V2 * B + j] = q2
        ix, iy, iz = next_cell(ix, iy, iz, geom)
        if ix == 0 or j == nc - 1:  # the row ends: its cells span the y bins edge - 1 and edge
            lo_bin, hi_bin = profile_bins(edge, nbins, geom.walls)
            for k in range(4):
                if lo_bin >= 0:
                    profile[lo_bin, k] += row_lo[k]
                profile[hi_bin, k] += row_hi[k]
                row_lo[k] = 0.0
                row_hi[k] = 0.0


@njit(cache=True)
def block_wall_ghosts(cell_start, done, c_lo, nc, geom, s1, fluid, step, wall_exp, sums, scratch):
    """Add the wall ghosts of the block's cut cells that hold fluid to their sums."""
    ix, iy, iz = cell_indices(c_lo, geom)
    ncut = 0
    for j in range(nc):
        c = c_lo + j
        if is_cut_layer(iy, geom) and cell_start[c + 1] > cell_start[c] and not done[c]:
            scratch.cells[ncut] = c
            scratch.layers[ncut] = iy
            scratch.cols[ncut] = j
            ncut += 1
        ix, iy, iz = next_cell(ix, iy, iz, geom)
    add_block_wall_ghosts(sums, CELLS_PER_BLOCK, ncut, s1, geom, fluid.density, fluid.kT, fluid.seed, step,
                          wall_exp, scratch)
