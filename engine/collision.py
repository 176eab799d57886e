"""The MPC collision: stochastic rotation dynamics, with or without angular-momentum
conservation (SRD, SRD+a; Malevanets & Kapral 1999, Noguchi & Gompper 2008), Eq. 35:

    v_i' = v_cm + R(alpha) v_ic + omega x r_ic,
    I omega = sum_j r_jc x (v_jc - R(alpha) v_jc),

r_ic, v_ic relative to the cell's centre of mass, I the cell's inertia tensor about it,
R(alpha) a rotation by the fixed angle alpha about an axis drawn uniformly on the sphere
for every cell and step. The omega term (SRD+a) restores the angular momentum that the
rotation changed. Everything is computed from the cell sums of `cell_sums`; positions
enter through cell-local coordinates u in [0, 1)^3, which are the same for a cell that
straddles a periodic boundary as for any other.

Singular inertia tensors: one particle has I = 0 and is left alone; two particles have
I singular along their separation, but the angular momentum is perpendicular to it, so
omega = dL / tr(S) (S = sum r r^T) is the exact pseudo-inverse solution; three or more
collinear particles (measure zero) skip the rotation, which conserves everything.
"""

import math

import numpy as np
from numba import njit, prange

from . import rng
from .cell_sums import NSUMS, add_particle, clear
from .thermostat import mbs_scale_factor
from .walls import accumulate_wall_ghosts

CELLS_PER_BLOCK = 256  # fixed work unit: independent of the thread count
NRULE = 19  # [0:3] v_cm, [3:12] R row-major, [12:15] omega, [15:18] u_cm, [18] sum |v_rel'|^2


@njit(cache=True, inline="always")
def rotation_matrix(n0, n1, n2, cos_a, sin_a, rule):
    """R(alpha) about the unit axis n, written into rule[3:12]."""
    t = 1.0 - cos_a
    rule[3] = cos_a + t * n0 * n0
    rule[4] = t * n0 * n1 - sin_a * n2
    rule[5] = t * n0 * n2 + sin_a * n1
    rule[6] = t * n1 * n0 + sin_a * n2
    rule[7] = cos_a + t * n1 * n1
    rule[8] = t * n1 * n2 - sin_a * n0
    rule[9] = t * n2 * n0 - sin_a * n1
    rule[10] = t * n2 * n1 + sin_a * n0
    rule[11] = cos_a + t * n2 * n2


@njit(cache=True, inline="always")
def _set_identity(rule):
    for k in range(3, 12):
        rule[k] = 0.0
    rule[3] = 1.0
    rule[7] = 1.0
    rule[11] = 1.0


@njit(cache=True, inline="always")
def collision_rule(acc, n0, n1, n2, cos_a, sin_a, angular, rule):
    """From the cell sums, the collision of Eq. 35: v_cm, R, omega, u_cm and sum |v_rel'|^2."""
    n = acc[0]
    inv = 1.0 / n
    vc0, vc1, vc2 = acc[1] * inv, acc[2] * inv, acc[3] * inv
    uc0, uc1, uc2 = acc[4] * inv, acc[5] * inv, acc[6] * inv
    rule[0], rule[1], rule[2] = vc0, vc1, vc2
    rule[15], rule[16], rule[17] = uc0, uc1, uc2
    rotation_matrix(n0, n1, n2, cos_a, sin_a, rule)
    sum_v2_rel = acc[22] - n * (vc0 * vc0 + vc1 * vc1 + vc2 * vc2)
    w0 = 0.0
    w1 = 0.0
    w2 = 0.0
    if angular:
        # S = sum r r^T about the centre of mass; I = tr(S) 1 - S
        sxx = acc[7] - n * uc0 * uc0
        syy = acc[8] - n * uc1 * uc1
        szz = acc[9] - n * uc2 * uc2
        sxy = acc[10] - n * uc0 * uc1
        sxz = acc[11] - n * uc0 * uc2
        syz = acc[12] - n * uc1 * uc2
        tr = sxx + syy + szz
        # L = sum r x v_c and L_R = sum r x R v_c from M = sum u v^T
        l0 = (acc[18] - acc[20]) - n * (uc1 * vc2 - uc2 * vc1)
        l1 = (acc[19] - acc[15]) - n * (uc2 * vc0 - uc0 * vc2)
        l2 = (acc[14] - acc[16]) - n * (uc0 * vc1 - uc1 * vc0)
        # M' = M R^T, M'[a][b] = sum_k M[a][k] R[b][k]
        mp01 = acc[13] * rule[6] + acc[14] * rule[7] + acc[15] * rule[8]
        mp02 = acc[13] * rule[9] + acc[14] * rule[10] + acc[15] * rule[11]
        mp10 = acc[16] * rule[3] + acc[17] * rule[4] + acc[18] * rule[5]
        mp12 = acc[16] * rule[9] + acc[17] * rule[10] + acc[18] * rule[11]
        mp20 = acc[19] * rule[3] + acc[20] * rule[4] + acc[21] * rule[5]
        mp21 = acc[19] * rule[6] + acc[20] * rule[7] + acc[21] * rule[8]
        rv0 = rule[3] * vc0 + rule[4] * vc1 + rule[5] * vc2
        rv1 = rule[6] * vc0 + rule[7] * vc1 + rule[8] * vc2
        rv2 = rule[9] * vc0 + rule[10] * vc1 + rule[11] * vc2
        lr0 = (mp12 - mp21) - n * (uc1 * rv2 - uc2 * rv1)
        lr1 = (mp20 - mp02) - n * (uc2 * rv0 - uc0 * rv2)
        lr2 = (mp01 - mp10) - n * (uc0 * rv1 - uc1 * rv0)
        d0, d1, d2 = l0 - lr0, l1 - lr1, l2 - lr2
        ixx, iyy, izz = syy + szz, sxx + szz, sxx + syy
        ixy, ixz, iyz = -sxy, -sxz, -syz
        if n < 2.5:
            if tr > 0.0:
                w0, w1, w2 = d0 / tr, d1 / tr, d2 / tr
        else:
            # adjugate of the symmetric I
            a00 = iyy * izz - iyz * iyz
            a01 = ixz * iyz - ixy * izz
            a02 = ixy * iyz - ixz * iyy
            a11 = ixx * izz - ixz * ixz
            a12 = ixy * ixz - ixx * iyz
            a22 = ixx * iyy - ixy * ixy
            det = ixx * a00 + ixy * a01 + ixz * a02
            if det > 1e-12 * tr * tr * tr:
                inv_det = 1.0 / det
                w0 = (a00 * d0 + a01 * d1 + a02 * d2) * inv_det
                w1 = (a01 * d0 + a11 * d1 + a12 * d2) * inv_det
                w2 = (a02 * d0 + a12 * d1 + a22 * d2) * inv_det
            else:
                _set_identity(rule)  # collinear: skip this cell's rotation
                lr0, lr1, lr2 = 0.0, 0.0, 0.0
        # |R v_c + w x r|^2 summed = sum |v_c|^2 + 2 w . L_R + w^T I w
        sum_v2_rel += 2.0 * (w0 * lr0 + w1 * lr1 + w2 * lr2) + (
            ixx * w0 * w0 + iyy * w1 * w1 + izz * w2 * w2
            + 2.0 * (ixy * w0 * w1 + ixz * w0 * w2 + iyz * w1 * w2)
        )
    rule[12], rule[13], rule[14] = w0, w1, w2
    rule[18] = sum_v2_rel


@njit(cache=True, inline="always")
def cell_corner(c, ncx, ncy, shift, walls):
    """Lower corner of cell c of the shifted grid (slit layer j starts at j - 1 + s_y)."""
    ix = c % ncx
    iy = (c // ncx) % ncy
    iz = c // (ncx * ncy)
    y0 = iy - 1 + shift[1] if walls else iy + shift[1]
    return ix + shift[0], y0, iz + shift[2]


@njit(cache=True, inline="always")
def local_coordinate(xa, corner, length):
    """Position inside its cell, in [0, 1): a cell past the periodic face holds x - corner + L."""
    u = xa - corner
    if u < 0.0:
        u += length
    return u


@njit(cache=True, parallel=True, fastmath={"contract"})
def collide(x, v, perm, cell_start, shift, ncx, ncy, box, walls, angular, thermostat,
            cos_a, sin_a, density, kT, seed, step, sample, cell_e2, cell_dof, skip):
    """One collision step for all cells but those flagged in `skip` (cells touching a body);
    ghost particles fill the wall part of cut cells.

    With `sample`, cell_e2[c] and cell_dof[c] receive the cell's sum |v_rel'|^2 and its
    3(N - 1) degrees of freedom, from which the temperature is estimated.
    """
    ncells = cell_start.shape[0] - 1
    nblocks = (ncells + CELLS_PER_BLOCK - 1) // CELLS_PER_BLOCK
    for b in prange(nblocks):
        acc = np.empty(NSUMS)
        rule = np.empty(NRULE)
        for c in range(b * CELLS_PER_BLOCK, min(ncells, (b + 1) * CELLS_PER_BLOCK)):
            start = cell_start[c]
            end = cell_start[c + 1]
            if sample:
                cell_e2[c] = 0.0
                cell_dof[c] = 0.0
            if end == start:
                continue
            if skip[c]:
                continue  # a cell touching a body: collided by coupling.collide_body_cells
            clear(acc)
            k0, k1, k2 = cell_corner(c, ncx, ncy, shift, walls)
            accumulate_fluid(acc, x, v, perm, start, end, k0, k1, k2, box)
            if walls:
                accumulate_wall_ghosts_if_cut(acc, c, ncx, ncy, shift, box[1], density, kT, seed, step)
            collide_cell(x, v, perm, start, end, k0, k1, k2, box, acc, c, cos_a, sin_a, angular,
                         thermostat, kT, seed, step, rule, sample, cell_e2, cell_dof)


@njit(cache=True, inline="always")
def accumulate_fluid(acc, x, v, perm, start, end, k0, k1, k2, box):
    """Add the fluid particles perm[start:end] of the cell with corner k to its sums."""
    for k in range(start, end):
        i = perm[k]
        add_particle(acc,
                     local_coordinate(x[i, 0], k0, box[0]),
                     local_coordinate(x[i, 1], k1, box[1]),
                     local_coordinate(x[i, 2], k2, box[2]),
                     v[i, 0], v[i, 1], v[i, 2])


@njit(cache=True, inline="always")
def accumulate_wall_ghosts_if_cut(acc, c, ncx, ncy, shift, ly, density, kT, seed, step):
    """Only the first and last cell layers along y are cut by the walls."""
    iy = (c // ncx) % ncy
    if iy == 0 or iy == ncy - 1:
        accumulate_wall_ghosts(acc, c, iy, shift[1], ly, density, kT, seed, step)


@njit(cache=True, inline="always")
def cell_rule(acc, c, cos_a, sin_a, angular, thermostat, kT, seed, step, rule):
    """The collision of cell c from its sums; returns the thermostat factor, or -1 if the
    cell holds fewer than two particles (nothing to collide)."""
    n = acc[0]
    if n < 1.5:
        return -1.0
    n0, n1, n2 = rng.unit_vector(seed, rng.ROTATION_AXIS, step, c, 0)
    collision_rule(acc, n0, n1, n2, cos_a, sin_a, angular, rule)
    if thermostat:
        return mbs_scale_factor(rule[18], n, kT, seed, step, c)
    return 1.0


@njit(cache=True, inline="always")
def collide_cell(x, v, perm, start, end, k0, k1, k2, box, acc, c, cos_a, sin_a, angular,
                 thermostat, kT, seed, step, rule, sample, cell_e2, cell_dof):
    """Collide the fluid of cell c from its sums (ghosts included); returns the thermostat
    factor, or -1 if the cell held fewer than two particles and nothing happened."""
    kappa = cell_rule(acc, c, cos_a, sin_a, angular, thermostat, kT, seed, step, rule)
    if kappa < 0.0:
        return kappa
    if sample:
        cell_e2[c] = kappa * kappa * rule[18]
        cell_dof[c] = 3.0 * (acc[0] - 1.0)
    apply_rule(x, v, perm, start, end, k0, k1, k2, box, rule, kappa)
    return kappa


@njit(cache=True, inline="always")
def apply_rule(x, v, perm, start, end, k0, k1, k2, box, rule, kappa):
    """v_i' = v_cm + kappa (R v_ic + omega x r_ic) for the fluid particles of one cell."""
    w0, w1, w2 = rule[12], rule[13], rule[14]
    for k in range(start, end):
        i = perm[k]
        a0 = v[i, 0] - rule[0]
        a1 = v[i, 1] - rule[1]
        a2 = v[i, 2] - rule[2]
        r0 = local_coordinate(x[i, 0], k0, box[0]) - rule[15]
        r1 = local_coordinate(x[i, 1], k1, box[1]) - rule[16]
        r2 = local_coordinate(x[i, 2], k2, box[2]) - rule[17]
        v[i, 0] = rule[0] + kappa * (rule[3] * a0 + rule[4] * a1 + rule[5] * a2 + (w1 * r2 - w2 * r1))
        v[i, 1] = rule[1] + kappa * (rule[6] * a0 + rule[7] * a1 + rule[8] * a2 + (w2 * r0 - w0 * r2))
        v[i, 2] = rule[2] + kappa * (rule[9] * a0 + rule[10] * a1 + rule[11] * a2 + (w0 * r1 - w1 * r0))
