"""A run: the fluid state and the operations of one MPC step, assembled from a scene.

One step is

    grid shift -> stream + bin -> cell lists (counting sort) -> collide (+ thermostat)

with the collision-cell grid shifted at random every step, and the particles physically
reordered by cell every `SORT_EVERY` steps so that a cell's particles sit close in memory.
Bodies add their free flight before the streaming (which bounces fluid off them) and, after
the fluid's collision, that of the cells they touch, with their ghost particles;
`Simulation.phases` lists the operations of a scene's step in order.
A component exists only if the scene asks for it (walls, the angular-momentum term,
the thermostat); `Simulation.components` names the ones assembled.
"""

import logging
import math

import numba
import numpy as np

from . import cells, collision, coupling, diagnostics, fluid, streaming
from .bodies import Bodies

log = logging.getLogger(__name__)

SORT_EVERY = 20  # steps between physical reorders by cell


class Simulation:
    """The state of a run and its step."""

    def __init__(self, scene):
        self.scene = scene
        fl = scene.fluid
        self.box = np.asarray(scene.box, dtype=np.float64)
        self.walls = bool(scene.has_walls)
        if self.walls and fl.force[1] != 0.0:
            raise ValueError(f"fluid.force = {list(fl.force)}: a force along y (normal to the walls) "
                             "is not supported with walls: slit")
        self.dt = float(fl.dt)
        self.kT = float(fl.kT)
        self.density = float(fl.density)
        self.seed = np.uint32(scene.run.seed)
        self.angular = fl.collision == "srd+a"
        self.thermostat = fl.thermostat == "mbs"
        self.force = np.asarray(fl.force, dtype=np.float64)
        if fl.kolmogorov is not None and self.walls:
            raise ValueError(f"fluid.kolmogorov = {fl.kolmogorov}: needs walls: none")
        # (amplitude, wavenumber) of f_x = A sin(k y), or () to call the constant-force kernel
        self.kolmogorov = () if fl.kolmogorov is None else (
            float(fl.kolmogorov.amplitude), fl.kolmogorov.wavenumber(float(self.box[1])))
        alpha = math.radians(fl.angle)
        self.cos_a, self.sin_a = math.cos(alpha), math.sin(alpha)
        self.grid = cells.CellGrid(scene.box, self.walls)
        self.step = 0
        self.bodies = Bodies(scene) if scene.has_bodies else None
        excluded = self.bodies.inside if self.bodies is not None else None
        self.x, self.v = fluid.initial_fluid(self.box, self.density, self.kT, self.seed, excluded)
        self._allocate()
        self.components = self._component_names()
        log.info("assembled: %s", ", ".join(self.components))

    def _component_names(self):
        names = ["streaming", "random grid shift", "srd+a collision" if self.angular else "srd collision"]
        if self.thermostat:
            names.append("mbs thermostat")
        if self.walls:
            names += ["slit bounce-back", "wall ghost particles"]
        else:
            names.append("periodic y")
        if np.any(self.force != 0.0):
            names.append("body force")
        if self.kolmogorov:
            names.append("kolmogorov force")
        if self.bodies is not None:
            squirmers = int(np.count_nonzero(self.bodies.geom[:, 2]))
            names += [f"{self.bodies.n} rigid bodies (Omelyan)", "body bounce-back", "body ghost particles"]
            if squirmers:
                names.append(f"squirming surface on {squirmers}")
            if self.bodies.has_steric:
                names.append("steric forces" + (" with wall potential" if self.bodies.wall_planes else ""))
        return names

    def _allocate(self):
        n = self.x.shape[0]
        ncells = self.grid.ncells
        self.nranges = numba.get_num_threads()
        self.cell = np.empty(n, dtype=np.int32)
        self.perm = np.empty(n, dtype=np.int32)
        self.cell_start = np.empty(ncells + 1, dtype=np.int32)
        self.counts = np.zeros((self.nranges, ncells), dtype=np.int32)
        self.cell_e2 = np.zeros(ncells)
        self.cell_dof = np.zeros(ncells)
        nchunks = (n + cells.CHUNK - 1) // cells.CHUNK
        self.profile_partial = np.zeros((nchunks, int(self.box[1]), 4))
        self._spare = np.empty_like(self.x)  # one spare row buffer: reorder x, then v, through it
        nb = 0 if self.bodies is None else self.bodies.n
        self.skip = np.zeros(ncells, dtype=np.uint8)
        self.transfer_stream = np.zeros((nchunks, nb, coupling.NTRANSFER))
        if nb:
            reach = self.bodies.geom[:, 0] + 1.0
            listed = int(np.sum((2 * reach + 3) ** 3))
            self.cell_list = np.empty(min(ncells, listed), dtype=np.int64)
            self.transfer_cells = np.zeros((self.cell_list.shape[0], nb, coupling.NTRANSFER))
        else:
            self._no_bodies = (np.zeros((0, 3)), np.zeros((0, 3, 3)), np.zeros((0, 4)))

    @property
    def n_particles(self):
        return self.x.shape[0]

    @property
    def time(self):
        return self.step * self.dt

    def do_step(self, sample=False):
        """Advance by one MPC step; with `sample`, record the cells' kinetic energies."""
        for _, phase in self.phases():
            phase(sample)

    def phases(self):
        """The step as (name, operation(sample)) pairs, in order; only what the scene needs.

        `do_step` runs them; `benchmarks/profile_step.py` times each one.
        """
        with_bodies = self.bodies is not None
        steps = [("grid shift", self._shift_grid)]
        if with_bodies:
            steps.append(("bodies: free flight + steric", self._move_bodies))
        steps += [("stream + bin" + (" + body bounce-back" if with_bodies else ""), self._stream),
                  ("counting sort", self._sort)]
        if with_bodies:
            steps.append(("list body cells", self._list_body_cells))
        steps.append(("collide" + (" + thermostat" if self.thermostat else ""), self._collide))
        if with_bodies:
            steps.append(("collide body cells (body ghosts)", self._collide_body_cells))
        steps.append(("end of step (+ reorder every %d)" % SORT_EVERY, self._end_step))
        return steps

    def _shift_grid(self, sample):
        if numba.get_num_threads() != self.nranges:
            self.nranges = numba.get_num_threads()
            self.counts = np.zeros((self.nranges, self.grid.ncells), dtype=np.int32)
        self._shift = cells.grid_shift(self.seed, self.step)

    def _move_bodies(self, sample):
        self.bodies.advance_free(self.dt)

    def _stream(self, sample):
        ncx, ncy, ncz = self.grid.shape
        b = self.bodies
        if b is not None:
            body_args = (b.n, b.C, b.D_new, b.C_half, b.D_half, b.U_half, b.W_half, b.geom)
            self.transfer_stream[:] = 0.0
        else:
            v3, m33, g4 = self._no_bodies
            body_args = (0, v3, m33, v3, m33, v3, v3, g4)
        streaming.stream_and_bin(self.x, self.v, self.dt, self.force, self.box, self.walls, self._shift,
                                 ncx, ncy, ncz, self.cell, self.counts, self.profile_partial,
                                 *body_args, self.transfer_stream, *self.kolmogorov)
        if b is not None:
            b.receive(coupling.sum_transfers(self.transfer_stream, self.transfer_stream.shape[0]))

    def _sort(self, sample):
        cells.build_cell_lists(self.cell, self.counts, self.cell_start, self.perm)

    def _list_body_cells(self, sample):
        ncx, ncy, ncz = self.grid.shape
        b = self.bodies
        self._nlisted = coupling.mark_body_cells(b.C, b.D_new, b.geom, self._shift, ncx, ncy, ncz,
                                                 self.walls, self.skip, self.cell_list)

    def _collide(self, sample):
        ncx, ncy, _ = self.grid.shape
        collision.collide(self.x, self.v, self.perm, self.cell_start, self._shift, ncx, ncy, self.box,
                          self.walls, self.angular, self.thermostat, self.cos_a, self.sin_a,
                          self.density, self.kT, self.seed, self.step, sample,
                          self.cell_e2, self.cell_dof, self.skip)

    def _collide_body_cells(self, sample):
        ncx, ncy, _ = self.grid.shape
        b = self.bodies
        nlisted = self._nlisted
        coupling.collide_body_cells(self.x, self.v, self.perm, self.cell_start, self._shift, ncx, ncy,
                                    self.box, self.walls, self.angular, self.thermostat,
                                    self.cos_a, self.sin_a, self.density, self.kT, self.seed,
                                    self.step, sample, self.cell_e2, self.cell_dof,
                                    self.cell_list, nlisted, b.C, b.D_new, b.U,
                                    b.angular_velocity(), b.geom, self.transfer_cells)
        b.receive(coupling.sum_transfers(self.transfer_cells, nlisted))
        self.skip[self.cell_list[:nlisted]] = 0
        b.wrap()

    def _end_step(self, sample):
        self.step += 1
        if self.step % SORT_EVERY == 0:
            self._reorder_by_cell()

    def _reorder_by_cell(self):
        cells.gather(self.perm, self.x, self._spare)
        self.x, self._spare = self._spare, self.x
        cells.gather(self.perm, self.v, self._spare)
        self.v, self._spare = self._spare, self.v

    # --- samples -------------------------------------------------------------------------

    def temperature(self):
        """kT of the last sampled step (see diagnostics.cell_temperature)."""
        return diagnostics.cell_temperature(self.cell_e2, self.cell_dof)

    def momentum(self):
        """Total momentum of the fluid and the bodies."""
        p = diagnostics.fluid_momentum(self.v)
        if self.bodies is not None:
            p = p + self.bodies.momentum()
        return p

    def take_velocity_profile(self):
        """Mean fluid velocity per y bin since the last call; resets the running sums."""
        prof = diagnostics.reduce_profile(self.profile_partial)
        self.profile_partial[:] = 0.0
        return prof

    # --- checkpoint state ----------------------------------------------------------------

    def state_arrays(self):
        arrays = {"x": self.x, "v": self.v, "profile_partial": self.profile_partial,
                  "step": np.array(self.step, dtype=np.int64)}
        if self.bodies is not None:
            arrays.update(self.bodies.state_arrays())
        return arrays

    def restore(self, arrays):
        if arrays["x"].shape != self.x.shape:
            raise ValueError(f"checkpoint holds {arrays['x'].shape[0]} particles, the scene {self.x.shape[0]}")
        self.x = np.ascontiguousarray(arrays["x"], dtype=np.float64)
        self.v = np.ascontiguousarray(arrays["v"], dtype=np.float64)
        self.profile_partial = np.ascontiguousarray(arrays["profile_partial"], dtype=np.float64)
        self.step = int(arrays["step"])
        if self.bodies is not None:
            self.bodies.restore(arrays)
