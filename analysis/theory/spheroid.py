"""Geometry of a prolate spheroid and of its confocal family (paper Eqs. 1–3).

Body frame: swim axis +z, centre at the origin, surface ρ²/bx² + z²/bz² = 1 with
ρ² = x² + y² and bz ≥ bx. The half focal length is c = √(bz² − bx²) and e = c/bz.

Instead of the prolate spheroidal coordinates (τ, ζ) themselves, which degenerate as
c → 0 (τ = r/c), the field is written with the semi-axes of the confocal spheroid
through the point: A = cτ (along z) and B = c√(τ² − 1) (across), with A² − B² = c²,
ρ²/B² + z²/A² = 1 and ζ = z/A. For a sphere (c = 0) A = B = r and ζ = cos θ.
"""

import math

import numpy as np
from numba import njit

# A point is inside the body when ρ²/bx² + z²/bz² − 1 is negative by more than rounding:
# points that lie on the surface up to a few ulps are boundary points, not inside.
SURFACE_TOLERANCE = 8.0 * np.finfo(np.float64).eps


def focal_geometry(bz, bx):
    """(c², e², e) of the spheroid(s); c² = (bz − bx)(bz + bx) stays accurate as bx → bz."""
    c_squared = (bz - bx) * (bz + bx)
    eccentricity = np.sqrt(c_squared) / bz
    return c_squared, eccentricity * eccentricity, eccentricity


@njit(cache=True)
def surface_level(rho2, z, bz, bx):
    """ρ²/bx² + z²/bz² − 1: negative inside, zero on the surface, positive outside."""
    return rho2 / (bx * bx) + (z / bz) ** 2 - 1.0


@njit(cache=True)
def confocal_axes_squared(rho2, z, c2):
    """(A², B²) of the confocal spheroid through the point (ρ², z).

    B² is the positive root of B⁴ + (c² − r²) B² − c² ρ² = 0. The root is taken in the
    form that adds positive numbers only, and r² − c² = ρ² + (z − c)(z + c) avoids the
    cancellation near the foci of a needle.
    """
    c = math.sqrt(c2)
    d = rho2 + (z - c) * (z + c)
    root = math.hypot(d, 2.0 * c * math.sqrt(rho2))
    if d >= 0.0:
        b2 = 0.5 * (d + root)
    else:
        b2 = 2.0 * c2 * rho2 / (root - d)
    return b2 + c2, b2


def project_to_surface(points, bz, bx):
    """The surface points that the given body-frame points are scaled onto (radially from the centre)."""
    rho2 = points[..., 0] ** 2 + points[..., 1] ** 2
    level = rho2 / bx**2 + (points[..., 2] / bz) ** 2
    with np.errstate(divide="ignore", invalid="ignore"):
        return points / np.sqrt(level)[..., None]
