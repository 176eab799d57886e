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
  discarded: the wall is infinitely heavy. They exist only as terms of their cell's sums.
"""

import math

from numba import njit

from . import rng
from .cell_sums import add_particle
from .geometry import wall_part


@njit(cache=True, inline="always")
def bounce_back(x0, x1, x2, v0, v1, v2, h, f0, f2, ly):
    """Resolve a crossing of y = 0 or y = Ly during the step just streamed.

    (x, v) is the free-flight end point and velocity, from the start velocity v - f h (the
    force f lies in the x-z plane: a force along y is refused with walls, so the flight along
    y is straight). At the crossing time t*, from the straight flight along y, the velocity
    is reversed; the particle flies on for h - t*. Returns the new (x, v).
    """
    wall = 0.0 if x1 < 0.0 else ly
    y_start = x1 - v1 * h
    t_hit = (wall - y_start) / v1  # in [0, h]
    rest = h - t_hit
    # x and z: uniformly accelerated by f, reversed at t*
    a0 = v0 - f0 * h
    xh0 = x0 - a0 * h - 0.5 * f0 * h * h + a0 * t_hit + 0.5 * f0 * t_hit * t_hit
    vh0 = -(a0 + f0 * t_hit)
    a2 = v2 - f2 * h
    xh2 = x2 - a2 * h - 0.5 * f2 * h * h + a2 * t_hit + 0.5 * f2 * t_hit * t_hit
    vh2 = -(a2 + f2 * t_hit)
    y = wall - v1 * rest  # reversed along y
    # guard against round-off leaving the particle a hair outside
    if y < 0.0:
        y = 0.0
    elif y > ly:
        y = ly
    return (xh0 + vh0 * rest + 0.5 * f0 * rest * rest, y, xh2 + vh2 * rest + 0.5 * f2 * rest * rest,
            vh0 + f0 * rest, -v1, vh2 + f2 * rest)


@njit(cache=True, fastmath={"contract"})
def add_wall_ghosts(s, j, stride, c, iy, shift_y, geom, density, kT, seed, step, exp_minus_mean):
    """Add the ghost particles of cut cell c (layer iy) to the sums of column j.

    A Poisson(density x wall volume) number of points, uniform in the wall part of the cell,
    with Maxwell-Boltzmann velocities of zero mean: a Poisson process of the fluid density in
    the wall region. Positions are in the cell's local coordinates u in [0, 1)^3 (the wall
    part of the layer: `geometry.wall_part`). Every cell of a layer has the same wall volume,
    so exp(-mean) comes in per layer.
    """
    u_lo, u_hi = wall_part(iy, shift_y, geom)
    width = u_hi - u_lo
    if width <= 0.0:
        return
    u, _ = rng.uniform2(seed, rng.WALL_GHOSTS, step, c, 0)
    count = rng.poisson_from_uniform(u, density * width, exp_minus_mean)
    sd = math.sqrt(kT)
    draw = 1
    for _ in range(count):
        # position from three words of one block, the velocity's three normals (ziggurat)
        # from its fourth word and two of the next block's
        r0, r1, r2, r3 = rng.words4(seed, rng.WALL_GHOSTS, step, c, draw)
        q0, q1, _, _ = rng.words4(seed, rng.WALL_GHOSTS, step, c, draw + 1)
        w0 = rng.normal_from_word(r3, seed, rng.WALL_GHOSTS, step, c, draw, 3)
        w1 = rng.normal_from_word(q0, seed, rng.WALL_GHOSTS, step, c, draw + 1, 0)
        w2 = rng.normal_from_word(q1, seed, rng.WALL_GHOSTS, step, c, draw + 1, 1)
        add_particle(s, j, stride, rng.unit_from_word(r0), u_lo + width * rng.unit_from_word(r1),
                     rng.unit_from_word(r2), sd * w0, sd * w1, sd * w2)
        draw += 2


@njit(cache=True)
def layer_exp_minus_mean(shift_y, geom, density):
    """exp(-density x wall volume) of the bottom and top layers' cells (Poisson's p(0))."""
    lo0, hi0 = wall_part(0, shift_y, geom)
    lo1, hi1 = wall_part(geom.ncy - 1, shift_y, geom)
    return math.exp(-density * max(hi0 - lo0, 0.0)), math.exp(-density * max(hi1 - lo1, 0.0))
