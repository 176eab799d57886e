"""Coupling of the MPC fluid to rigid squirmers (EQUATIONS.md §7; paper Sec. IV A-B).

Streaming: a fluid particle found inside a body at t + h is taken back h/2 along its
path, put on the body's surface (its body-frame position scaled onto the spheroid at
t + h/2), bounced back in the frame of the moving, squirming surface,

    J_i = 2m (v_i - U - Omega x (r_i - C) - u_sq),   v_i' = v_i - J_i/m     (Eq. 37)

and streamed on for h/2. The body receives sum J_i and sum (r_i - C) x J_i (Eqs. 39-40).

Collision: every cell that touches a body is filled with ghost particles inside the body,
a Poisson process of the fluid's density, moving with the body and its squirming surface
plus thermal noise (Eq. 41). They collide with the fluid of their cell; the body receives
their momentum and angular-momentum change (Eqs. 42-43).

Every sum over particles is taken in a fixed order (per fixed chunk, per listed cell), so
that a run is the same for any thread count.
"""

import math

import numpy as np
from numba import njit, prange

from . import rng
from .cell_sums import NSUMS, add_particle, clear
from .collision import (NRULE, accumulate_fluid, accumulate_wall_ghosts_if_cut, cell_corner,
                        collide_cell)
from .squirmer import surface_scale, surface_velocity_body

NTRANSFER = 6  # momentum (3) and angular momentum about the body's centre (3)
MAX_BODIES = 4096  # ghost draws of body b use counters from b << 20
BODY_CELLS_PER_BLOCK = 32  # listed cells per work unit (scratch arrays are per unit)


@njit(cache=True, inline="always")
def _nearest(d, length, periodic):
    if periodic:
        if d > 0.5 * length:
            d -= length
        elif d < -0.5 * length:
            d += length
    return d


@njit(cache=True, inline="always")
def add_transfer(transfer, row, b, r0, r1, r2, j0, j1, j2):
    """Add momentum j, and angular momentum r x j about the body's centre, to transfer[row, b]."""
    transfer[row, b, 0] += j0
    transfer[row, b, 1] += j1
    transfer[row, b, 2] += j2
    transfer[row, b, 3] += r1 * j2 - r2 * j1
    transfer[row, b, 4] += r2 * j0 - r0 * j2
    transfer[row, b, 5] += r0 * j1 - r1 * j0


@njit(cache=True, inline="always")
def bounce_off_bodies(x, v, i, h, box, periodic_y, nb, C_new, D_new, C_half, D_half,
                      U_half, W_half, geom, transfer, ch):
    """Bounce particle i off the first body it has entered; returns True if it did.

    geom[b] = (bz, bx, B1, B2); transfer[ch, b] receives (J, (r - C) x J).
    """
    for b in range(nb):
        bz = geom[b, 0]
        bx = geom[b, 1]
        # most particles are far from every body: reject one coordinate at a time
        d0 = _nearest(x[i, 0] - C_new[b, 0], box[0], True)
        if abs(d0) >= bz:
            continue
        d2 = _nearest(x[i, 2] - C_new[b, 2], box[2], True)
        if abs(d2) >= bz:
            continue
        d1 = _nearest(x[i, 1] - C_new[b, 1], box[1], periodic_y)
        if d0 * d0 + d1 * d1 + d2 * d2 >= bz * bz:
            continue
        p0 = D_new[b, 0, 0] * d0 + D_new[b, 0, 1] * d1 + D_new[b, 0, 2] * d2
        p1 = D_new[b, 1, 0] * d0 + D_new[b, 1, 1] * d1 + D_new[b, 1, 2] * d2
        p2 = D_new[b, 2, 0] * d0 + D_new[b, 2, 1] * d1 + D_new[b, 2, 2] * d2
        if surface_scale(p0, p1, p2, bz, bx) >= 1.0:
            continue
        # back to t + h/2, relative to the body's centre then
        r0 = _nearest(x[i, 0] - 0.5 * h * v[i, 0] - C_half[b, 0], box[0], True)
        r1 = _nearest(x[i, 1] - 0.5 * h * v[i, 1] - C_half[b, 1], box[1], periodic_y)
        r2 = _nearest(x[i, 2] - 0.5 * h * v[i, 2] - C_half[b, 2], box[2], True)
        p0 = D_half[b, 0, 0] * r0 + D_half[b, 0, 1] * r1 + D_half[b, 0, 2] * r2
        p1 = D_half[b, 1, 0] * r0 + D_half[b, 1, 1] * r1 + D_half[b, 1, 2] * r2
        p2 = D_half[b, 2, 0] * r0 + D_half[b, 2, 1] * r1 + D_half[b, 2, 2] * r2
        scale = surface_scale(p0, p1, p2, bz, bx)
        if scale == 0.0:  # exactly at the centre: push it out along the body axis
            p2 = bz
            scale = 1.0
            r0, r1, r2 = D_half[b, 2, 0] * bz, D_half[b, 2, 1] * bz, D_half[b, 2, 2] * bz
        r0 /= scale
        r1 /= scale
        r2 /= scale
        s0, s1, s2 = surface_velocity_body(p0, p1, p2, bz, bx, geom[b, 2], geom[b, 3])
        # surface velocity in the lab frame: U + W x r + D^T u_sq
        w0 = U_half[b, 0] + W_half[b, 1] * r2 - W_half[b, 2] * r1 \
            + D_half[b, 0, 0] * s0 + D_half[b, 1, 0] * s1 + D_half[b, 2, 0] * s2
        w1 = U_half[b, 1] + W_half[b, 2] * r0 - W_half[b, 0] * r2 \
            + D_half[b, 0, 1] * s0 + D_half[b, 1, 1] * s1 + D_half[b, 2, 1] * s2
        w2 = U_half[b, 2] + W_half[b, 0] * r1 - W_half[b, 1] * r0 \
            + D_half[b, 0, 2] * s0 + D_half[b, 1, 2] * s1 + D_half[b, 2, 2] * s2
        j0 = 2.0 * (v[i, 0] - w0)
        j1 = 2.0 * (v[i, 1] - w1)
        j2 = 2.0 * (v[i, 2] - w2)
        v[i, 0] -= j0
        v[i, 1] -= j1
        v[i, 2] -= j2
        x[i, 0] = C_half[b, 0] + r0 + 0.5 * h * v[i, 0]
        x[i, 1] = C_half[b, 1] + r1 + 0.5 * h * v[i, 1]
        x[i, 2] = C_half[b, 2] + r2 + 0.5 * h * v[i, 2]
        add_transfer(transfer, ch, b, r0, r1, r2, j0, j1, j2)
        return True
    return False


HALF_DIAGONAL = 0.8660254037844386  # of a unit cell: no point of a cell is farther from its centre


@njit(cache=True, inline="always")
def may_touch_body(d0, d1, d2, D, b, bz, bx):
    """Whether a cell whose centre lies at d from the centre of body b may hold part of it.

    If a point q of the spheroid lies within the half diagonal h of the cell's centre p,
    then |p / axes| <= |q / axes| + h / bx <= 1 + h / bx (bx <= bz): the cell's centre lies
    in the spheroid grown by the factor 1 + h / bx. Cells outside it hold no body point,
    so they need no ghost particles (a grown bounding sphere would list 2-3x as many).
    """
    p0 = D[b, 0, 0] * d0 + D[b, 0, 1] * d1 + D[b, 0, 2] * d2
    p1 = D[b, 1, 0] * d0 + D[b, 1, 1] * d1 + D[b, 1, 2] * d2
    p2 = D[b, 2, 0] * d0 + D[b, 2, 1] * d1 + D[b, 2, 2] * d2
    return surface_scale(p0, p1, p2, bz, bx) <= 1.0 + HALF_DIAGONAL / bx + 1e-9


@njit(cache=True)
def mark_body_cells(C, D, geom, shift, ncx, ncy, ncz, walls, skip, cell_list):
    """Flag every cell that may hold part of a body; returns how many were listed.

    A cell is taken if it may touch a body (`may_touch_body`; D the bodies' lab -> body
    frames). Cells are listed in ascending order, so that the reduction over them has a
    fixed order.
    """
    nlisted = 0
    ny_layers = ncy
    for b in range(C.shape[0]):
        bz = geom[b, 0]
        bx = geom[b, 1]
        reach = bz + HALF_DIAGONAL
        ix0 = int(math.floor(C[b, 0] - shift[0] - reach))
        iz0 = int(math.floor(C[b, 2] - shift[2] - reach))
        if walls:
            iy_lo = int(math.floor(C[b, 1] - shift[1] - reach)) + 1
        else:
            iy_lo = int(math.floor(C[b, 1] - shift[1] - reach))
        span = int(2.0 * reach) + 2
        for jz in range(iz0, iz0 + span):
            for jy in range(iy_lo, iy_lo + span):
                for jx in range(ix0, ix0 + span):
                    if walls:
                        if jy < 0 or jy >= ny_layers:
                            continue
                        cy = jy - 1 + shift[1] + 0.5
                        iy = jy
                    else:
                        cy = jy + shift[1] + 0.5
                        iy = jy % ny_layers
                    cx = jx + shift[0] + 0.5
                    cz = jz + shift[2] + 0.5
                    if not may_touch_body(cx - C[b, 0], cy - C[b, 1], cz - C[b, 2], D, b, bz, bx):
                        continue
                    c = ((jz % ncz) * ncy + iy) * ncx + (jx % ncx)
                    if skip[c] == 0:
                        skip[c] = 1
                        cell_list[nlisted] = c
                        nlisted += 1
    cell_list[:nlisted].sort()
    return nlisted


@njit(cache=True, fastmath={"contract"})  # as collision.collide: a cell collides alike on either path
def _collide_body_cell(k, c, x, v, perm, cell_start, shift, ncx, ncy, box, walls, angular,
                       thermostat, cos_a, sin_a, density, kT, seed, step, sample, cell_e2,
                       cell_dof, C, D, U, W, geom, transfer, acc, rule, ghost, owner, cap):
    """Collide listed cell k (cell number c) with its fluid, wall ghosts and body ghosts."""
    nb = C.shape[0]
    periodic_y = not walls
    sd = math.sqrt(kT)
    for b in range(nb):
        for m in range(NTRANSFER):
            transfer[k, b, m] = 0.0
    start = cell_start[c]
    end = cell_start[c + 1]
    clear(acc)
    corner0, corner1, corner2 = cell_corner(c, ncx, ncy, shift, walls)
    accumulate_fluid(acc, x, v, perm, start, end, corner0, corner1, corner2, box)
    if walls:
        accumulate_wall_ghosts_if_cut(acc, c, ncx, ncy, shift, box[1], density, kT, seed, step)
    ng = 0
    for b in range(nb):
        bz = geom[b, 0]
        bx = geom[b, 1]
        e0 = _nearest(corner0 + 0.5 - C[b, 0], box[0], True)
        e1 = _nearest(corner1 + 0.5 - C[b, 1], box[1], periodic_y)
        e2 = _nearest(corner2 + 0.5 - C[b, 2], box[2], True)
        if not may_touch_body(e0, e1, e2, D, b, bz, bx):
            continue  # no candidate could fall inside body b: its draws are never needed
        base = b << 20
        ncand, draw = rng.poisson(density, seed, rng.BODY_GHOSTS, step, c, base)
        for _ in range(min(ncand, cap)):
            word0, word1, word2, word3 = rng.words4(seed, rng.BODY_GHOSTS, step, c, draw)
            u0, u1, u2 = rng.unit_from_word(word0), rng.unit_from_word(word1), rng.unit_from_word(word2)
            candidate_draw = draw
            draw += 1
            r0 = e0 - 0.5 + u0
            r1 = e1 - 0.5 + u1
            r2 = e2 - 0.5 + u2
            p0 = D[b, 0, 0] * r0 + D[b, 0, 1] * r1 + D[b, 0, 2] * r2
            p1 = D[b, 1, 0] * r0 + D[b, 1, 1] * r1 + D[b, 1, 2] * r2
            p2 = D[b, 2, 0] * r0 + D[b, 2, 1] * r1 + D[b, 2, 2] * r2
            if surface_scale(p0, p1, p2, bz, bx) >= 1.0:
                continue
            s0, s1, s2 = surface_velocity_body(p0, p1, p2, bz, bx, geom[b, 2], geom[b, 3])
            # thermal velocity: ziggurat normals from the candidate's fourth word and two more
            word4, word5, _, _ = rng.words4(seed, rng.BODY_GHOSTS, step, c, draw)
            n0 = rng.normal_from_word(word3, seed, rng.BODY_GHOSTS, step, c, candidate_draw, 3)
            n1 = rng.normal_from_word(word4, seed, rng.BODY_GHOSTS, step, c, draw, 0)
            n2 = rng.normal_from_word(word5, seed, rng.BODY_GHOSTS, step, c, draw, 1)
            draw += 1
            g0 = U[b, 0] + W[b, 1] * r2 - W[b, 2] * r1 \
                + D[b, 0, 0] * s0 + D[b, 1, 0] * s1 + D[b, 2, 0] * s2 + sd * n0
            g1 = U[b, 1] + W[b, 2] * r0 - W[b, 0] * r2 \
                + D[b, 0, 1] * s0 + D[b, 1, 1] * s1 + D[b, 2, 1] * s2 + sd * n1
            g2 = U[b, 2] + W[b, 0] * r1 - W[b, 1] * r0 \
                + D[b, 0, 2] * s0 + D[b, 1, 2] * s1 + D[b, 2, 2] * s2 + sd * n2
            ghost[ng, 0] = u0
            ghost[ng, 1] = u1
            ghost[ng, 2] = u2
            ghost[ng, 3] = g0
            ghost[ng, 4] = g1
            ghost[ng, 5] = g2
            ghost[ng, 6] = r0
            ghost[ng, 7] = r1
            ghost[ng, 8] = r2
            owner[ng] = b
            ng += 1
            add_particle(acc, u0, u1, u2, g0, g1, g2)
    kappa = collide_cell(x, v, perm, start, end, corner0, corner1, corner2, box, acc, c, cos_a, sin_a,
                         angular, thermostat, kT, seed, step, rule, sample, cell_e2, cell_dof)
    if kappa < 0.0:
        return
    if sample and end == start:
        # ghosts only: no fluid to take the temperature of (collision.collide skips such cells)
        cell_e2[c] = 0.0
        cell_dof[c] = 0.0
    # what the ghosts gained goes to their body; lever arms from the body's centre
    w0, w1, w2 = rule[12], rule[13], rule[14]
    for g in range(ng):
        b = owner[g]
        a0 = ghost[g, 3] - rule[0]
        a1 = ghost[g, 4] - rule[1]
        a2 = ghost[g, 5] - rule[2]
        q0 = ghost[g, 0] - rule[15]
        q1 = ghost[g, 1] - rule[16]
        q2 = ghost[g, 2] - rule[17]
        n0 = rule[0] + kappa * (rule[3] * a0 + rule[4] * a1 + rule[5] * a2 + (w1 * q2 - w2 * q1))
        n1 = rule[1] + kappa * (rule[6] * a0 + rule[7] * a1 + rule[8] * a2 + (w2 * q0 - w0 * q2))
        n2 = rule[2] + kappa * (rule[9] * a0 + rule[10] * a1 + rule[11] * a2 + (w0 * q1 - w1 * q0))
        j0 = n0 - ghost[g, 3]
        j1 = n1 - ghost[g, 4]
        j2 = n2 - ghost[g, 5]
        r0, r1, r2 = ghost[g, 6], ghost[g, 7], ghost[g, 8]
        add_transfer(transfer, k, b, r0, r1, r2, j0, j1, j2)


@njit(cache=True, parallel=True, fastmath={"contract"})
def collide_body_cells(x, v, perm, cell_start, shift, ncx, ncy, box, walls, angular, thermostat,
                       cos_a, sin_a, density, kT, seed, step, sample, cell_e2, cell_dof,
                       cell_list, nlisted, C, D, U, W, geom, transfer):
    """The collision of the listed cells, with the ghost particles of every body they touch.

    transfer[k, b] receives the momentum and angular momentum (about the body's centre)
    that the ghosts of body b in listed cell k gained in the collision: the ghosts stand
    for the body's material, so the body gains exactly that.
    """
    nb = C.shape[0]
    cap = int(8.0 * density) + 64  # Poisson(density) candidates per body and cell fit
    nblocks = (nlisted + BODY_CELLS_PER_BLOCK - 1) // BODY_CELLS_PER_BLOCK
    for blk in prange(nblocks):
        acc = np.empty(NSUMS)
        rule = np.empty(NRULE)
        ghost = np.empty((nb * cap, 9))  # local position u, velocity, lever arm r - C
        owner = np.empty(nb * cap, dtype=np.int64)
        for k in range(blk * BODY_CELLS_PER_BLOCK, min(nlisted, (blk + 1) * BODY_CELLS_PER_BLOCK)):
            _collide_body_cell(k, cell_list[k], x, v, perm, cell_start, shift, ncx, ncy, box, walls,
                               angular, thermostat, cos_a, sin_a, density, kT, seed, step, sample,
                               cell_e2, cell_dof, C, D, U, W, geom, transfer, acc, rule, ghost,
                               owner, cap)


@njit(cache=True)
def sum_transfers(transfer, n):
    """Sum transfer[:n] (rows, bodies, 6) over rows in order -> (bodies, 6)."""
    out = np.zeros((transfer.shape[1], NTRANSFER))
    for k in range(n):
        out += transfer[k]
    return out
