"""The spheroidal squirmer's prescribed surface velocity (paper Eq. 12).

In the body frame (swim axis +z), at a surface point with cylindrical coordinates (rho, z),

    u_sq = B1 (1 + beta z/bz) (rho/bx^2)/n_m * s,
    s = (z/bz^2 rho_hat - rho/bx^2 z_hat)/n_m,  n_m = sqrt((z/bz^2)^2 + (rho/bx^2)^2),

the tangential velocity that makes the body swim along +z (u_sq = -B1 z_hat at the
equator, 0 at the poles; for a sphere (B1 sin t + B2 sin t cos t) e_t, Blake's squirmer).
A point off the surface (a ghost particle, a fluid particle that entered the body) takes
the velocity of the surface point it projects to by scaling its body-frame position.
"""

import math

from numba import njit


@njit(cache=True, inline="always")
def surface_scale(p0, p1, p2, bz, bx):
    """Factor by which a body-frame point lies outside (> 1) or inside (< 1) the surface."""
    return math.sqrt((p0 * p0 + p1 * p1) / (bx * bx) + p2 * p2 / (bz * bz))


@njit(cache=True, inline="always")
def surface_velocity_body(p0, p1, p2, bz, bx, B1, B2):
    """u_sq (body frame) at the surface point that body-frame point p projects to."""
    scale = surface_scale(p0, p1, p2, bz, bx)
    if scale == 0.0:
        return 0.0, 0.0, 0.0
    p0 /= scale
    p1 /= scale
    p2 /= scale
    rho = math.sqrt(p0 * p0 + p1 * p1)
    if rho == 0.0:  # a pole
        return 0.0, 0.0, 0.0
    a = p2 / (bz * bz)
    c = rho / (bx * bx)
    nm2 = a * a + c * c
    amplitude = (B1 + B2 * p2 / bz) * c / nm2  # includes the 1/n_m of s
    # s = (a rho_hat - c z_hat)/n_m
    return amplitude * a * p0 / rho, amplitude * a * p1 / rho, -amplitude * c
