"""Steric repulsion between spheroids and with the slit walls (paper App. C, Eqs. C1–C23).

Model
-----
Every steric shape is the body's spheroid inflated by the safety distance dv (semi-axes
bx + dv, bz + dv), with the orientation matrix A = (1 − e eᵀ)/bx² + e eᵀ/bz² so that the
surface is (x − C)ᵀ A (x − C) = 1.

* Spheroid–spheroid: the Perram–Wertheim elliptic contact function
  F = max_λ min_x [λ A1(x) + (1 − λ) A2(x)] (F < 1 overlap, F = 1 contact, F > 1 apart) gives
  the directional contact distance dR = R (1 − F^(−1/2)), R = |C2 − C1|. λc is the root of
  A1(x(λ)) − A2(x(λ)) = 0 on [0, 1], found by Brent's method.
* Spheroid–wall: h = C_y − dv − sqrt((A⁻¹)_yy) above y = 0 and h = Ly − C_y − dv − sqrt((A⁻¹)_yy)
  below y = Ly; sqrt((A⁻¹)_yy) is the exact half-extent of the shape along y.
* Both use the truncated, shifted Lennard-Jones (WCA) form in the gap g = dR or h,
  U(g) = 4ε0 [s¹² − s⁶] + ε0 with s = σ0/(g + σ0) for g < (2^(1/6) − 1) σ0 and 0 beyond,
  σ0 = 2 dv. U diverges at g = −σ0, i.e. exactly when the bare (uninflated) surfaces meet.

A gap at or below −σ0 means the bodies have interpenetrated through the divergence of the
potential (a time step far too large); the kernels raise ValueError rather than return
nonsense.
"""

import math
from collections import namedtuple

import numpy as np
from numba import njit

from .geometry import nearest

#: cutoff of the WCA potential in units of σ0: g_cut = (2^(1/6) − 1) σ0
WCA_CUTOFF_OVER_SIGMA = 2.0 ** (1.0 / 6.0) - 1.0


StericParams = namedtuple("StericParams", ["safety", "eps0", "wall_planes", "ly", "box", "periodic"])
StericParams.__doc__ = """The steric interaction as `steric_forces` sees it: the safety distance dv (the
steric shapes have semi-axes bz + dv, bx + dv and sigma0 = 2 dv), the energy eps0, whether the
walls y = 0 and y = ly repel (they may with a periodic y: the "walls removed, potential kept"
control), and the space the bodies see: box (3,) and periodic (3,) booleans for the minimum
image."""


class StericInputError(ValueError):
    """A steric parameter is outside its domain (the message names it)."""


# ---------------------------------------------------------------------------
# Brent's root finder
# ---------------------------------------------------------------------------


def brent_root_finder(f):
    """A compiled Brent root finder for the residual f(x, params) (an njit function).

    Returns solve(params, a, b, xtol, rtol, maxiter) -> (root, number of evaluations of f):
    Brent's method (inverse quadratic interpolation, secant, bisection) as in scipy's
    brentq; f(a) and f(b) must differ in sign, and the root is located to within
    xtol + rtol |x|. The residual is bound at construction, not passed as an argument,
    because numba can cache a kernel that calls a statically known function but not
    one that passes a function object around.
    """

    @njit
    def solve(params, a, b, xtol, rtol, maxiter):
        x_pre = a
        x_cur = b
        f_pre = f(x_pre, params)
        f_cur = f(x_cur, params)
        n_eval = 2
        if f_pre == 0.0:
            return x_pre, n_eval
        if f_cur == 0.0:
            return x_cur, n_eval
        if (f_pre > 0.0) == (f_cur > 0.0):
            raise ValueError("brent root finder: f(a) and f(b) must have opposite signs")
        x_blk = 0.0
        f_blk = 0.0
        s_pre = 0.0
        s_cur = 0.0
        for _ in range(maxiter):
            if f_pre != 0.0 and f_cur != 0.0 and ((f_pre > 0.0) != (f_cur > 0.0)):
                # the root lies between x_pre and x_cur: x_blk becomes the far end of the bracket
                x_blk = x_pre
                f_blk = f_pre
                s_pre = x_cur - x_pre
                s_cur = s_pre
            if abs(f_blk) < abs(f_cur):
                # keep the best estimate in x_cur
                x_pre = x_cur
                x_cur = x_blk
                x_blk = x_pre
                f_pre = f_cur
                f_cur = f_blk
                f_blk = f_pre
            delta = 0.5 * (xtol + rtol * abs(x_cur))
            s_bis = 0.5 * (x_blk - x_cur)
            if f_cur == 0.0 or abs(s_bis) < delta:
                return x_cur, n_eval
            if abs(s_pre) > delta and abs(f_cur) < abs(f_pre):
                if x_pre == x_blk:
                    # secant through the two bracket ends
                    s_try = -f_cur * (x_cur - x_pre) / (f_cur - f_pre)
                else:
                    # inverse quadratic interpolation through three points
                    d_pre = (f_pre - f_cur) / (x_pre - x_cur)
                    d_blk = (f_blk - f_cur) / (x_blk - x_cur)
                    s_try = -f_cur * (f_blk * d_blk - f_pre * d_pre) / (d_blk * d_pre * (f_blk - f_pre))
                if 2.0 * abs(s_try) < min(abs(s_pre), 3.0 * abs(s_bis) - delta):
                    s_pre = s_cur  # accept the interpolation
                    s_cur = s_try
                else:
                    s_pre = s_bis  # interpolation too slow: bisect
                    s_cur = s_bis
            else:
                s_pre = s_bis
                s_cur = s_bis
            x_pre = x_cur
            f_pre = f_cur
            if abs(s_cur) > delta:
                x_cur += s_cur
            elif s_bis > 0.0:
                x_cur += delta
            else:
                x_cur -= delta
            f_cur = f(x_cur, params)
            n_eval += 1
        raise ValueError("brent root finder: no convergence within maxiter iterations")

    return solve


# ---------------------------------------------------------------------------
# Shape matrices and the elliptic contact function
# ---------------------------------------------------------------------------


@njit(cache=True)
def orientation_matrix(e, bz, bx):
    """A = (1 − e eᵀ)/bx² + e eᵀ/bz² for a unit axis e."""
    A = np.empty((3, 3))
    ax = 1.0 / (bx * bx)
    az = 1.0 / (bz * bz)
    for i in range(3):
        for j in range(3):
            A[i, j] = (az - ax) * e[i] * e[j]
        A[i, i] += ax
    return A


@njit(cache=True)
def _solve3(M, r):
    """M⁻¹ r for a symmetric 3×3 M by the adjugate (its cofactor matrix is symmetric too)."""
    c00 = M[1, 1] * M[2, 2] - M[1, 2] * M[2, 1]
    c01 = M[1, 2] * M[2, 0] - M[1, 0] * M[2, 2]
    c02 = M[1, 0] * M[2, 1] - M[1, 1] * M[2, 0]
    c11 = M[0, 0] * M[2, 2] - M[0, 2] * M[2, 0]
    c12 = M[0, 1] * M[2, 0] - M[0, 0] * M[2, 1]
    c22 = M[0, 0] * M[1, 1] - M[0, 1] * M[1, 0]
    det = M[0, 0] * c00 + M[0, 1] * c01 + M[0, 2] * c02
    y = np.empty(3)
    y[0] = (c00 * r[0] + c01 * r[1] + c02 * r[2]) / det
    y[1] = (c01 * r[0] + c11 * r[1] + c12 * r[2]) / det
    y[2] = (c02 * r[0] + c12 * r[1] + c22 * r[2]) / det
    return y


@njit(cache=True)
def _matvec3(M, v):
    w = np.empty(3)
    for i in range(3):
        w[i] = M[i, 0] * v[0] + M[i, 1] * v[1] + M[i, 2] * v[2]
    return w


@njit(cache=True)
def _cross(a, b):
    c = np.empty(3)
    c[0] = a[1] * b[2] - a[2] * b[1]
    c[1] = a[2] * b[0] - a[0] * b[2]
    c[2] = a[0] * b[1] - a[1] * b[0]
    return c


@njit(cache=True)
def _contact_point(lam, A1, A2, R):
    """y = x(λ) − C1, the minimiser of λ A1(x) + (1 − λ) A2(x) (Eq. C7 taken relative to C1):
    [λ A1 + (1 − λ) A2] y = (1 − λ) A2 R with R = C2 − C1."""
    M = lam * A1 + (1.0 - lam) * A2
    return _solve3(M, (1.0 - lam) * _matvec3(A2, R))


@njit(cache=True)
def _contact_residual(lam, params):
    """A1(x(λ)) − A2(x(λ)) (Eq. C8), the λ-derivative of the contact function S(x(λ), λ).
    params rows: 0–2 A1, 3–5 A2, 6 R."""
    A1 = params[0:3]
    A2 = params[3:6]
    R = params[6]
    y = _contact_point(lam, A1, A2, R)
    d = y - R
    return np.dot(y, _matvec3(A1, y)) - np.dot(d, _matvec3(A2, d))


_contact_root = brent_root_finder(_contact_residual)


@njit(cache=True)
def elliptic_contact(A1, A2, R):
    """Perram–Wertheim contact function of two ellipsoids with shape matrices A1, A2 and
    centre separation R = C2 − C1 (R ≠ 0).

    S(λ) is concave on [0, 1] with S'(0) = A1(C2) > 0 and S'(1) = −A2(C1) < 0, so its
    maximum is the unique root λc of S'(λ) = A1(x(λ)) − A2(x(λ)) there.
    Returns (F, λc, y_c = x_c − C1).
    """
    params = np.empty((7, 3))
    params[0:3] = A1
    params[3:6] = A2
    params[6] = R
    lam, _ = _contact_root(params, 0.0, 1.0, 1e-15, 4.0 * 2.220446049250313e-16, 200)
    y = _contact_point(lam, A1, A2, R)
    d = y - R
    F = lam * np.dot(y, _matvec3(A1, y)) + (1.0 - lam) * np.dot(d, _matvec3(A2, d))
    return F, lam, y


# ---------------------------------------------------------------------------
# The truncated, shifted Lennard-Jones (WCA) potential
# ---------------------------------------------------------------------------


@njit(cache=True)
def wca_energy_and_force(gap, sigma0, eps0):
    """U(g) = 4ε0 (s¹² − s⁶) + ε0, s = σ0/(g + σ0), for g < (2^(1/6) − 1) σ0, else 0.

    Returns (U, u') with u' = −dU/dg = (24 ε0/σ0)(2 s¹³ − s⁷) ≥ 0 (the repulsion).
    """
    if gap >= WCA_CUTOFF_OVER_SIGMA * sigma0:
        return 0.0, 0.0
    if gap <= -sigma0:
        raise ValueError("steric: bodies interpenetrate (gap <= -sigma0); the time step is too large")
    s = sigma0 / (gap + sigma0)
    s6 = s ** 6
    energy = 4.0 * eps0 * (s6 * s6 - s6) + eps0
    force = (24.0 * eps0 / sigma0) * (2.0 * s6 * s6 * s - s6 * s)
    return energy, force


# ---------------------------------------------------------------------------
# Pair and wall interactions
# ---------------------------------------------------------------------------


@njit(cache=True)
def spheroid_pair_interaction(R, e1, bz1, bx1, e2, bz2, bx2, sigma0, eps0, F1, T1):
    """Steric energy of one pair; writes the force F1 and torque T1 on body 1 (Eqs. C9–C11).

    R = C2 − C1 (already the minimum image); the semi-axes are those of the steric
    shapes (bare + dv). Body 2 gets F2 = −F1 and T2 = −T1 + R × F1 (Eqs. C12–C13).
    """
    F1[:] = 0.0
    T1[:] = 0.0
    dist = math.sqrt(R[0] * R[0] + R[1] * R[1] + R[2] * R[2])
    # dR >= R − (largest semi-axis of 1) − (largest semi-axis of 2): no contact possible beyond
    if dist > max(bz1, bx1) + max(bz2, bx2) + WCA_CUTOFF_OVER_SIGMA * sigma0:
        return 0.0
    if dist == 0.0:
        raise ValueError("steric: two bodies have the same centre")
    A1 = orientation_matrix(e1, bz1, bx1)
    A2 = orientation_matrix(e2, bz2, bx2)
    F, lam, y = elliptic_contact(A1, A2, R)
    inv_sqrt_F = 1.0 / math.sqrt(F)
    dR = dist * (1.0 - inv_sqrt_F)
    energy, u_prime = wca_energy_and_force(dR, sigma0, eps0)
    if u_prime == 0.0:
        return energy
    X = 2.0 * lam * _matvec3(A1, y)  # X_c = ∂F/∂x of body 1's term, = −∂F/∂C1
    half_R_F32 = 0.5 * dist * inv_sqrt_F / F
    for k in range(3):
        F1[k] = u_prime * (R[k] / dist * (inv_sqrt_F - 1.0) - half_R_F32 * X[k])
    yX = _cross(y, X)
    for k in range(3):
        T1[k] = -u_prime * half_R_F32 * yX[k]
    return energy


@njit(cache=True)
def spheroid_wall_interaction(C, e, bz, bx, safety, Ly, sigma0, eps0, F, T):
    """Steric energy of one spheroid with the walls y = 0 and y = Ly; adds to F and T.

    h = C_y − dv − sqrt((A⁻¹)_yy) (and its mirror for y = Ly), with the steric semi-axes
    bz, bx. A rotation ψ changes h by ∂h/∂ψ = ((A⁻¹)_yz, 0, −(A⁻¹)_yx)/sqrt((A⁻¹)_yy)
    for both walls.
    """
    stretch = bz * bz - bx * bx
    m_yy = bx * bx + stretch * e[1] * e[1]
    m_yx = stretch * e[1] * e[0]
    m_yz = stretch * e[1] * e[2]
    extent = math.sqrt(m_yy)
    energy = 0.0
    for wall in range(2):
        if wall == 0:
            h = C[1] - safety - extent
            normal = 1.0  # ∂h/∂C_y
        else:
            h = Ly - C[1] - safety - extent
            normal = -1.0
        u, u_prime = wca_energy_and_force(h, sigma0, eps0)
        energy += u
        if u_prime != 0.0:
            F[1] += u_prime * normal
            T[0] += u_prime * m_yz / extent
            T[2] -= u_prime * m_yx / extent
    return energy


@njit(cache=True)
def minimum_image(d, box, periodic):
    """The nearest periodic image of the separation vector d (a new array; geometry.nearest
    per axis: body centres lie in the box, so |d| < L)."""
    r = np.empty(3)
    for k in range(3):
        r[k] = nearest(d[k], box[k], periodic[k])
    return r


@njit(cache=True)
def steric_forces(C, e, bz, bx, params, F, T):
    """Total steric energy of nb spheroids; fills F and T (nb, 3), lab frame, zeroed first.

    C, e: centres and unit axes (nb, 3); bz, bx: bare semi-axes (nb,); params: StericParams.
    """
    safety, eps0, Ly, box, periodic = params.safety, params.eps0, params.ly, params.box, params.periodic
    nb = C.shape[0]
    F[:, :] = 0.0
    T[:, :] = 0.0
    sigma0 = 2.0 * safety
    F1 = np.empty(3)
    T1 = np.empty(3)
    energy = 0.0
    for i in range(nb):
        for j in range(i + 1, nb):
            R = minimum_image(C[j] - C[i], box, periodic)
            energy += spheroid_pair_interaction(
                R, e[i], bz[i] + safety, bx[i] + safety, e[j], bz[j] + safety, bx[j] + safety, sigma0, eps0, F1, T1
            )
            RxF = _cross(R, F1)
            for k in range(3):
                F[i, k] += F1[k]
                F[j, k] -= F1[k]
                T[i, k] += T1[k]
                T[j, k] += RxF[k] - T1[k]
    if params.wall_planes:
        for i in range(nb):
            energy += spheroid_wall_interaction(
                C[i], e[i], bz[i] + safety, bx[i] + safety, safety, Ly, sigma0, eps0, F[i], T[i]
            )
    return energy


# ---------------------------------------------------------------------------
# Python-level geometry helpers (scene validation, analysis)
# ---------------------------------------------------------------------------


def _checked_body(C, e, bz, bx, label):
    C = np.asarray(C, dtype=np.float64)
    e = np.asarray(e, dtype=np.float64)
    if C.shape != (3,) or not np.all(np.isfinite(C)):
        raise StericInputError(f"centre {label} must be 3 finite numbers, got {C.tolist()}")
    norm = float(np.linalg.norm(e)) if e.shape == (3,) else float("nan")
    if not (np.isfinite(norm) and norm > 0.0):
        raise StericInputError(f"axis {label} must be a finite non-zero 3-vector, got {e.tolist()}")
    for name, value in ((f"bz{label}", bz), (f"bx{label}", bx)):
        if not (np.isfinite(value) and value > 0.0):
            raise StericInputError(f"semi-axis {name} must be positive and finite, got {value!r}")
    return C, e / norm, float(bz), float(bx)


def contact_function(C1, e1, bz1, bx1, C2, e2, bz2, bx2):
    """Perram–Wertheim contact function F of two spheroids (F < 1 overlap, = 1 contact, > 1 apart).

    The semi-axes are used as given (add the safety distance yourself for the steric shapes).
    sqrt(F) is the factor by which both spheroids must be scaled about their centres to touch.
    """
    C1, e1, bz1, bx1 = _checked_body(C1, e1, bz1, bx1, "1")
    C2, e2, bz2, bx2 = _checked_body(C2, e2, bz2, bx2, "2")
    R = C2 - C1
    if not np.any(R):
        return 0.0
    F, _, _ = elliptic_contact(orientation_matrix(e1, bz1, bx1), orientation_matrix(e2, bz2, bx2), R)
    return float(F)


def spheroids_overlap(C1, e1, bz1, bx1, C2, e2, bz2, bx2):
    """True when the two spheroids (semi-axes as given) overlap, i.e. their contact function F < 1."""
    return contact_function(C1, e1, bz1, bx1, C2, e2, bz2, bx2) < 1.0


def spheroid_wall_gap(C, e, bz, bx, Ly):
    """Smallest distance of the spheroid surface to the walls y = 0 and y = Ly (negative if it crosses one)."""
    C, e, bz, bx = _checked_body(C, e, bz, bx, "")
    if not (np.isfinite(Ly) and Ly > 0.0):
        raise StericInputError(f"slit width Ly must be positive and finite, got {Ly!r}")
    extent = math.sqrt(bx * bx + (bz * bz - bx * bx) * e[1] * e[1])
    return float(min(C[1] - extent, Ly - C[1] - extent))
