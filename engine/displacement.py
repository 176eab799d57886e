"""Every fluid particle's displacement since t = 0, a sampler the scene asks for
(`run.record: displacement`): the self-diffusion coefficient is the slope of the mean-square
displacement, D = ⟨Δx_a²⟩ / (2 t) per component at long times.

The engine re-sorts the particles by cell every step, so the run carries each particle's
number (Simulation(track_particles=True)) and keeps, per number, the position it had after
the last step and the displacement summed since t = 0. A step's displacement is the minimum
image of the change of position along periodic axes (the positions are wrapped into the
shifted grid's frame every step; no particle flies half a box in one step), the plain change
across the walls: streaming, bounce-back and the walls' reflections all count.
"""

import numpy as np
from numba import njit

from .geometry import nearest

TAG_ROW = 6  # the state's row of particle numbers


@njit(cache=True)
def accumulate_displacements(state, geom, previous, displacement):
    """Add each particle's change of position since `previous` (3, n, by particle number) to
    its `displacement` (3, n), and make the current positions the previous ones."""
    periodic_y = not geom.walls
    for i in range(state.shape[1]):
        tag = int(state[TAG_ROW, i])
        d0 = nearest(state[0, i] - previous[0, tag], geom.lx, True)
        d1 = nearest(state[1, i] - previous[1, tag], geom.ly, periodic_y)
        d2 = nearest(state[2, i] - previous[2, tag], geom.lz, True)
        displacement[0, tag] += d0
        displacement[1, tag] += d1
        displacement[2, tag] += d2
        previous[0, tag] = state[0, i]
        previous[1, tag] = state[1, i]
        previous[2, tag] = state[2, i]


class DisplacementTracker:
    """Follows every particle of a Simulation built with track_particles=True (Runner.run
    calls `after_step` after each step)."""

    def __init__(self, sim):
        n = sim.n_particles
        tags = sim.tags
        self.previous = np.empty((3, n))
        self.previous[:, tags] = sim.state[0:3]
        self.displacement = np.zeros((3, n))

    def after_step(self, sim):
        accumulate_displacements(sim.state, sim.geometry, self.previous, self.displacement)

    def mean_square(self):
        """⟨Δx_a²⟩ over the particles, per component (3,)."""
        return np.mean(self.displacement**2, axis=1)

    def state_arrays(self):
        return {"displacement_previous": self.previous, "displacement_sum": self.displacement}

    def restore(self, arrays):
        self.previous = np.array(arrays["displacement_previous"], dtype=np.float64)
        self.displacement = np.array(arrays["displacement_sum"], dtype=np.float64)
