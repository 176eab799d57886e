"""The MPC collision: stochastic rotation dynamics, with or without angular-momentum
conservation (SRD, SRD+a; Malevanets & Kapral 1999, Noguchi & Gompper 2008), Eq. 35:

    v_i' = v_cm + R(alpha) v_ic + omega x r_ic,
    I omega = sum_j r_jc x (v_jc - R(alpha) v_jc),

r_ic, v_ic relative to the cell's centre of mass, I the cell's inertia tensor about it,
R(alpha) a rotation by the fixed angle alpha about an axis drawn uniformly on the sphere
for every cell and step. The omega term (SRD+a) restores the angular momentum that the
rotation changed. With the cell-level thermostat (`thermostat`) the relative velocities are
then scaled by kappa. Everything is computed from the cell sums of `cell_sums`; positions
enter through cell-local coordinates u in [0, 1)^3, which are the same for a cell that
straddles a periodic boundary as for any other.

The rules of a block of cells are computed in one loop over its cells that vectorises: one
Philox block each for the axis and the thermostat, Marsaglia's axis and the Gamma draw's
first attempt (ziggurat rectangle + squeeze). The few cells whose draw needs more (4.6 % of
axes, ~2 % of Gamma draws) or whose inertia tensor is singular are redone by the exact
scalar samplers, which return the same value whenever the vector path accepts.

Singular inertia tensors: one particle has nothing to collide with and is left alone; two
particles have I singular along their separation, but the angular momentum is perpendicular
to it, so omega = dL / tr(S) (S = sum r r^T) is the exact pseudo-inverse solution; three or
more collinear particles (measure zero) skip the rotation, which conserves everything.
"""

from collections import namedtuple

import numpy as np
from numba import njit, types, uint32, uint64
from numba.extending import overload

from . import rng
from .cell_sums import N, U, UU, UV, V, V2
from .intrinsics import maximum, sqrt
from .thermostat import mbs_scale_factor

FluidParams = namedtuple("FluidParams", [
    "dt", "kT", "density", "cos_a", "sin_a", "angular", "thermostat",
    "f0", "f1", "f2", "kolmogorov_amplitude", "kolmogorov_wavenumber", "seed"])
FluidParams.__doc__ = """The fluid's numbers as a kernel sees them: time step, kT, density, cos and sin
of the rotation angle, SRD+a (angular) or SRD, MBS thermostat or none, the constant body
force (f0, f1, f2), the Kolmogorov forcing A sin(k y) along x (amplitude 0: none), and the seed."""

BLOCK_CELLS = 128  # cells whose rules one vector loop computes (`block_rules`)

# the rule of a cell: rule field k of cell j at k * stride + j
R_VCM = 0  # centre-of-mass velocity: 0, 1, 2
R_ROT = 3  # rotation matrix, row-major: 3..11
R_OMEGA = 12  # angular velocity of the SRD+a correction: 12, 13, 14
R_UCM = 15  # centre of mass in local coordinates: 15, 16, 17
R_KAPPA = 18  # thermostat factor of the relative velocities; < 0: the cell does not collide
R_E2 = 19  # sum |v_i' - v_cm|^2 after the collision (the cell's temperature sample)
R_E2_ROTATED = 20  # the same before the thermostat's scaling
NRULE = 21

REDO_AXIS = 1  # flags of cells whose vector draw did not finish
REDO_GAMMA = 2
REDO_SINGULAR = 4


def cell_id(cells, j):
    """The cell of rule column j: cells + j for a block of consecutive cells (cells: the first),
    cells[j] for listed ones (an array). Compiled (`overload`) for either, in `block_rules`."""
    return cells + j if isinstance(cells, (int, np.integer)) else cells[j]


@overload(cell_id, inline="always")
def _cell_id(cells, j):
    if isinstance(cells, types.Integer):
        return lambda cells, j: cells + j
    return lambda cells, j: cells[j]


@njit(cache=True, inline="always")
def _rotation(n0, n1, n2, cos_a, sin_a):
    """R(alpha) about the unit axis n, row-major."""
    t = 1.0 - cos_a
    return (cos_a + t * n0 * n0, t * n0 * n1 - sin_a * n2, t * n0 * n2 + sin_a * n1,
            t * n1 * n0 + sin_a * n2, cos_a + t * n1 * n1, t * n1 * n2 - sin_a * n0,
            t * n2 * n0 - sin_a * n1, t * n2 * n1 + sin_a * n0, cos_a + t * n2 * n2)


@njit(cache=True, inline="always")
def _store_rule(r, j, stride, vcm, rot, omega, ucm):
    """Write the rule of cell j: v_cm, R (row-major), omega and u_cm. Every field is its own
    store: a loop over a tuple would index it at run time, which no vector loop can hold."""
    r[(R_VCM + 0) * stride + j], r[(R_VCM + 1) * stride + j], r[(R_VCM + 2) * stride + j] = vcm
    q00, q01, q02, q10, q11, q12, q20, q21, q22 = rot
    r[(R_ROT + 0) * stride + j] = q00
    r[(R_ROT + 1) * stride + j] = q01
    r[(R_ROT + 2) * stride + j] = q02
    r[(R_ROT + 3) * stride + j] = q10
    r[(R_ROT + 4) * stride + j] = q11
    r[(R_ROT + 5) * stride + j] = q12
    r[(R_ROT + 6) * stride + j] = q20
    r[(R_ROT + 7) * stride + j] = q21
    r[(R_ROT + 8) * stride + j] = q22
    r[(R_OMEGA + 0) * stride + j], r[(R_OMEGA + 1) * stride + j], r[(R_OMEGA + 2) * stride + j] = omega
    r[(R_UCM + 0) * stride + j], r[(R_UCM + 1) * stride + j], r[(R_UCM + 2) * stride + j] = ucm


@njit(cache=True, inline="always")
def _plain_rule(s, r, j, stride, n0, n1, n2, cos_a, sin_a):
    """SRD: v_cm and R; returns sum |v_rel'|^2 (= sum |v_rel|^2, a rotation keeps it)."""
    n = s[N * stride + j]
    inv = 1.0 / n
    vc0, vc1, vc2 = s[(V + 0) * stride + j] * inv, s[(V + 1) * stride + j] * inv, s[(V + 2) * stride + j] * inv
    _store_rule(r, j, stride, (vc0, vc1, vc2), _rotation(n0, n1, n2, cos_a, sin_a), (0.0, 0.0, 0.0),
                (0.0, 0.0, 0.0))
    return s[V2 * stride + j] - n * (vc0 * vc0 + vc1 * vc1 + vc2 * vc2)


@njit(cache=True, inline="always")
def _angular_rule(s, r, j, stride, n0, n1, n2, cos_a, sin_a):
    """SRD+a (Eq. 35): v_cm, R, omega and u_cm of cell j; returns (sum |v_rel'|^2, whether
    the inertia tensor was singular, in which case the rotation must be skipped)."""
    n = s[N * stride + j]
    inv = 1.0 / n
    vc0, vc1, vc2 = s[(V + 0) * stride + j] * inv, s[(V + 1) * stride + j] * inv, s[(V + 2) * stride + j] * inv
    q00, q01, q02, q10, q11, q12, q20, q21, q22 = _rotation(n0, n1, n2, cos_a, sin_a)
    sum_v2_rel = s[V2 * stride + j] - n * (vc0 * vc0 + vc1 * vc1 + vc2 * vc2)
    uc0, uc1, uc2 = s[(U + 0) * stride + j] * inv, s[(U + 1) * stride + j] * inv, s[(U + 2) * stride + j] * inv
    # S = sum r r^T about the centre of mass; I = tr(S) 1 - S
    sxx = s[(UU + 0) * stride + j] - n * uc0 * uc0
    syy = s[(UU + 1) * stride + j] - n * uc1 * uc1
    szz = s[(UU + 2) * stride + j] - n * uc2 * uc2
    sxy = s[(UU + 3) * stride + j] - n * uc0 * uc1
    sxz = s[(UU + 4) * stride + j] - n * uc0 * uc2
    syz = s[(UU + 5) * stride + j] - n * uc1 * uc2
    tr = sxx + syy + szz
    m00 = s[(UV + 0) * stride + j]
    m01 = s[(UV + 1) * stride + j]
    m02 = s[(UV + 2) * stride + j]
    m10 = s[(UV + 3) * stride + j]
    m11 = s[(UV + 4) * stride + j]
    m12 = s[(UV + 5) * stride + j]
    m20 = s[(UV + 6) * stride + j]
    m21 = s[(UV + 7) * stride + j]
    m22 = s[(UV + 8) * stride + j]
    # L = sum r x v_c and L_R = sum r x R v_c from M = sum u v^T
    l0 = (m12 - m21) - n * (uc1 * vc2 - uc2 * vc1)
    l1 = (m20 - m02) - n * (uc2 * vc0 - uc0 * vc2)
    l2 = (m01 - m10) - n * (uc0 * vc1 - uc1 * vc0)
    # M' = M R^T, M'[a][b] = sum_k M[a][k] R[b][k]
    mp01 = m00 * q10 + m01 * q11 + m02 * q12
    mp02 = m00 * q20 + m01 * q21 + m02 * q22
    mp10 = m10 * q00 + m11 * q01 + m12 * q02
    mp12 = m10 * q20 + m11 * q21 + m12 * q22
    mp20 = m20 * q00 + m21 * q01 + m22 * q02
    mp21 = m20 * q10 + m21 * q11 + m22 * q12
    rv0 = q00 * vc0 + q01 * vc1 + q02 * vc2
    rv1 = q10 * vc0 + q11 * vc1 + q12 * vc2
    rv2 = q20 * vc0 + q21 * vc1 + q22 * vc2
    lr0 = (mp12 - mp21) - n * (uc1 * rv2 - uc2 * rv1)
    lr1 = (mp20 - mp02) - n * (uc2 * rv0 - uc0 * rv2)
    lr2 = (mp01 - mp10) - n * (uc0 * rv1 - uc1 * rv0)
    d0, d1, d2 = l0 - lr0, l1 - lr1, l2 - lr2
    ixx, iyy, izz = syy + szz, sxx + szz, sxx + syy
    ixy, ixz, iyz = -sxy, -sxz, -syz
    # adjugate of the symmetric I
    a00 = iyy * izz - iyz * iyz
    a01 = ixz * iyz - ixy * izz
    a02 = ixy * iyz - ixz * iyy
    a11 = ixx * izz - ixz * ixz
    a12 = ixy * ixz - ixx * iyz
    a22 = ixx * iyy - ixy * ixy
    det = ixx * a00 + ixy * a01 + ixz * a02
    # two particles: I is singular along their separation, the pseudo-inverse 1/tr(S) is exact
    pair = n < 2.5
    regular = det > 1e-12 * tr * tr * tr
    inv_det = 1.0 / det if regular else 0.0
    inv_tr = 1.0 / tr if tr > 0.0 else 0.0
    w0 = d0 * inv_tr if pair else (a00 * d0 + a01 * d1 + a02 * d2) * inv_det
    w1 = d1 * inv_tr if pair else (a01 * d0 + a11 * d1 + a12 * d2) * inv_det
    w2 = d2 * inv_tr if pair else (a02 * d0 + a12 * d1 + a22 * d2) * inv_det
    # |R v_c + w x r|^2 summed = sum |v_c|^2 + 2 w . L_R + w^T I w
    sum_v2_rel += 2.0 * (w0 * lr0 + w1 * lr1 + w2 * lr2) + (
        ixx * w0 * w0 + iyy * w1 * w1 + izz * w2 * w2
        + 2.0 * (ixy * w0 * w1 + ixz * w0 * w2 + iyz * w1 * w2))
    _store_rule(r, j, stride, (vc0, vc1, vc2), (q00, q01, q02, q10, q11, q12, q20, q21, q22), (w0, w1, w2),
                (uc0, uc1, uc2))
    return sum_v2_rel, (not pair) & (not regular)


@njit(cache=True, inline="always")
def _rule(s, r, j, stride, n0, n1, n2, cos_a, sin_a, angular):
    """The collision of cell j from its sums and the axis n (Eq. 35), written into the rule
    column j; returns (sum |v_rel'|^2, whether I was singular and the rotation skipped)."""
    if angular:
        return _angular_rule(s, r, j, stride, n0, n1, n2, cos_a, sin_a)
    return _plain_rule(s, r, j, stride, n0, n1, n2, cos_a, sin_a), False


@njit(cache=True, inline="always")
def _skip_rotation(s, r, j, stride):
    """A collinear cell (three or more particles on a line): no collision at all, which
    conserves momentum, angular momentum and energy."""
    for k in range(9):
        r[(R_ROT + k) * stride + j] = 0.0
    r[(R_ROT + 0) * stride + j] = 1.0
    r[(R_ROT + 4) * stride + j] = 1.0
    r[(R_ROT + 8) * stride + j] = 1.0
    for k in range(3):
        r[(R_OMEGA + k) * stride + j] = 0.0
    n = s[N * stride + j]
    vc0, vc1, vc2 = r[R_VCM * stride + j], r[(R_VCM + 1) * stride + j], r[(R_VCM + 2) * stride + j]
    return s[V2 * stride + j] - n * (vc0 * vc0 + vc1 * vc1 + vc2 * vc2)


@njit(cache=True, inline="always")
def _finish(r, j, stride, sum_v2_rel, kappa):
    r[R_E2_ROTATED * stride + j] = sum_v2_rel
    r[R_KAPPA * stride + j] = kappa
    r[R_E2 * stride + j] = kappa * kappa * sum_v2_rel


@njit(cache=True, fastmath={"contract"}, error_model="numpy")
def block_rules(s, r, redo, nc, cells, step, fluid):
    """The rules of the cells of columns 0 .. nc - 1 of sums and rules (laid out with the stride
    BLOCK_CELLS) from their sums: cells c0 .. c0 + nc - 1 for cells = c0, or cells[:nc] for an
    array (`cell_id`).

    Cells with fewer than two particles, and cells whose count was set to 0 (collided
    elsewhere), get kappa = -1: they do not collide. `redo` is scratch (uint32, >= nc).
    Each loop below is branch-free over its cells, so that LLVM vectorises it (checked with
    its loop-vectorize remarks): unsigned bounds let numba drop its negative-index handling,
    and the stride is a compile-time constant, without which LLVM cannot tell that a loop's
    stores to one rule field miss its loads of another and vectorises none of them.
    """
    stride = BLOCK_CELLS
    seed = fluid.seed
    cos_a = fluid.cos_a
    sin_a = fluid.sin_a
    kT = fluid.kT
    nc_u = uint64(nc)
    # axes and rules
    if fluid.angular:
        for jj in range(uint64(0), nc_u):
            j = np.int64(jj)
            n0, n1, n2, ok = rng.unit_vector_two_blocks(seed, rng.ROTATION_AXIS, step, cell_id(cells, j))
            e2, singular = _angular_rule(s, r, j, stride, n0, n1, n2, cos_a, sin_a)
            r[R_E2_ROTATED * stride + j] = e2
            redo[j] = uint32(0 if ok else REDO_AXIS) | uint32(REDO_SINGULAR if singular else 0)
    else:
        for jj in range(uint64(0), nc_u):
            j = np.int64(jj)
            n0, n1, n2, ok = rng.unit_vector_two_blocks(seed, rng.ROTATION_AXIS, step, cell_id(cells, j))
            r[R_E2_ROTATED * stride + j] = _plain_rule(s, r, j, stride, n0, n1, n2, cos_a, sin_a)
            redo[j] = uint32(0 if ok else REDO_AXIS)
    if fluid.thermostat:
        for jj in range(uint64(0), nc_u):
            j = np.int64(jj)
            g0, _, g2, _ = rng.philox4x32(cell_id(cells, j), step, 0, 0, seed, rng.THERMOSTAT)
            n = s[N * stride + j]
            g, ok = rng.gamma_first_try(maximum(1.5 * (n - 1.0), 1.0), g0, g2)
            e2 = r[R_E2_ROTATED * stride + j]
            kappa = sqrt(kT * g / (0.5 * e2)) if e2 > 0.0 else 1.0
            r[R_E2 * stride + j] = kappa * kappa * e2
            r[R_KAPPA * stride + j] = kappa
            redo[j] |= uint32(0 if ok else REDO_GAMMA)
    else:
        for jj in range(uint64(0), nc_u):
            j = np.int64(jj)
            r[R_E2 * stride + j] = r[R_E2_ROTATED * stride + j]
            r[R_KAPPA * stride + j] = 1.0
    any_redo = uint32(0)
    for jj in range(uint64(0), nc_u):
        j = np.int64(jj)
        few = s[N * stride + j] < 1.5
        r[R_KAPPA * stride + j] = -1.0 if few else r[R_KAPPA * stride + j]
        redo[j] = uint32(0) if few else redo[j]
        any_redo |= redo[j]
    if any_redo:
        for j in range(nc):
            if redo[j] & uint32(REDO_AXIS | REDO_SINGULAR):
                cell_rule_exact(s, r, j, stride, cell_id(cells, j), step, fluid)
            elif redo[j]:  # only the Gamma draw needs its exact scalar sampler
                e2 = r[R_E2_ROTATED * stride + j]
                kappa = mbs_scale_factor(e2, s[N * stride + j], kT, seed, step, cell_id(cells, j))
                _finish(r, j, stride, e2, kappa)


@njit(cache=True, fastmath={"contract"}, error_model="numpy")
def cell_rule_exact(s, r, j, stride, c, step, fluid):
    """The rule of one cell with the exact scalar samplers (`block_rules`' fallback)."""
    n = s[N * stride + j]
    if n < 1.5:
        _finish(r, j, stride, 0.0, -1.0)
        return
    n0, n1, n2 = rng.unit_vector(fluid.seed, rng.ROTATION_AXIS, step, c, 0)
    sum_v2_rel, singular = _rule(s, r, j, stride, n0, n1, n2, fluid.cos_a, fluid.sin_a, fluid.angular)
    if singular:
        sum_v2_rel = _skip_rotation(s, r, j, stride)
    kappa = 1.0
    if fluid.thermostat:
        kappa = mbs_scale_factor(sum_v2_rel, n, fluid.kT, fluid.seed, step, c)
    _finish(r, j, stride, sum_v2_rel, kappa)


# a rule as the particle loop holds it, in registers: kappa (< 0: no collision), v_cm, the
# rotation matrix R row by row, the SRD+a angular velocity omega, the cell's corner k and the
# centre of mass u_cm in cell-local coordinates
HeldRule = namedtuple("HeldRule", [
    "kappa", "vcm0", "vcm1", "vcm2",
    "r00", "r01", "r02", "r10", "r11", "r12", "r20", "r21", "r22",
    "w0", "w1", "w2", "k0", "k1", "k2", "ucm0", "ucm1", "ucm2"])
NO_COLLISION = HeldRule(-1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0,
                        0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


@njit(cache=True, inline="always")
def cell_rule(r, j, stride, kappa, k0, k1, k2):
    """The rule of cell j (corner k) as a HeldRule, held in registers over its particles."""
    return HeldRule(kappa,
                    r[(R_VCM + 0) * stride + j], r[(R_VCM + 1) * stride + j], r[(R_VCM + 2) * stride + j],
                    r[(R_ROT + 0) * stride + j], r[(R_ROT + 1) * stride + j], r[(R_ROT + 2) * stride + j],
                    r[(R_ROT + 3) * stride + j], r[(R_ROT + 4) * stride + j], r[(R_ROT + 5) * stride + j],
                    r[(R_ROT + 6) * stride + j], r[(R_ROT + 7) * stride + j], r[(R_ROT + 8) * stride + j],
                    r[(R_OMEGA + 0) * stride + j], r[(R_OMEGA + 1) * stride + j], r[(R_OMEGA + 2) * stride + j],
                    k0, k1, k2,
                    r[(R_UCM + 0) * stride + j], r[(R_UCM + 1) * stride + j], r[(R_UCM + 2) * stride + j])


@njit(cache=True, inline="always")
def collided(rule, x0, x1, x2, v0, v1, v2):
    """v' = v_cm + kappa (R (v - v_cm) + omega x (u - u_cm)) (Eq. 35), u = x - k the position in
    the cell; v itself if kappa < 0. `rule`: a HeldRule."""
    kappa = rule.kappa
    a0, a1, a2 = v0 - rule.vcm0, v1 - rule.vcm1, v2 - rule.vcm2
    q0, q1, q2 = (x0 - rule.k0) - rule.ucm0, (x1 - rule.k1) - rule.ucm1, (x2 - rule.k2) - rule.ucm2
    w0, w1, w2 = rule.w0, rule.w1, rule.w2
    n0 = rule.vcm0 + kappa * (rule.r00 * a0 + rule.r01 * a1 + rule.r02 * a2 + (w1 * q2 - w2 * q1))
    n1 = rule.vcm1 + kappa * (rule.r10 * a0 + rule.r11 * a1 + rule.r12 * a2 + (w2 * q0 - w0 * q2))
    n2 = rule.vcm2 + kappa * (rule.r20 * a0 + rule.r21 * a1 + rule.r22 * a2 + (w0 * q1 - w1 * q0))
    if kappa < 0.0:
        return v0, v1, v2
    return n0, n1, n2
