"""Coupling of the MPC fluid to rigid squirmers (paper Sec. IV A-B, Eqs. 37-43).

Streaming: a fluid particle found inside a body at t + h is taken back h/2 along its
path, put on the body's surface (its body-frame position scaled onto the spheroid at
t + h/2), bounced back in the frame of the moving, squirming surface,

    J_i = 2m (v_i - U - Omega x (r_i - C) - u_sq),   v_i' = v_i - J_i/m     (Eq. 37)

and streamed on for h/2. The body receives sum J_i and sum (r_i - C) x J_i (Eqs. 39-40).

Collision: every cell that touches a body is filled with ghost particles inside the body,
a Poisson process of the fluid's density, moving with the body and its squirming surface
plus thermal noise (Eq. 41). They collide with the fluid of their cell; the body receives
their momentum and angular-momentum change (Eqs. 42-43).

The bodies reach the kernels as one array `pack` (nb, NPACK) whose columns are named below,
filled by `Bodies.pack`. Every sum over particles is taken in a fixed order (per fixed
chunk of cells, per listed cell), so that a run is the same for any thread count.
"""

import math
from collections import namedtuple

import numpy as np
from numba import njit, prange

from . import rng
from .cell_sums import N, NSUMS, add_particle
from .collision import BLOCK_CELLS, NRULE, R_E2, R_KAPPA, block_rules, cell_rule, collided
from .geometry import cell_corner, cell_layer, is_cut_layer, nearest
from .squirmer import surface_scale, surface_velocity_body
from .walls import add_block_wall_ghosts, ghost_scratch

# columns of a body's row in the pack: frames D map lab to body components (v_b = D v_lab)
P_C = 0  # centre at t + h: 0..2
P_D = 3  # frame at t + h, row-major: 3..11
P_C_HALF = 12  # centre at t + h/2: 12..14
P_D_HALF = 15  # frame at t + h/2: 15..23
P_U_HALF = 24  # velocity at t + h/2: 24..26
P_W_HALF = 27  # angular velocity (lab) at t + h/2: 27..29
P_U = 30  # velocity now (at the collision): 30..32
P_W = 33  # angular velocity now: 33..35
P_BZ = 36  # semi-axes along and across the symmetry axis
P_BX = 37
P_B1 = 38  # squirming modes
P_B2 = 39
NPACK = 40

ListedCells = namedtuple("ListedCells", ["cells", "n", "transfer", "heat"])
ListedCells.__doc__ = """The body cells of a grid, as the body-cell collision sees them: cells[:n], ascending;
per listed cell k, transfer[k, body] receives what that body's ghosts gained and heat[k] the
cell's (sum |v_rel'|^2, degrees of freedom)."""

NTRANSFER = 6  # momentum (3) and angular momentum about the body's centre (3)
MAX_BODIES = 4096  # ghost draws of body b use counters from b << 20
BODY_CELLS_PER_BLOCK = 32  # listed cells per work unit (scratch arrays are per unit)
assert BODY_CELLS_PER_BLOCK <= BLOCK_CELLS  # a unit's cells are columns of one block of rules
HALF_DIAGONAL = 0.8660254037844386  # of a unit cell: no point of a cell is farther from its centre


@njit(cache=True, inline="always")
def to_body(pack, b, frame, d0, d1, d2):
    """Body-frame components D d of a lab vector d, with D at column `frame` (P_D or P_D_HALF)."""
    return (pack[b, frame + 0] * d0 + pack[b, frame + 1] * d1 + pack[b, frame + 2] * d2,
            pack[b, frame + 3] * d0 + pack[b, frame + 4] * d1 + pack[b, frame + 5] * d2,
            pack[b, frame + 6] * d0 + pack[b, frame + 7] * d1 + pack[b, frame + 8] * d2)


@njit(cache=True, inline="always")
def to_lab(pack, b, frame, p0, p1, p2):
    """Lab components D^T p of a body-frame vector p."""
    return (pack[b, frame + 0] * p0 + pack[b, frame + 3] * p1 + pack[b, frame + 6] * p2,
            pack[b, frame + 1] * p0 + pack[b, frame + 4] * p1 + pack[b, frame + 7] * p2,
            pack[b, frame + 2] * p0 + pack[b, frame + 5] * p1 + pack[b, frame + 8] * p2)


@njit(cache=True, inline="always")
def add_transfer(transfer, row, b, r0, r1, r2, j0, j1, j2):
    """Add momentum j, and angular momentum r x j about the body's centre, to transfer[row, b]."""
    transfer[row, b, 0] += j0
    transfer[row, b, 1] += j1
    transfer[row, b, 2] += j2
    transfer[row, b, 3] += r1 * j2 - r2 * j1
    transfer[row, b, 4] += r2 * j0 - r0 * j2
    transfer[row, b, 5] += r0 * j1 - r1 * j0


@njit(cache=True)
def bounce_off_bodies(x0, x1, x2, v0, v1, v2, h, geom, pack, transfer, row):
    """Bounce a particle that ended its flight at x off the first body it entered.

    Returns (hit, x, v); transfer[row, b] receives (J, (r - C) x J) of the bounce.
    """
    periodic_y = not geom.walls
    for b in range(pack.shape[0]):
        bz = pack[b, P_BZ]
        bx = pack[b, P_BX]
        # most particles are far from every body: reject one coordinate at a time
        d0 = nearest(x0 - pack[b, P_C + 0], geom.lx, True)
        if abs(d0) >= bz:
            continue
        d2 = nearest(x2 - pack[b, P_C + 2], geom.lz, True)
        if abs(d2) >= bz:
            continue
        d1 = nearest(x1 - pack[b, P_C + 1], geom.ly, periodic_y)
        if d0 * d0 + d1 * d1 + d2 * d2 >= bz * bz:
            continue
        p0, p1, p2 = to_body(pack, b, P_D, d0, d1, d2)
        if surface_scale(p0, p1, p2, bz, bx) >= 1.0:
            continue
        # back to t + h/2, relative to the body's centre then
        r0 = nearest(x0 - 0.5 * h * v0 - pack[b, P_C_HALF + 0], geom.lx, True)
        r1 = nearest(x1 - 0.5 * h * v1 - pack[b, P_C_HALF + 1], geom.ly, periodic_y)
        r2 = nearest(x2 - 0.5 * h * v2 - pack[b, P_C_HALF + 2], geom.lz, True)
        p0, p1, p2 = to_body(pack, b, P_D_HALF, r0, r1, r2)
        scale = surface_scale(p0, p1, p2, bz, bx)
        if scale == 0.0:  # exactly at the centre: push it out along the body axis
            p2 = bz
            scale = 1.0
            r0, r1, r2 = pack[b, P_D_HALF + 6] * bz, pack[b, P_D_HALF + 7] * bz, pack[b, P_D_HALF + 8] * bz
        r0 /= scale
        r1 /= scale
        r2 /= scale
        s0, s1, s2 = surface_velocity_body(p0, p1, p2, bz, bx, pack[b, P_B1], pack[b, P_B2])
        # surface velocity in the lab frame: U + W x r + D^T u_sq
        l0, l1, l2 = to_lab(pack, b, P_D_HALF, s0, s1, s2)
        ww0, ww1, ww2 = pack[b, P_W_HALF], pack[b, P_W_HALF + 1], pack[b, P_W_HALF + 2]
        w0 = pack[b, P_U_HALF + 0] + ww1 * r2 - ww2 * r1 + l0
        w1 = pack[b, P_U_HALF + 1] + ww2 * r0 - ww0 * r2 + l1
        w2 = pack[b, P_U_HALF + 2] + ww0 * r1 - ww1 * r0 + l2
        j0 = 2.0 * (v0 - w0)
        j1 = 2.0 * (v1 - w1)
        j2 = 2.0 * (v2 - w2)
        v0 -= j0
        v1 -= j1
        v2 -= j2
        x0 = pack[b, P_C_HALF + 0] + r0 + 0.5 * h * v0
        x1 = pack[b, P_C_HALF + 1] + r1 + 0.5 * h * v1
        x2 = pack[b, P_C_HALF + 2] + r2 + 0.5 * h * v2
        add_transfer(transfer, row, b, r0, r1, r2, j0, j1, j2)
        return True, x0, x1, x2, v0, v1, v2
    return False, x0, x1, x2, v0, v1, v2


@njit(cache=True, inline="always")
def may_touch_body(d0, d1, d2, pack, b):
    """Whether a cell whose centre lies at d from the centre of body b may hold part of it.

    If a point q of the spheroid lies within the half diagonal h of the cell's centre p,
    then |p / axes| <= |q / axes| + h / bx (bx <= bz): the cell's centre lies in the
    spheroid grown by the factor 1 + h / bx. Cells outside it hold no body point, so they
    need no ghost particles and no fluid particle in them can be inside the body.
    """
    bz = pack[b, P_BZ]
    bx = pack[b, P_BX]
    p0, p1, p2 = to_body(pack, b, P_D, d0, d1, d2)
    return surface_scale(p0, p1, p2, bz, bx) <= 1.0 + HALF_DIAGONAL / bx + 1e-9


@njit(cache=True)
def mark_body_cells(pack, s0, s1, s2, geom, flags, cell_list):
    """Flag every cell of the grid shifted by s that may hold part of a body (`may_touch_body`,
    bodies at t + h); returns how many were listed, in ascending order in cell_list."""
    nlisted = 0
    ncx, ncy, ncz = geom.ncx, geom.ncy, geom.ncz
    for b in range(pack.shape[0]):
        c0, c1, c2 = pack[b, P_C], pack[b, P_C + 1], pack[b, P_C + 2]
        reach = pack[b, P_BZ] + HALF_DIAGONAL
        ix0 = int(math.floor(c0 - s0 - reach))
        iz0 = int(math.floor(c2 - s2 - reach))
        iy_lo = int(math.floor(c1 - s1 - reach)) + (1 if geom.walls else 0)
        span = int(2.0 * reach) + 2
        for jz in range(iz0, iz0 + span):
            for jy in range(iy_lo, iy_lo + span):
                for jx in range(ix0, ix0 + span):
                    if geom.walls:
                        if jy < 0 or jy >= ncy:
                            continue
                        cy = jy - 1 + s1 + 0.5
                        iy = jy
                    else:
                        cy = jy + s1 + 0.5
                        iy = jy % ncy
                    cx = jx + s0 + 0.5
                    cz = jz + s2 + 0.5
                    if not may_touch_body(cx - c0, cy - c1, cz - c2, pack, b):
                        continue
                    c = ((jz % ncz) * ncy + iy) * ncx + (jx % ncx)
                    if flags[c] == 0:
                        flags[c] = 1
                        cell_list[nlisted] = c
                        nlisted += 1
    cell_list[:nlisted].sort()
    return nlisted


@njit(cache=True)
def clear_body_cells(flags, cell_list, nlisted):
    for k in range(nlisted):
        flags[cell_list[k]] = 0


BodyCellScratch = namedtuple("BodyCellScratch", ["sums", "rules", "redo", "ids", "walls"])
BodyCellScratch.__doc__ = """A work unit's scratch: the sums and rules of its cells (columns of stride
collision.BLOCK_CELLS, as the fluid pass lays them out), their cell numbers, and the wall
ghosts' batch (`walls.ghost_scratch`)."""


@njit(cache=True)
def body_cell_scratch():
    return BodyCellScratch(np.empty(NSUMS * BLOCK_CELLS), np.empty(NRULE * BLOCK_CELLS),
                           np.empty(BLOCK_CELLS, dtype=np.uint32), np.empty(BLOCK_CELLS, dtype=np.int64),
                           ghost_scratch(BLOCK_CELLS))


@njit(cache=True, inline="always")
def ghost_cap(density):
    """The most body-ghost candidates drawn for one body in one cell: their count is
    Poisson(density), which exceeds this with a probability far below 1e-15."""
    return int(8.0 * density) + 64


@njit(cache=True, inline="always")
def cell_centre_from(pack, b, k0, k1, k2, geom):
    """The centre of the cell with corner k, relative to the centre of body b (minimum image)."""
    periodic_y = not geom.walls
    return (nearest(k0 + 0.5 - pack[b, P_C + 0], geom.lx, True),
            nearest(k1 + 0.5 - pack[b, P_C + 1], geom.ly, periodic_y),
            nearest(k2 + 0.5 - pack[b, P_C + 2], geom.lz, True))


@njit(cache=True, fastmath={"contract"}, error_model="numpy")
def _draw_body_ghosts(j, c, b, e0, e1, e2, pack, fluid, step, exp_minus_density, cap, sums, stride, ghost, owner,
                      ng):
    """Add the ghosts of body b in the cell c (column j of sums laid out with `stride`; its
    centre at e from the body's centre) to the cell's sums and to ghost[:, ng:] (local
    position u, velocity, lever arm r - C); returns the new ng.

    A Poisson(density) number of candidates, uniform in the cell: those inside the body are
    its ghosts. Candidate draws continue from the count's block at b << 20: an outside
    candidate takes one Philox block, an inside one two (u and the first normal, then two
    normals). (Drawing every block a candidate could need ahead, in a vector loop, was tried:
    it was slower, the candidates' blocks overlap in the processor's pipeline as they are.)
    """
    seed = fluid.seed
    bz = pack[b, P_BZ]
    bx = pack[b, P_BX]
    base = b << 20
    u, _ = rng.uniform2(seed, rng.BODY_GHOSTS, step, c, base)
    ncand = min(rng.poisson_from_uniform(u, fluid.density, exp_minus_density), cap)
    draw = base + 1
    sd = math.sqrt(fluid.kT)
    for _ in range(ncand):
        word0, word1, word2, word3 = rng.words4(seed, rng.BODY_GHOSTS, step, c, draw)
        u0, u1, u2 = rng.unit_from_word(word0), rng.unit_from_word(word1), rng.unit_from_word(word2)
        candidate_draw = draw
        draw += 1
        r0 = e0 - 0.5 + u0
        r1 = e1 - 0.5 + u1
        r2 = e2 - 0.5 + u2
        p0, p1, p2 = to_body(pack, b, P_D, r0, r1, r2)
        if surface_scale(p0, p1, p2, bz, bx) >= 1.0:
            continue
        q0, q1, q2 = surface_velocity_body(p0, p1, p2, bz, bx, pack[b, P_B1], pack[b, P_B2])
        l0, l1, l2 = to_lab(pack, b, P_D, q0, q1, q2)
        # thermal velocity: ziggurat normals from the candidate's fourth word and two more
        word4, word5, _, _ = rng.words4(seed, rng.BODY_GHOSTS, step, c, draw)
        n0 = rng.normal_from_word(word3, seed, rng.BODY_GHOSTS, step, c, candidate_draw, 3)
        n1 = rng.normal_from_word(word4, seed, rng.BODY_GHOSTS, step, c, draw, 0)
        n2 = rng.normal_from_word(word5, seed, rng.BODY_GHOSTS, step, c, draw, 1)
        draw += 1
        w0, w1, w2 = pack[b, P_W], pack[b, P_W + 1], pack[b, P_W + 2]
        g0 = pack[b, P_U + 0] + w1 * r2 - w2 * r1 + l0 + sd * n0
        g1 = pack[b, P_U + 1] + w2 * r0 - w0 * r2 + l1 + sd * n1
        g2 = pack[b, P_U + 2] + w0 * r1 - w1 * r0 + l2 + sd * n2
        ghost[0, ng], ghost[1, ng], ghost[2, ng] = u0, u1, u2
        ghost[3, ng], ghost[4, ng], ghost[5, ng] = g0, g1, g2
        ghost[6, ng], ghost[7, ng], ghost[8, ng] = r0, r1, r2
        owner[ng] = b
        ng += 1
        add_particle(sums, j, stride, u0, u1, u2, g0, g1, g2)
    return ng


@njit(cache=True, fastmath={"contract"}, error_model="numpy")
def _collide_body_unit(lo, hi, p, cell_start, geom, fluid, what, pack, listed, scratch):
    """Collide listed cells lo .. hi - 1 (at most BLOCK_CELLS) with their fluid, wall ghosts and
    body ghosts (`collide_body_cells`), one step after another over all of them: the fluid's
    sums, the wall ghosts (one batch), the body ghosts, the rules (`block_rules`, the fluid
    pass's vector loop), the collision. Within a cell, the sums add its fluid, wall ghosts and
    body ghosts in that order."""
    step = what.step
    s0, s1, s2 = what.shift[0], what.shift[1], what.shift[2]
    transfer, heat = listed.transfer, listed.heat
    nb = pack.shape[0]
    B = BLOCK_CELLS
    sums, rules, ids, walls = scratch.sums, scratch.rules, scratch.ids, scratch.walls
    cap = ghost_cap(fluid.density)
    nc = hi - lo
    need = 0  # the most body ghosts the unit's cells can hold
    ncut = 0
    for j in range(nc):
        k = lo + j
        c = listed.cells[k]
        ids[j] = c
        for b in range(nb):
            for m in range(NTRANSFER):
                transfer[k, b, m] = 0.0
        heat[k, 0] = 0.0
        heat[k, 1] = 0.0
        for m in range(NSUMS):
            sums[m * B + j] = 0.0
        k0, k1, k2 = cell_corner(c, s0, s1, s2, geom)
        for i in range(cell_start[c], cell_start[c + 1]):
            add_particle(sums, j, B, p[0, i] - k0, p[1, i] - k1, p[2, i] - k2, p[3, i], p[4, i], p[5, i])
        iy = cell_layer(c, geom)
        if is_cut_layer(iy, geom):
            walls.cells[ncut] = c
            walls.layers[ncut] = iy
            walls.cols[ncut] = j
            ncut += 1
        for b in range(nb):
            e0, e1, e2 = cell_centre_from(pack, b, k0, k1, k2, geom)
            if may_touch_body(e0, e1, e2, pack, b):
                need += cap
    add_block_wall_ghosts(sums, B, ncut, s1, geom, fluid.density, fluid.kT, fluid.seed, step, what.wall_exp, walls)
    ghost = np.empty((9, need))
    owner = np.empty(need, dtype=np.int64)
    first_ghost = np.empty(nc + 1, dtype=np.int64)
    exp_minus_density = math.exp(-fluid.density)
    ng = 0
    for j in range(nc):
        c = ids[j]
        first_ghost[j] = ng
        k0, k1, k2 = cell_corner(c, s0, s1, s2, geom)
        for b in range(nb):
            e0, e1, e2 = cell_centre_from(pack, b, k0, k1, k2, geom)
            if may_touch_body(e0, e1, e2, pack, b):  # else no candidate could fall inside body b
                ng = _draw_body_ghosts(j, c, b, e0, e1, e2, pack, fluid, step, exp_minus_density, cap, sums, B,
                                       ghost, owner, ng)
    first_ghost[nc] = ng
    block_rules(sums, rules, scratch.redo, nc, ids, step, fluid)
    for j in range(nc):
        k = lo + j
        kappa = rules[R_KAPPA * B + j]
        if kappa < 0.0:
            continue
        c = ids[j]
        start = cell_start[c]
        end = cell_start[c + 1]
        if end > start:  # ghosts only: no fluid to take the temperature of
            heat[k, 0] = rules[R_E2 * B + j]
            heat[k, 1] = 3.0 * (sums[N * B + j] - 1.0)
        k0, k1, k2 = cell_corner(c, s0, s1, s2, geom)
        held = cell_rule(rules, j, B, kappa, k0, k1, k2)
        for i in range(start, end):
            p[3, i], p[4, i], p[5, i] = collided(held, p[0, i], p[1, i], p[2, i], p[3, i], p[4, i], p[5, i])
        # what the ghosts gained goes to their body; lever arms from the body's centre
        in_cell = cell_rule(rules, j, B, kappa, 0.0, 0.0, 0.0)  # ghosts are drawn in local coordinates
        for g in range(first_ghost[j], first_ghost[j + 1]):
            n0, n1, n2 = collided(in_cell, ghost[0, g], ghost[1, g], ghost[2, g], ghost[3, g], ghost[4, g],
                                  ghost[5, g])
            add_transfer(transfer, k, owner[g], ghost[6, g], ghost[7, g], ghost[8, g],
                         n0 - ghost[3, g], n1 - ghost[4, g], n2 - ghost[5, g])


@njit(cache=True, parallel=True)
def collide_body_cells(p, cell_start, geom, fluid, what, pack, listed):
    """The collision of the listed cells (`ListedCells`), with the ghost particles of every
    body they touch; what: the step, its grid shift and the wall ghosts' exp(-mean) (the
    fluid pass's `PassStep`).

    listed.transfer[k, b] receives the momentum and angular momentum (about the body's
    centre) that the ghosts of body b in listed cell k gained in the collision: the ghosts
    stand for the body's material, so the body gains exactly that. listed.heat[k] receives
    the cell's (sum |v_rel'|^2, 3 (N - 1)) for the temperature. Work units of
    BODY_CELLS_PER_BLOCK listed cells, each with its own scratch.
    """
    nblocks = (listed.n + BODY_CELLS_PER_BLOCK - 1) // BODY_CELLS_PER_BLOCK
    for blk in prange(nblocks):
        lo = blk * BODY_CELLS_PER_BLOCK
        _collide_body_unit(lo, min(listed.n, lo + BODY_CELLS_PER_BLOCK), p, cell_start, geom, fluid, what, pack,
                           listed, body_cell_scratch())


@njit(cache=True)
def sum_rows(table, n):
    """Sum table[:n] over its first axis, in order (a fixed-order reduction)."""
    out = np.zeros(table.shape[1:])
    for k in range(n):
        out += table[k]
    return out
