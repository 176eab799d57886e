"""No-slip slit walls at y = 0 and y = Ly (Lamura et al., Europhys. Lett. 56, 319 (2001)).

Two ingredients make the walls no-slip:

* bounce-back in the streaming step: a particle that crosses a wall within the step is
  put back at the crossing point with its velocity reversed, and streams on for the rest
  of the step;
* ghost particles in the collision step: the part of every cut cell that lies inside a
  wall is filled with virtual particles at the fluid's mean density with Maxwell-Boltzmann
  velocities of zero mean. Without them the cut cells average over fewer particles and the
  wall slips. Their positions matter for SRD+a (inertia tensor), so they are explicit
  points, drawn anew every step as a Poisson process of the fluid density in the wall
  region (expected count density x wall volume of the cell). Their velocity change is
  discarded: the wall is infinitely heavy.
"""

import math

from numba import njit

from . import rng
from .cell_sums import add_particle


@njit(cache=True, inline="always")
def bounce_back(x, v, i, h, f0, f1, f2, ly):
    """Resolve a crossing of y = 0 or y = Ly during the step just streamed.

    On entry x[i] is the free-flight end point from x0 = x[i] - v0 h - f h^2/2 with the
    start velocity v0 = v[i] - f h (the force f lies in the x-z plane; the scene rejects a
    force along y with walls, so the flight along y is straight). The crossing time t*
    follows from the straight flight along y; at t* the velocity is reversed.
    """
    y = x[i, 1]
    if y >= 0.0 and y <= ly:
        return
    vy = v[i, 1]  # unchanged by the force (f1 == 0)
    wall = 0.0 if y < 0.0 else ly
    y_start = y - vy * h
    t_hit = (wall - y_start) / vy  # in [0, h]
    rest = h - t_hit
    for a in range(3):
        f = f0 if a == 0 else (f1 if a == 1 else f2)
        v0 = v[i, a] - f * h
        x_hit = x[i, a] - v0 * h - 0.5 * f * h * h + v0 * t_hit + 0.5 * f * t_hit * t_hit
        v_hit = -(v0 + f * t_hit)
        x[i, a] = x_hit + v_hit * rest + 0.5 * f * rest * rest
        v[i, a] = v_hit + f * rest
    # guard against round-off leaving the particle a hair outside
    if x[i, 1] < 0.0:
        x[i, 1] = 0.0
    elif x[i, 1] > ly:
        x[i, 1] = ly


@njit(cache=True, inline="always")
def wall_fraction(iy, shift_y, ly):
    """Fraction of cell layer iy (covering [iy - 1 + s_y, iy + s_y)) that lies inside a wall."""
    lo = iy - 1 + shift_y
    hi = lo + 1.0
    inside = min(hi, ly) - max(lo, 0.0)
    if inside < 0.0:
        inside = 0.0
    return 1.0 - inside


@njit(cache=True, inline="always")
def accumulate_wall_ghosts(acc, cell, iy, shift_y, ly, density, kT, seed, step):
    """Add the ghost particles of a cut cell to the cell's collision sums `acc`.

    A Poisson(density x wall volume) number of points, uniform in the wall part of the cell,
    with Maxwell-Boltzmann velocities of zero mean: a Poisson process of the fluid density in
    the wall region. Positions are in the cell's local coordinates u in [0, 1)^3; the wall
    part is u_y in [0, -lo) below y = 0 and [Ly - lo, 1) above y = Ly (lo = layer bottom).
    """
    lo = iy - 1 + shift_y
    if lo < 0.0:
        u_lo, u_hi = 0.0, min(1.0, -lo)
    else:
        u_lo, u_hi = max(0.0, ly - lo), 1.0
    width = u_hi - u_lo
    if width <= 0.0:
        return
    count, draw = rng.poisson(density * width, seed, rng.WALL_GHOSTS, step, cell, 0)
    sd = math.sqrt(kT)
    for _ in range(count):
        # position from three words of one block, the velocity's three normals (ziggurat)
        # from its fourth word and two of the next block's
        r0, r1, r2, r3 = rng.words4(seed, rng.WALL_GHOSTS, step, cell, draw)
        s0, s1, _, _ = rng.words4(seed, rng.WALL_GHOSTS, step, cell, draw + 1)
        w0 = rng.normal_from_word(r3, seed, rng.WALL_GHOSTS, step, cell, draw, 3)
        w1 = rng.normal_from_word(s0, seed, rng.WALL_GHOSTS, step, cell, draw + 1, 0)
        w2 = rng.normal_from_word(s1, seed, rng.WALL_GHOSTS, step, cell, draw + 1, 1)
        add_particle(acc, rng.unit_from_word(r0), u_lo + width * rng.unit_from_word(r1),
                     rng.unit_from_word(r2), sd * w0, sd * w1, sd * w2)
        draw += 2
