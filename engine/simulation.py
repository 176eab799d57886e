"""A run: the fluid state and the operations of one MPC step, assembled from a scene.

The particles are stored in the cell order of the current step's shifted grid, as the
contiguous rows of one array (`state[0:3]` positions, `state[3:6]` velocities, one row per
component, so that a loop over particles reads each component as one stream and can
vectorise). One step n is

    collide body cells (body ghosts) -> bodies' free flight to t + h (+ steric)
    -> list the next grid's body cells -> fluid pass: collide the other cells, fly, bin
    -> counting sort into the next grid's cell order

The fluid pass (`fluid_pass.collide_stream_bin`) collides step n and streams the flight of
step n + 1, so between steps the state is "streamed and binned, not yet collided"; the
constructor does the first flight. Observables are taken where the step's collision is
complete: the fluid's momentum and temperature inside the pass, the bodies after their
collision (`Bodies.sample`). `Simulation.phases` lists the operations of a scene's step in
order; a component exists only if the scene asks for it (walls, the angular-momentum term,
the thermostat, bodies), and `Simulation.components` names the ones assembled.
"""

import logging
import math

import numba
import numpy as np

from . import cells, coupling, diagnostics, fluid, fluid_pass, walls
from .bodies import Bodies
from .collision import FluidParams
from .geometry import box_lengths, make_geometry

log = logging.getLogger(__name__)


def fluid_params(scene):
    """The scene's fluid as the kernels' FluidParams."""
    fl = scene.fluid
    alpha = math.radians(fl.angle)
    amplitude, wavenumber = 0.0, 0.0
    if fl.kolmogorov is not None:
        amplitude, wavenumber = float(fl.kolmogorov.amplitude), fl.kolmogorov.wavenumber(float(scene.box[1]))
    return FluidParams(dt=float(fl.dt), kT=float(fl.kT), density=float(fl.density),
                       cos_a=math.cos(alpha), sin_a=math.sin(alpha), angular=fl.collision == "srd+a",
                       thermostat=fl.thermostat == "mbs", f0=float(fl.force[0]), f1=float(fl.force[1]),
                       f2=float(fl.force[2]), kolmogorov_amplitude=amplitude,
                       kolmogorov_wavenumber=wavenumber, seed=np.uint32(scene.run.seed))


class Simulation:
    """The state of a run and its step."""

    def __init__(self, scene, track_particles=False):
        """`track_particles`: carry every particle's number along the cell sorts (`tags`), for
        studies that follow particles (self-diffusion); it costs one more column of memory."""
        self.scene = scene
        self.track_particles = bool(track_particles)
        fl = scene.fluid
        self.geometry = make_geometry(scene.box, scene.has_walls)
        self.box = box_lengths(self.geometry)
        if self.geometry.walls and fl.force[1] != 0.0:
            raise ValueError(f"fluid.force = {list(fl.force)}: a force along y (normal to the walls) "
                             "is not supported with walls: slit")
        if fl.kolmogorov is not None and self.geometry.walls:
            raise ValueError(f"fluid.kolmogorov = {fl.kolmogorov}: needs walls: none")
        self.params = fluid_params(scene)
        self.dt = self.params.dt
        self.kT = self.params.kT
        self.density = self.params.density
        self.seed = self.params.seed
        self.step = 0
        self.bodies = Bodies(scene) if scene.has_bodies else None
        excluded = self.bodies.inside if self.bodies is not None else None
        x, v = fluid.initial_fluid(self.box, self.density, self.kT, self.seed, excluded)
        self._set_particles(x, v)
        if fl.shear_wave is not None:  # on the drawn velocities: its decay measures the viscosity
            k = fl.shear_wave.wavenumber(self.box[1])
            self.state[3] += fl.shear_wave.amplitude * np.sin(k * self.state[1])
        self.components = self._component_names()
        log.info("assembled: %s", ", ".join(self.components))

    def _component_names(self):
        p = self.params
        names = ["streaming", "random grid shift", "srd+a collision" if p.angular else "srd collision"]
        if p.thermostat:
            names.append("mbs thermostat")
        if self.geometry.walls:
            names += ["slit bounce-back", "wall ghost particles"]
        else:
            names.append("periodic y")
        if (p.f0, p.f1, p.f2) != (0.0, 0.0, 0.0):
            names.append("body force")
        if p.kolmogorov_amplitude != 0.0:
            names.append("kolmogorov force")
        if self.bodies is not None:
            squirmers = int(np.count_nonzero(self.bodies.B1))
            names += [f"{self.bodies.n} rigid bodies (Omelyan)", "body bounce-back", "body ghost particles"]
            if squirmers:
                names.append(f"squirming surface on {squirmers}")
            if self.bodies.has_steric:
                walls = " with wall potential" if self.bodies.steric_params.wall_planes else ""
                names.append("steric forces" + walls)
        return names

    # --- particles -----------------------------------------------------------------------

    def _stack(self, x, v):
        """The state (6 or 7, n) of positions and velocities (n, 3): one row per component,
        plus the particles' numbers as a 7th row with track_particles."""
        rows = [np.asarray(x, dtype=np.float64).T, np.asarray(v, dtype=np.float64).T]
        if self.track_particles:
            rows.append(np.arange(x.shape[0], dtype=np.float64)[None, :])
        return np.ascontiguousarray(np.vstack(rows))

    def _set_particles(self, x, v):
        """Take positions and velocities (n, 3) at the start of step `self.step`, before its
        flight: allocate, sort, and fly them into the step's grid."""
        g = self.geometry
        self.state = self._stack(x, v)
        self._spare = np.empty_like(self.state)
        self.cell_start = np.zeros(g.ncells + 1, dtype=np.int64)
        self._spare_start = np.zeros(g.ncells + 1, dtype=np.int64)
        self.nchunks = fluid_pass.n_chunks(g.ncells)
        self._set_ranges()
        nb = 0 if self.bodies is None else self.bodies.n
        self.profile_partial = np.zeros((self.nchunks, int(self.box[1]), 4))
        self._momentum_partial = np.zeros((self.nchunks, 3))
        self._heat_partial = np.zeros((self.nchunks, 2))
        self._transfer = np.zeros((self.nchunks, nb, coupling.NTRANSFER))
        self._pack = np.zeros((nb, coupling.NPACK))
        listed = 0
        if nb:
            reach = self.bodies.bz + 1.0
            listed = min(g.ncells, int(np.sum((2 * reach + 3) ** 3)))
        self._body_cells_now = BodyCells(g.ncells, listed, nb)
        self._body_cells_next = BodyCells(g.ncells, listed, nb)
        self._sampled = None
        # any cell order will do for a pass that only flies: take the unshifted grid
        self._shift = np.zeros(3)
        self._resort()
        self._fly_into(self.step)

    def _set_ranges(self):
        """Thread ranges of whole chunks: as many as threads, never more than chunks; and the
        binning of the particles into the next grid (`cells.Binning`) for that many ranges."""
        self.nranges = max(1, min(numba.get_num_threads(), self.nchunks))
        self.binning = cells.make_binning(self.nranges, self.geometry.ncells, self.n_particles)

    def _range_bounds(self):
        """The particles of each thread range of the fluid pass (whole chunks of cells)."""
        ncells = self.geometry.ncells
        first_cells = [fluid_pass.chunk_cells(t * self.nchunks // self.nranges, ncells)[0]
                       for t in range(self.nranges + 1)]
        return self.cell_start[first_cells]

    def _sort(self, bounds):
        """Move the particles into the cell order of the grid they are binned into
        (self.binning, ranges of particles `bounds`)."""
        cells.sort_by_cell(self.state, self._spare, bounds, self.binning, self._spare_start)
        self.state, self._spare = self._spare, self.state
        self.cell_start, self._spare_start = self._spare_start, self.cell_start

    def _resort(self):
        """Sort particles in any order into the current grid's cell order."""
        n = self.n_particles
        bounds = np.array([t * n // self.nranges for t in range(self.nranges + 1)], dtype=np.int64)
        cells.into_grid_frame(self.state, self.geometry, self._shift, bounds, self.binning)
        self._sort(bounds)

    @property
    def x(self):
        """Positions (n, 3), streamed into the current step: a view of the state, in the frame
        of the current grid ([s, L + s) along periodic axes). Assign to it (`sim.x = ...`)
        rather than edit it in place, so that the cell order is redone."""
        return self.state[0:3].T

    @x.setter
    def x(self, value):
        self._check_shape(value)
        self.state[0:3] = np.asarray(value).T
        self._resort()

    @property
    def v(self):
        """Velocities (n, 3), not yet collided in the current step: a writable view."""
        return self.state[3:6].T

    @v.setter
    def v(self, value):
        self._check_shape(value)
        self.state[3:6] = np.asarray(value).T

    def _check_shape(self, value):
        if np.shape(value) != (self.n_particles, 3):
            raise ValueError(f"shape {np.shape(value)} for {self.n_particles} particles: "
                             "use replace_particles(x, v) to change their number")

    def replace_particles(self, x, v):
        """Replace the fluid (positions and velocities (n, 3), any n) in the current step."""
        self.state = self._stack(np.asarray(x, dtype=np.float64), np.asarray(v, dtype=np.float64))
        self._spare = np.empty_like(self.state)
        self._set_ranges()
        self._resort()

    @property
    def tags(self):
        """The particles' numbers (0 .. n - 1, as first drawn) in storage order: row i of x
        and v is particle tags[i]. Only with track_particles=True."""
        if not self.track_particles:
            raise AttributeError("tags: construct the Simulation with track_particles=True")
        return self.state[6].astype(np.int64)

    def memory_bytes(self):
        """Bytes held by the run's arrays (fluid, cells, bodies), each array counted once."""
        seen = {}
        holders = [self, self._body_cells_now, self._body_cells_next]
        if self.bodies is not None:
            holders.append(self.bodies)
        for holder in holders:
            for value in vars(holder).values():
                if isinstance(value, np.ndarray):
                    seen[id(value)] = value.nbytes
        return sum(seen.values())

    @property
    def n_particles(self):
        return self.state.shape[1]

    @property
    def time(self):
        return self.step * self.dt

    # --- the step ------------------------------------------------------------------------

    def do_step(self, sample=False):
        """Advance by one MPC step; with `sample`, record the step's observables."""
        for _, phase in self.phases():
            phase(sample)

    def phases(self):
        """The step as (name, operation(sample)) pairs, in order; only what the scene needs.

        `do_step` runs them; `benchmarks/profile_step.py` times each one.
        """
        steps = []
        if self.bodies is not None:
            steps += [("collide body cells (body ghosts)", self._collide_body_cells),
                      ("bodies: free flight + steric", self._move_bodies),
                      ("list the next grid's body cells", self._list_next_body_cells)]
        name = "collide" + (" + thermostat" if self.params.thermostat else "") + " + fly + bin"
        if self.bodies is not None:
            name += " + body bounce-back"
        steps += [(name, self._fluid_step), ("counting sort", self._sort_step)]
        return steps

    def synchronize(self):
        """Wait until the step's work is done (a GPU's kernels run asynchronously; on the CPU
        it is done when do_step returns)."""

    def _collide_body_cells(self, sample):
        b = self.bodies
        now = self._body_cells_now
        b.fill_pack(self._pack)
        what = fluid_pass.PassStep(self.step, self._shift, self._shift, self._wall_exp(), True, False, sample)
        coupling.collide_body_cells(self.state, self.cell_start, self.geometry, self.params, what, self._pack,
                                    now.listed())
        b.receive(coupling.sum_rows(now.transfer, now.n))
        b.wrap()
        b.end_step()

    def _move_bodies(self, sample):
        self.bodies.advance_free(self.dt)

    def _list_next_body_cells(self, sample):
        self._list_body_cells(self._body_cells_next, self.step + 1)

    def _list_body_cells(self, into, step):
        """The cells of step's grid that may hold part of a body (bodies at t + h): they
        collide with body ghosts in that step, and a particle that flies into one may have
        entered a body."""
        self.bodies.fill_pack(self._pack)
        shift = cells.grid_shift(self.seed, step)
        into.n = coupling.mark_body_cells(self._pack, *shift, self.geometry, into.flags, into.cells)

    def _wall_exp(self):
        if not self.geometry.walls:
            return np.ones(2)
        return np.array(walls.layer_exp_minus_mean(self._shift[1], self.geometry, self.density))

    def _fluid_step(self, sample):
        self._fluid_pass(self.step + 1, collide=True, sample=sample)

    def _fly_into(self, step):
        """The first flight of a run (or of restored particles): into step's grid."""
        if self.bodies is not None:
            self.bodies.advance_free(self.dt)
            self._list_body_cells(self._body_cells_next, step)
        self._fluid_pass(step, collide=False, sample=False)
        self._sort_into_next()

    def _fluid_pass(self, next_step, collide, sample):
        """Collide the current step (unless `collide` is False), fly, bin into next_step's grid."""
        self._next_shift = cells.grid_shift(self.seed, next_step)
        now = self._body_cells_now
        if sample:
            self._momentum_partial[:] = 0.0
            self._heat_partial[:] = 0.0
        if self.bodies is not None:
            self._transfer[:] = 0.0
            self.bodies.fill_pack(self._pack)
        self._run_pass(self._next_shift, collide, True, sample)
        if self.bodies is not None:
            self.bodies.receive(coupling.sum_rows(self._transfer, self.nchunks))
        if sample:
            heat = coupling.sum_rows(self._heat_partial, self.nchunks)
            if self.bodies is not None:
                heat += coupling.sum_rows(now.heat, now.n)
            self._sampled = {"momentum": coupling.sum_rows(self._momentum_partial, self.nchunks),
                             "heat": heat}
            if self.bodies is not None:
                self._sampled["momentum"] = self._sampled["momentum"] + self.bodies.sampled_momentum()

    def _run_pass(self, next_shift, collide, stream, sample):
        what = fluid_pass.PassStep(self.step, self._shift, next_shift, self._wall_exp(), collide, stream, sample)
        bodies = fluid_pass.BodyCellFlags(self._body_cells_now.flags, self._body_cells_next.flags, self._pack)
        out = fluid_pass.PassSums(self.profile_partial, self._momentum_partial, self._heat_partial, self._transfer)
        fluid_pass.collide_stream_bin(self.state, self.cell_start, self.binning, self.geometry, self.params, what,
                                      bodies, out)

    def _sort_step(self, sample):
        self._sort_into_next()
        self.step += 1

    def _sort_into_next(self):
        self._sort(self._range_bounds())
        self._shift = self._next_shift
        self._body_cells_now.clear()
        self._body_cells_now, self._body_cells_next = self._body_cells_next, self._body_cells_now
        if numba.get_num_threads() != self.nranges:
            self._set_ranges()

    @property
    def grid_shift(self):
        """The current step's grid shift s: cell c holds the rows cell_start[c]:cell_start[c + 1]."""
        return self._shift.copy()

    def collide_in_place(self):
        """Collide the current step's cells without the flight that follows: velocities change,
        positions and the cell order stay. For tests and studies of the collision rule in a
        scene without bodies; a following `do_step` would collide the same step again."""
        if self.bodies is not None:
            raise ValueError("collide_in_place: the scene has bodies (their cells collide with body ghosts)")
        self._run_pass(self._shift, collide=True, stream=False, sample=False)

    def fly_in_place(self):
        """The flight of one step alone (no collision), into the next step's grid and its cell
        order; for tests of the streaming in a scene without bodies."""
        if self.bodies is not None:
            raise ValueError("fly_in_place: the scene has bodies")
        self._fluid_pass(self.step + 1, collide=False, sample=False)
        self._sort_into_next()
        self.step += 1

    # --- samples -------------------------------------------------------------------------

    def temperature(self):
        """kT of the last sampled step: sum |v - v_cm|^2 / sum 3 (N_c - 1) over the cells
        after their collision, the estimator the cell-level thermostat controls."""
        if self._sampled is None:
            return np.nan
        e2, dof = self._sampled["heat"]
        return e2 / dof if dof > 0.0 else np.nan

    def kinetic_temperature(self):
        """The fluid's kinetic temperature in the current state: sum |v - u|^2 / (3 (N - n_bins)),
        u the mean velocity of the particle's y layer in a slit, the mean velocity in a
        periodic box (`diagnostics.kinetic_temperature`)."""
        return diagnostics.kinetic_temperature(self.state, self.geometry)

    def shear_wave_amplitude(self):
        """2 ⟨v_x sin(k y)⟩ over the fluid particles, k the wavenumber of the scene's
        fluid.shear_wave: the amplitude of that wave in the current state."""
        k = self.scene.fluid.shear_wave.wavenumber(self.box[1])
        return 2.0 * float(np.mean(self.state[3] * np.sin(k * self.state[1])))

    def sampled_momentum(self):
        """Total momentum of the fluid and the bodies after the last sampled step's collision."""
        return None if self._sampled is None else self._sampled["momentum"].copy()

    def momentum(self):
        """Total momentum of the fluid and the bodies in the current state."""
        p = diagnostics.fluid_momentum(self.state)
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
        arrays = {"particles": self.state, "profile_partial": self.profile_partial,
                  "step": np.array(self.step, dtype=np.int64)}
        if self.bodies is not None:
            arrays.update(self.bodies.state_arrays())
        return arrays

    def restore(self, arrays):
        state = arrays["particles"]
        if state.shape != self.state.shape:
            raise ValueError(f"checkpoint holds particle rows of shape {state.shape}, the scene "
                             f"{self.state.shape} ({self.n_particles} particles)")
        self.step = int(arrays["step"])
        self._shift = cells.grid_shift(self.seed, self.step)
        self.state = np.ascontiguousarray(state, dtype=np.float64)
        self._spare = np.empty_like(self.state)
        self._resort()  # already in this order: the sort leaves it as it is
        self.profile_partial = np.ascontiguousarray(arrays["profile_partial"], dtype=np.float64)
        self._sampled = None
        if self.bodies is not None:
            self.bodies.restore(arrays)
            self._body_cells_now.clear()
            self._list_body_cells(self._body_cells_now, self.step)


class BodyCells:
    """The cells of one grid that touch a body: flags, ascending list, and per listed cell
    what the body ghosts gave (transfer) and the cell's temperature sample (heat)."""

    def __init__(self, ncells, capacity, nbodies):
        self.flags = np.zeros(ncells, dtype=np.uint8)
        self.cells = np.zeros(capacity, dtype=np.int64)
        self.n = 0
        self.transfer = np.zeros((capacity, nbodies, coupling.NTRANSFER))
        self.heat = np.zeros((capacity, 2))

    def clear(self):
        coupling.clear_body_cells(self.flags, self.cells, self.n)
        self.n = 0

    def listed(self):
        """The listed cells as the body-cell collision takes them (`coupling.ListedCells`)."""
        return coupling.ListedCells(self.cells, self.n, self.transfer, self.heat)
