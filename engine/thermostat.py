"""Cell-level Maxwell-Boltzmann-scaling thermostat (Huang, Chatterji, Sutmann, Gompper &
Winkler, J. Comput. Phys. 229, 168 (2010)).

After the collision the relative velocities of a cell's N particles are scaled by
sqrt(E'/E), where E is their kinetic energy and E' is drawn from the canonical
distribution of the kinetic energy of f = 3(N - 1) degrees of freedom, a Gamma
distribution of shape f/2 and scale kT. The cell's momentum is untouched.
"""

import math

from numba import njit

from . import rng


@njit(cache=True, inline="always")
def mbs_scale_factor(sum_v2_rel, n, kT, seed, step, cell):
    """Factor for the relative velocities of a cell; sum_v2_rel = sum of |v_i - v_cm|^2 (m = 1)."""
    if n < 2.0 or sum_v2_rel <= 0.0:
        return 1.0
    energy = 0.5 * sum_v2_rel
    target = kT * rng.gamma(1.5 * (n - 1.0), seed, rng.THERMOSTAT, step, cell, 0)
    return math.sqrt(target / energy)
