"""Swimming speed, far-field strengths and flow field of the spheroidal squirmer.

The lab-frame stream function of Eq. 26 (coefficients: Eqs. 21–25 and 29),

    Ψ_lab = α2 H2(τ) G2(ζ) + α5 H3(τ) G3(ζ) + α6 ζ(1 − ζ²),

is rewritten with the confocal semi-axes A = cτ, B = c√(τ²−1) (see spheroid.py) and the
reduced functions S2(w) = τH2(τ), S3(w) = τ²H3(τ) of w = c²/A² (see gegenbauer.py).
Using 1 − ζ² = ρ²/B² and ζ = z/A it becomes Ψ_lab = ρ² Φ(A, z) with

    Φ = a1 S2(w)/(A B²) + a2 z S3(w)/(A³ B²) + a3 z/(A B²),
    a1 = −B1 bz bx²,  a2 = −B2 bz⁴ / (2 S2'(e²)),  a3 = α6 = B2 bz² S3(e²) / (2 S2'(e²)).

Every factor stays finite as c → 0 (it is Blake's sphere at c = 0) and as A → ∞, so
neither the near-sphere limit nor the far field cancels. The velocity follows from the
paper's convention (v_τ = Ψ_ζ/(h_ζ h_φ), v_ζ = −Ψ_τ/(h_τ h_φ)), which in cylindrical
components reads v_ρ = (1/ρ) ∂Ψ/∂z, v_z = −(1/ρ) ∂Ψ/∂ρ, i.e.

    v_ρ = ρ (∂Φ/∂z|_A + ∂Φ/∂A · ∂A/∂z),    v_z = −2Φ − ρ ∂A/∂ρ · ∂Φ/∂A,
    ∂A/∂z = (z/A²)/N,  ρ ∂A/∂ρ = (ρ²/B²)/N,  N = Aρ²/B⁴ + z²/A³   (all terms positive).

The body (rest) frame adds the uniform stream −U0 e_z, i.e. ½ U0 ρ² to Ψ.
"""

import math

import numpy as np
from numba import njit

from . import validation
from .gegenbauer import reduced_functions, reduced_h2, reduced_h2_slope, reduced_h3
from .spheroid import (
    SURFACE_TOLERANCE,
    confocal_axes_squared,
    focal_geometry,
    project_to_surface,
    surface_level,
)


def swim_speed(bz, bx, B1):
    """Swimming speed U0 = B1 τ0 (τ0 − (τ0² − 1) coth⁻¹τ0) of Eq. 29 (Keller & Wu).

    Written as U0 = 2 B1 S2(e²): 2B1/3 for a sphere, → B1 for a needle. Vectorised.

    >>> round(float(swim_speed(3.0, 3.0, 0.05)), 6)  # a sphere: 2 B1 / 3
    0.033333
    >>> round(float(swim_speed(6.0, 3.0, 0.05)), 5)  # the paper's body, bz/bx = 2
    0.04132
    """
    bz, bx = validation.semi_axes(bz, bx)
    B1 = validation.finite(B1, "B1")
    _, e2, _ = focal_geometry(bz, bx)
    return 2.0 * B1 * reduced_h2(e2)


def max_surface_speed(bz, bx, B1, beta):
    """max over the surface of |u_sq| = |B1 (1 + β ζ)| (ρ/bx²)/n_m (Eq. 12; engine/squirmer.py).

    On the surface ζ = z/bz, ρ = bx sqrt(1 − ζ²), n_m = sqrt((z/bz²)² + (ρ/bx²)²); the
    maximum is taken on 4001 values of ζ (the speed is smooth in ζ; within 1e-6 of the true one).
    """
    bz, bx = validation.semi_axes(bz, bx)
    B1 = validation.finite(B1, "B1")
    beta = validation.finite(beta, "beta")
    zeta = np.linspace(-1.0, 1.0, 4001)
    rho = bx * np.sqrt(1.0 - zeta**2)
    z = bz * zeta
    normal = np.sqrt((z / bz**2) ** 2 + (rho / bx**2) ** 2)
    return float(np.max(np.abs(B1 * (1.0 + beta * zeta)) * (rho / bx**2) / normal))


def source_doublet(bz, bx, B1):
    """Source-doublet strength κ = −c α2/6 = (B1/3) c³ τ0 (τ0² − 1) = B1 bz bx²/3 (Eq. 31).

    The sign is the corrected one: the paper's final expressions for κ inherit the sign
    misprint of its simplified α2 (docs/theory.md, "The paper's misprints"). The far field
    of the B1 mode is v = κ/r³ (3 (r̂·e_z) r̂ − e_z), κ → B1 R³/3.
    """
    bz, bx = validation.semi_axes(bz, bx)
    B1 = validation.finite(B1, "B1")
    return B1 * bz * bx * bx / 3.0


def force_dipole(bz, bx, B2, eta):
    """Force-dipole strength P = −8πη α6 (Eq. 30); P > 0 pusher, → −4πη B2 R² for a sphere.

    The far field of the B2 mode is v = P/(8πη r²) (3 (r̂·e_z)² − 1) r̂.
    """
    bz, bx = validation.semi_axes(bz, bx)
    B2 = validation.finite(B2, "B2")
    eta = validation.positive(eta, "eta")
    _, e2, _ = focal_geometry(bz, bx)
    alpha6 = 0.5 * B2 * bz * bz * reduced_h3(e2) / reduced_h2_slope(e2)
    return -8.0 * math.pi * eta * alpha6


def _field_constants(bz, bx, B1, B2):
    """Check one body's parameters; return (bz, bx, c², U0, a1, a2, a3) as floats."""
    bz, bx = validation.semi_axes(bz, bx)
    bz = validation.scalar(bz, "bz")
    bx = validation.scalar(bx, "bx")
    B1 = validation.scalar(validation.finite(B1, "B1"), "B1")
    B2 = validation.scalar(validation.finite(B2, "B2"), "B2")
    c2, e2, _ = focal_geometry(bz, bx)
    s2_body = float(reduced_h2(e2))
    s2p_body = float(reduced_h2_slope(e2))
    s3_body = float(reduced_h3(e2))
    swim = 2.0 * B1 * s2_body
    a1 = -B1 * bz * bx * bx
    a2 = -0.5 * B2 * bz**4 / s2p_body
    a3 = 0.5 * B2 * bz * bz * s3_body / s2p_body
    return bz, bx, float(c2), swim, a1, a2, a3


@njit(cache=True)
def _lab_field(x, y, z, bz, bx, c2, a1, a2, a3):
    """(v_x, v_y, v_z, Φ) of the lab-frame field at one point; NaN strictly inside the body."""
    rho2 = x * x + y * y
    if surface_level(rho2, z, bz, bx) < -SURFACE_TOLERANCE:
        return math.nan, math.nan, math.nan, math.nan
    major2, minor2 = confocal_axes_squared(rho2, z, c2)  # A², B²
    major = math.sqrt(major2)
    inv_tau = math.sqrt(c2) / major  # y = 1/τ = c/A
    w = inv_tau * inv_tau
    s2, s2p, s3, s3p = reduced_functions(w, inv_tau)
    inv_ab2 = 1.0 / (major * minor2)  # 1/(A B²)
    stretch = 2.0 * major2 / minor2  # 2A²/B² = 2/(1 − w)
    # Φ, ∂Φ/∂A at fixed z, and ∂Φ/∂z at fixed A; d/dA of f(w) is −2w f'(w)/A.
    phi = inv_ab2 * (a1 * s2 + z * (a2 * s3 / major2 + a3))
    dphi_dA = -inv_ab2 / major * (
        a1 * (2.0 * w * s2p + s2 * (1.0 + stretch))
        + z * (a2 * (2.0 * w * s3p + s3 * (3.0 + stretch)) / major2 + a3 * (1.0 + stretch))
    )
    dphi_dz = inv_ab2 * (a2 * s3 / major2 + a3)
    # Implicit derivatives of A(ρ, z), from ρ²/B² + z²/A² = 1 with B² = A² − c².
    n = major * rho2 / (minor2 * minor2) + z * z / (major2 * major)
    dA_dz = z / major2 / n
    rho_dA_drho = rho2 / minor2 / n
    v_over_rho = dphi_dz + dphi_dA * dA_dz
    vz = -2.0 * phi - rho_dA_drho * dphi_dA
    return x * v_over_rho, y * v_over_rho, vz, phi


@njit(cache=True)
def _velocity_kernel(points, bz, bx, c2, a1, a2, a3, frame_speed, out):
    for i in range(points.shape[0]):
        vx, vy, vz, _ = _lab_field(points[i, 0], points[i, 1], points[i, 2], bz, bx, c2, a1, a2, a3)
        out[i, 0] = vx
        out[i, 1] = vy
        out[i, 2] = vz - frame_speed


@njit(cache=True)
def _stream_kernel(points, bz, bx, c2, a1, a2, a3, frame_speed, out):
    for i in range(points.shape[0]):
        x = points[i, 0]
        y = points[i, 1]
        _, _, _, phi = _lab_field(x, y, points[i, 2], bz, bx, c2, a1, a2, a3)
        out[i] = (x * x + y * y) * (phi + 0.5 * frame_speed)


def _flat_points(points):
    points = validation.points(points)
    return points.shape[:-1], np.ascontiguousarray(points.reshape(-1, 3))


def flow_field(points, bz, bx, B1, B2, frame="lab"):
    """Fluid velocity of the squirmer at Cartesian body-frame points of shape (..., 3).

    frame="lab": the fluid is at rest at infinity and the body moves with U0 e_z;
    frame="body": the body's rest frame, −U0 e_z far away, u = u_sq on the surface.
    Points strictly inside the body give NaN; bz == bx is Blake's sphere.
    """
    frame = validation.frame(frame)
    bz, bx, c2, swim, a1, a2, a3 = _field_constants(bz, bx, B1, B2)
    shape, flat = _flat_points(points)
    out = np.empty_like(flat)
    _velocity_kernel(flat, bz, bx, c2, a1, a2, a3, swim if frame == "body" else 0.0, out)
    return out.reshape(shape + (3,))


def stream_function(points, bz, bx, B1, B2, frame="lab"):
    """Stokes stream function Ψ at body-frame points (..., 3) → array of shape (...).

    Convention of the paper (Eqs. 9–10): v_z = −(1/ρ) ∂Ψ/∂ρ, v_ρ = (1/ρ) ∂Ψ/∂z, so
    Ψ_body → ½ U0 ρ² far away and Ψ_body = 0 on the surface. NaN strictly inside.
    """
    frame = validation.frame(frame)
    bz, bx, c2, swim, a1, a2, a3 = _field_constants(bz, bx, B1, B2)
    shape, flat = _flat_points(points)
    out = np.empty(flat.shape[0])
    _stream_kernel(flat, bz, bx, c2, a1, a2, a3, swim if frame == "body" else 0.0, out)
    return out.reshape(shape)


def surface_velocity(points, bz, bx, B1, B2):
    """Squirming velocity u_sq = −B1 (1 + βζ)(s·e_z) s of Eq. 12 (body frame), shape (..., 3).

    Evaluated at the surface points that the given points are scaled onto from the centre
    (the paper's projection for ghost and penetrating particles); ζ = z/bz there and
    s is the tangent pointing from the front pole (+z) to the rear (−z).
    """
    bz, bx = validation.semi_axes(bz, bx)
    bz = validation.scalar(bz, "bz")
    bx = validation.scalar(bx, "bx")
    B1 = validation.scalar(validation.finite(B1, "B1"), "B1")
    B2 = validation.scalar(validation.finite(B2, "B2"), "B2")
    surface = project_to_surface(validation.points(points), bz, bx)
    xs, ys, zs = surface[..., 0], surface[..., 1], surface[..., 2]
    rho2 = xs * xs + ys * ys
    # Outward normal ∝ (ρ/bx², z/bz²); s = (z/bz² ρ̂ − ρ/bx² ẑ)/|n| and −s·e_z = (ρ/bx²)/|n|.
    normal2 = rho2 / bx**4 + zs * zs / bz**4
    strength = (B1 + B2 * zs / bz) / (bx * bx * normal2)
    return np.stack(
        [strength * zs * xs / bz**2, strength * zs * ys / bz**2, -strength * rho2 / bx**2], axis=-1
    )
