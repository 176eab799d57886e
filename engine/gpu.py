"""The fluid's step on a GPU (numba-cuda): `python -m engine run SCENE --device gpu`.

One physics, two targets: every per-particle and per-cell formula here is the CPU engine's
own `@njit` function (the flight `fluid_pass.fly`, `geometry.cell_of`, the sums
`cell_sums.add_particle`, the rule `collision.cell_rule_exact` with its Philox axis and
thermostat draw, `collision.collided`); numba-cuda compiles a CPU function called from a
CUDA kernel as a device function. The same counter-based random numbers (seed, purpose,
step, cell) are drawn, so a GPU step agrees with the CPU step up to floating-point rounding
(both contract a * b + c into fused multiply-adds, not always the same ones; the simulator
not at all; Kolmogorov forcing takes the device's sine).

What this module adds is the parallel layout, one thread per cell or per particle:

    collide   one thread per cell: its 23 sums over its particles in storage order (and over
              a cut cell's wall ghosts, `walls.add_wall_ghosts`: the same numbers), its rule
              (the exact scalar samplers: the same rule as the CPU's vector loop), its
              particles' new velocities; the cell's share of the velocity profile added to
              its running row (a layer's two bins do not move with the grid shift), and on
              sampled steps its momentum and temperature terms, into per-cell rows
    fly       one thread per particle: the flight into the next grid and its cell there;
              the histogram by integer atomics (exact, so deterministic)
    scan      the histogram's exclusive prefix, the next grid's cell starts: chunk totals, their
              prefix in one block, then each chunk's cells
    place     every particle into its cell's range by an integer atomic: an order within
              each cell that depends on thread timing, so then
    order     one thread per cell sorts its range by the particles' storage index: the
              stable counting sort of the CPU engine (`cells.sort_by_cell`), the same order
    gather    every row moved into the new order

Floating-point sums are never taken by atomics: per-cell and per-chunk rows are reduced on
the device in a fixed order (`sum_rows`, the profile by layer), so a run is deterministic on
a given device and only the sums travel to the host.

With bodies, each step also collides the listed body cells first (`body_cells`, one thread
per listed cell: fluid, wall ghosts and body ghosts, what each body's ghosts gained into
per-cell rows), and the flight bounces particles off bodies, each bounced particle's transfer
kept in its row (`bounce_sums` adds them per chunk, in order); the bodies' motion, steric
forces and the listing of the next grid's body cells stay on the host, as on the CPU.

Scenes the GPU cannot run (more bodies or ghosts than a thread holds) are refused before any
work (`unsupported`), saying why.
"""

import contextlib
import math

import numba
import numpy as np
from numba import cuda, float64
from numba.extending import register_jitable

from . import cells, coupling, diagnostics, fluid_pass
from .cell_sums import NSUMS, add_particle
from .collision import NRULE, R_E2, R_KAPPA, cell_rule, cell_rule_exact, collided
from .coupling import (NTRANSFER, _draw_body_ghosts, add_transfer, bounce_off_bodies, cell_centre_from,
                       ghost_cap, may_touch_body)
from .geometry import cell_corner, cell_layer, cell_of, is_cut_layer
from .simulation import Simulation
from .walls import add_wall_ghosts

# Threads per block. No result depends on them (a thread's work is one cell or one particle,
# and the scan's partial sums are integers); numba's simulator runs every thread as a Python
# thread, so it gets small blocks.
SIMULATOR = bool(numba.config.ENABLE_CUDASIM)
THREADS_PER_BLOCK = 32 if SIMULATOR else 128
SCAN_THREADS = 32 if SIMULATOR else 256  # one block of the prefix of the chunks' totals
SCAN_CHUNK = 16 if SIMULATOR else 256  # cells whose histogram one thread adds up, then fills in
SUM_CHUNK = 16 if SIMULATOR else 512  # rows one thread adds up, in order, in a reduction's first pass
NPROFILE = 8  # a cell's share of the velocity profile: (sum v, count) below and above its bin edge
MAX_BODIES = 8  # bodies a bounce-back thread holds the transfer of (a local array)
MAX_GHOSTS = 512  # body ghosts a body cell's thread holds (a local array): candidates per body and cell
BOUNCE_CHUNK = 256  # particles whose bounce-back transfers one thread sums, in order


if SIMULATOR:
    def _raw(a):
        """The numpy array behind the simulator's device array, for the CPU's compiled functions
        that the kernels call with it (on a device, the array itself)."""
        return a._item._ary
else:
    @register_jitable
    def _raw(a):
        return a


def unsupported(scene):
    """Why the GPU cannot run `scene` (None if it can): checked before any work."""
    if scene.has_bodies:
        nb = len(scene.bodies)
        if nb > MAX_BODIES or nb * ghost_cap(scene.fluid.density) > MAX_GHOSTS:
            return (f"{nb} bodies at fluid.density = {scene.fluid.density}: a GPU thread holds the ghosts of at "
                    f"most {MAX_GHOSTS} candidates ({ghost_cap(scene.fluid.density)} per body here) and the "
                    f"bounce-back of at most {MAX_BODIES} bodies")
    return None


def cuda_module():
    """numba's CUDA target (numba-cuda, or its simulator with NUMBA_ENABLE_CUDASIM=1), or an
    error that says why there is none."""
    if not cuda.is_available():
        raise RuntimeError("--device gpu: no CUDA device found (numba.cuda.is_available() is False; "
                           "NUMBA_ENABLE_CUDASIM=1 runs the GPU code in numba's simulator, slowly)")
    return cuda


_KERNELS = None


def kernels():
    """The kernels, compiled on first use (importing this module needs no GPU)."""
    global _KERNELS
    if _KERNELS is None:
        cuda_module()
        _KERNELS = _build_kernels()
    return _KERNELS


def _build_kernels():
    # `cuda` is this module's global: the simulator swaps it for its own in the kernels

    @cuda.jit(cache=True)
    def collide(p, cell_start, done, geom, fluid, step, s0, s1, s2, wall_exp, sample, cell_profile, cell_heat,
                cell_momentum):
        """One thread per cell: sums (and a cut cell's wall ghosts), rule, collided velocities,
        and the cell's sample rows. wall_exp: `walls.layer_exp_minus_mean` of the step;
        done[c]: the cell touches a body and was collided already (`body_cells`)."""
        c = cuda.grid(1)
        if c >= geom.ncells:
            return
        start, end = cell_start[c], cell_start[c + 1]
        ix = c % geom.ncx
        iy = (c // geom.ncx) % geom.ncy
        iz = c // (geom.ncx * geom.ncy)
        k0, k1, k2 = ix + s0, iy - (1.0 if geom.walls else 0.0) + s1, iz + s2  # the cell's corner
        edge = math.floor(k1) + 1.0  # particles at or above it go to the upper y bin
        s = cuda.local.array(NSUMS, float64)
        r = cuda.local.array(NRULE, float64)
        prof = cuda.local.array(NPROFILE, float64)
        for k in range(NSUMS):
            s[k] = 0.0
        for k in range(NPROFILE):
            prof[k] = 0.0
        for i in range(start, end):
            w0, w1, w2 = p[3, i], p[4, i], p[5, i]
            add_particle(s, 0, 1, p[0, i] - k0, p[1, i] - k1, p[2, i] - k2, w0, w1, w2)
            up = 4 if p[1, i] >= edge else 0
            prof[up + 0] += w0
            prof[up + 1] += w1
            prof[up + 2] += w2
            prof[up + 3] += 1.0
        for k in range(NPROFILE):  # running sums since the profile was last taken
            cell_profile[c, k] += prof[k]
        kappa = -1.0
        if done[c] == 0:
            if is_cut_layer(iy, geom) and end > start:
                add_wall_ghosts(s, 0, 1, c, iy, s1, geom, fluid.density, fluid.kT, fluid.seed, step, wall_exp)
            cell_rule_exact(s, r, 0, 1, c, step, fluid)
            kappa = r[R_KAPPA]
        m0 = m1 = m2 = 0.0
        if kappa >= 0.0:
            rule = cell_rule(r, 0, 1, kappa, k0, k1, k2)
            for i in range(start, end):
                w0, w1, w2 = collided(rule, p[0, i], p[1, i], p[2, i], p[3, i], p[4, i], p[5, i])
                p[3, i], p[4, i], p[5, i] = w0, w1, w2
                m0 += w0
                m1 += w1
                m2 += w2
        else:
            for i in range(start, end):
                m0 += p[3, i]
                m1 += p[4, i]
                m2 += p[5, i]
        if sample:
            cell_momentum[c, 0], cell_momentum[c, 1], cell_momentum[c, 2] = m0, m1, m2
            cell_heat[c, 0] = r[R_E2] if kappa >= 0.0 else 0.0
            cell_heat[c, 1] = 3.0 * (s[0] - 1.0) if kappa >= 0.0 else 0.0

    @cuda.jit(cache=True)
    def layer_rows(cell_profile, geom, rows):
        """One thread per y layer: its cells' profile rows summed in cell order (each thread
        its own row: the host adds the rows to the bins, `GpuSimulation._profile_bins`)."""
        iy = cuda.grid(1)
        if iy >= geom.ncy:
            return
        for k in range(NPROFILE):
            rows[iy, k] = 0.0
        for iz in range(geom.ncz):
            row = (iz * geom.ncy + iy) * geom.ncx
            for ix in range(geom.ncx):
                for k in range(NPROFILE):
                    rows[iy, k] += cell_profile[row + ix, k]

    @cuda.jit(cache=True)
    def zero_float(a):
        i = cuda.grid(1)
        if i < a.shape[0]:
            for k in range(a.shape[1]):
                a[i, k] = 0.0

    @cuda.jit(cache=True)
    def fly(p, geom, fluid, t0, t1, t2, cell, counts, near_body, pack, rows, hit):
        """One thread per particle: the flight into the grid shifted by t, the bounce-back off
        a body if it ends in a cell near one (near_body; what it gave the body into rows[i],
        hit[i] = 1), its cell there, the histogram."""
        i = cuda.grid(1)
        if i >= p.shape[1]:
            return
        x0, x1, x2, v0, v1, v2 = fluid_pass.fly(p[0, i], p[1, i], p[2, i], p[3, i], p[4, i], p[5, i], geom, fluid,
                                                t0, t1, t2)
        c = cell_of(x0, x1, x2, t0, t1, t2, geom)
        nb = pack.shape[0]
        if nb > 0:
            pack = _raw(pack)
            hit[i] = 0
            if near_body[c] != 0:
                given = cuda.local.array((1, MAX_BODIES, NTRANSFER), float64)
                for b in range(nb):
                    for m in range(NTRANSFER):
                        given[0, b, m] = 0.0
                bounced, x0, x1, x2, v0, v1, v2 = bounce_off_bodies(x0, x1, x2, v0, v1, v2, fluid.dt, geom, pack,
                                                                     given, 0)
                if bounced:
                    x0, x1, x2, c = fluid_pass.back_into_grid(x0, x1, x2, t0, t1, t2, geom)
                    for b in range(nb):
                        for m in range(NTRANSFER):
                            rows[i, b, m] = given[0, b, m]
                    hit[i] = 1
        p[0, i], p[1, i], p[2, i] = x0, x1, x2
        p[3, i], p[4, i], p[5, i] = v0, v1, v2
        cell[i] = c
        cuda.atomic.add(counts, c, 1)

    @cuda.jit(cache=True)
    def scan(counts, cell_start):
        """One block: cell_start = the exclusive prefix of counts (cell_start[n] = the total)."""
        partial = cuda.shared.array(SCAN_THREADS, dtype=np.int64)
        t = cuda.threadIdx.x
        n = counts.shape[0]
        per = (n + SCAN_THREADS - 1) // SCAN_THREADS
        lo = min(n, t * per)
        hi = min(n, lo + per)
        total = 0
        for c in range(lo, hi):
            total += counts[c]
        partial[t] = total
        cuda.syncthreads()
        if t == 0:
            running = 0
            for k in range(SCAN_THREADS):
                here = partial[k]
                partial[k] = running
                running += here
            cell_start[n] = running
        cuda.syncthreads()
        running = partial[t]
        for c in range(lo, hi):
            cell_start[c] = running
            running += counts[c]

    @cuda.jit(cache=True)
    def chunk_totals(counts, totals):
        """One thread per chunk of SCAN_CHUNK cells: its particles, the prefix's first pass."""
        t = cuda.grid(1)
        if t >= totals.shape[0]:
            return
        total = 0
        for c in range(t * SCAN_CHUNK, min(counts.shape[0], (t + 1) * SCAN_CHUNK)):
            total += counts[c]
        totals[t] = total

    @cuda.jit(cache=True)
    def chunk_starts(counts, offsets, cell_start):
        """One thread per chunk: its cells' starts from the chunk's offset (the prefix of the
        totals, `scan`); the last thread writes the end."""
        t = cuda.grid(1)
        nchunks = offsets.shape[0] - 1
        if t >= nchunks:
            return
        running = offsets[t]
        for c in range(t * SCAN_CHUNK, min(counts.shape[0], (t + 1) * SCAN_CHUNK)):
            cell_start[c] = running
            running += counts[c]
        if t == nchunks - 1:
            cell_start[counts.shape[0]] = offsets[nchunks]

    @cuda.jit(cache=True)
    def place(cell, cell_start, fill, order):
        """One thread per particle: a slot in its cell's range (in an order of thread timing)."""
        i = cuda.grid(1)
        if i >= cell.shape[0]:
            return
        c = cell[i]
        order[cell_start[c] + cuda.atomic.add(fill, c, 1)] = i

    @cuda.jit(cache=True)
    def sort_cells(cell_start, order):
        """One thread per cell: its range of `order` sorted ascending (insertion sort: a cell
        holds about ten particles), which makes the counting sort stable."""
        c = cuda.grid(1)
        if c >= cell_start.shape[0] - 1:
            return
        lo, hi = cell_start[c], cell_start[c + 1]
        for a in range(lo + 1, hi):
            key = order[a]
            b = a - 1
            while b >= lo and order[b] > key:
                order[b + 1] = order[b]
                b -= 1
            order[b + 1] = key

    @cuda.jit(cache=True)
    def gather(src, order, dst):
        """One thread per particle slot: every row of the particle that goes there."""
        j = cuda.grid(1)
        if j >= order.shape[0]:
            return
        i = order[j]
        for row in range(src.shape[0]):
            dst[row, j] = src[row, i]

    @cuda.jit(cache=True)
    def body_cells(p, cell_start, geom, fluid, step, s0, s1, s2, wall_exp, pack, listed, n, transfer, heat):
        """One thread per listed body cell (`coupling._collide_body_unit`, cell by cell): the
        sums of its fluid, its wall ghosts and its body ghosts, in that order; the rule; the
        fluid's new velocities; what each body's ghosts gained into transfer[k, body], the
        cell's temperature terms into heat[k]."""
        k = cuda.grid(1)
        if k >= n:
            return
        c = listed[k]
        pack = _raw(pack)
        transfer = _raw(transfer)
        nb = pack.shape[0]
        s = cuda.local.array(NSUMS, float64)
        r = cuda.local.array(NRULE, float64)
        ghost = cuda.local.array((9, MAX_GHOSTS), float64)
        owner = cuda.local.array(MAX_GHOSTS, np.int64)
        for m in range(NSUMS):
            s[m] = 0.0
        for b in range(nb):
            for m in range(NTRANSFER):
                transfer[k, b, m] = 0.0
        heat[k, 0] = 0.0
        heat[k, 1] = 0.0
        start, end = cell_start[c], cell_start[c + 1]
        k0, k1, k2 = cell_corner(c, s0, s1, s2, geom)
        for i in range(start, end):
            add_particle(s, 0, 1, p[0, i] - k0, p[1, i] - k1, p[2, i] - k2, p[3, i], p[4, i], p[5, i])
        iy = cell_layer(c, geom)
        if is_cut_layer(iy, geom):
            add_wall_ghosts(s, 0, 1, c, iy, s1, geom, fluid.density, fluid.kT, fluid.seed, step, wall_exp)
        cap = ghost_cap(fluid.density)
        exp_minus_density = math.exp(-fluid.density)
        ng = 0
        for b in range(nb):
            e0, e1, e2 = cell_centre_from(pack, b, k0, k1, k2, geom)
            if may_touch_body(e0, e1, e2, pack, b):
                ng = _draw_body_ghosts(0, c, b, e0, e1, e2, pack, fluid, step, exp_minus_density, cap, s, 1, ghost,
                                       owner, ng)
        cell_rule_exact(s, r, 0, 1, c, step, fluid)
        kappa = r[R_KAPPA]
        if kappa < 0.0:
            return
        if end > start:  # ghosts only: no fluid to take the temperature of
            heat[k, 0] = r[R_E2]
            heat[k, 1] = 3.0 * (s[0] - 1.0)
        held = cell_rule(r, 0, 1, kappa, k0, k1, k2)
        for i in range(start, end):
            p[3, i], p[4, i], p[5, i] = collided(held, p[0, i], p[1, i], p[2, i], p[3, i], p[4, i], p[5, i])
        in_cell = cell_rule(r, 0, 1, kappa, 0.0, 0.0, 0.0)  # ghosts are drawn in local coordinates
        for g in range(ng):
            n0, n1, n2 = collided(in_cell, ghost[0, g], ghost[1, g], ghost[2, g], ghost[3, g], ghost[4, g],
                                  ghost[5, g])
            add_transfer(transfer, k, owner[g], ghost[6, g], ghost[7, g], ghost[8, g],
                         n0 - ghost[3, g], n1 - ghost[4, g], n2 - ghost[5, g])

    @cuda.jit(cache=True)
    def bounce_sums(rows, hit, partial):
        """One thread per chunk of BOUNCE_CHUNK particles: the transfers of its bounced ones, in
        order, into partial[chunk] (the host adds the chunks in order)."""
        ch = cuda.grid(1)
        if ch >= partial.shape[0]:
            return
        nb = partial.shape[1]
        for b in range(nb):
            for m in range(NTRANSFER):
                partial[ch, b, m] = 0.0
        for i in range(ch * BOUNCE_CHUNK, min(hit.shape[0], (ch + 1) * BOUNCE_CHUNK)):
            if hit[i] != 0:
                for b in range(nb):
                    for m in range(NTRANSFER):
                        partial[ch, b, m] += rows[i, b, m]

    @cuda.jit(cache=True)
    def sum_rows(table, n, out):
        """out[j] = the sum of table[k, j] over k < n, in order (`coupling.sum_rows` on the
        device): one thread per column, so that only the sums leave the device."""
        j = cuda.grid(1)
        if j >= out.shape[0]:
            return
        total = 0.0
        for k in range(n):
            total += table[k, j]
        out[j] = total

    @cuda.jit(cache=True)
    def chunk_rows(table, n, partial):
        """partial[ch, j] = the sum of table[k, j] over the rows k < n of chunk ch (SUM_CHUNK
        rows), in order: one thread per (chunk, column), the first pass of `_sum_rows`."""
        i = cuda.grid(1)
        ncols = partial.shape[1]
        if i >= partial.shape[0] * ncols:
            return
        ch, j = i // ncols, i % ncols
        total = 0.0
        for k in range(ch * SUM_CHUNK, min(n, (ch + 1) * SUM_CHUNK)):
            total += table[k, j]
        partial[ch, j] = total

    @cuda.jit(cache=True)
    def set_flags(flags, listed, n, value):
        k = cuda.grid(1)
        if k < n:
            flags[listed[k]] = value

    @cuda.jit(cache=True)
    def zero_int(a):
        i = cuda.grid(1)
        if i < a.shape[0]:
            a[i] = 0

    return {"collide": collide, "layer_rows": layer_rows, "zero_float": zero_float, "fly": fly, "scan": scan,
            "place": place, "sort_cells": sort_cells, "gather": gather, "zero_int": zero_int,
            "body_cells": body_cells, "bounce_sums": bounce_sums, "set_flags": set_flags, "sum_rows": sum_rows,
            "chunk_rows": chunk_rows, "chunk_totals": chunk_totals, "chunk_starts": chunk_starts}


def copy_bandwidth(nbytes=1 << 28, repeats=10):
    """The device's copy bandwidth in GB/s: best of `repeats` device-to-device copies of
    nbytes (read and write counted: 2 nbytes per copy)."""
    import time

    cuda_module()
    a = cuda.to_device(np.ones(nbytes // 8))
    b = cuda.device_array_like(a)
    b.copy_to_device(a)
    best = math.inf
    for _ in range(repeats):
        cuda.synchronize()
        t0 = time.perf_counter()
        b.copy_to_device(a)
        cuda.synchronize()
        best = min(best, time.perf_counter() - t0)
    return 2.0 * nbytes / best / 1e9


def _blocks(n):
    return max(1, (n + THREADS_PER_BLOCK - 1) // THREADS_PER_BLOCK)


def _flat(a):
    """A device array of rows (n, ...) as (n, columns), for `sum_rows`."""
    return a.reshape(a.shape[0], int(np.prod(a.shape[1:])))


class GpuSimulation(Simulation):
    """A Simulation whose steps run on the GPU. The set-up (the initial fluid and its first
    flight, a checkpoint's state) is the CPU's; the particles then live on the device. The
    host's copy (`state`, `cell_start`) is fetched when read and sent back before the next
    step, so the Simulation's observables (momentum, kinetic temperature, checkpoints) and
    edits of the state (`sim.v = ...`) work as on the CPU."""

    def __init__(self, scene, track_particles=False):
        why = unsupported(scene)
        if why is not None:
            raise ValueError(f"--device gpu cannot run this scene: {why}; run it on the CPU (the default)")
        self._cuda = cuda_module()
        self._kernels = kernels()
        self._device = None  # the device arrays, once the CPU set-up is done
        self._read_only = False
        super().__init__(scene, track_particles=track_particles)
        self._to_device()
        self.components = self.components + ["on the GPU"]

    # --- the host's copy, kept in step with the device's -----------------------------------

    def _fetch(self):
        """The host's copy of the particles, fetched if a GPU step made it stale."""
        d = self._device
        if d is not None and d["host_stale"]:
            self._host_state = d["state"].copy_to_host()
            self._host_start = d["cell_start"].copy_to_host()
            d["host_stale"] = False
        return self._host_state

    @contextlib.contextmanager
    def _reading(self):
        """Reads of the state inside it leave the device's copy valid (the observables)."""
        self._read_only = True
        try:
            yield
        finally:
            self._read_only = False

    @property
    def state(self):
        """The particles on the host, fetched after a GPU step. The copy handed out may be
        edited, so it is sent back before the next step (unless read inside `_reading`)."""
        state = self._fetch()
        self._handed_out()
        return state

    @state.setter
    def state(self, value):
        self._host_state = value
        self._handed_out()

    @property
    def cell_start(self):
        self._fetch()
        self._handed_out()
        return self._host_start

    @cell_start.setter
    def cell_start(self, value):
        self._host_start = value
        self._handed_out()

    def _handed_out(self):
        """The host's copy was handed out or replaced: send it back before the next step
        (not for the reads of `_reading`)."""
        if self._device is not None and not self._read_only:
            self._device["device_stale"] = True

    @property
    def x(self):
        with self._reading():  # a view to read: assigning `sim.x = ...` goes through the setter
            return Simulation.x.fget(self)

    @x.setter
    def x(self, value):
        Simulation.x.fset(self, value)

    def momentum(self):
        with self._reading():
            return super().momentum()

    def kinetic_temperature(self):
        with self._reading():
            return super().kinetic_temperature()

    def shear_wave_amplitude(self):
        with self._reading():
            return super().shear_wave_amplitude()

    @property
    def tags(self):
        with self._reading():
            return Simulation.tags.fget(self)

    @property
    def n_particles(self):
        return self._host_state.shape[1]  # the same on both sides: no fetch

    def _to_device(self, cell_profile=None):
        """Every device array from the host's state; the profile's running cell rows from
        `cell_profile` (ncells, NPROFILE), zero if None."""
        cuda = self._cuda
        g = self.geometry
        n = self.n_particles
        nb = 0 if self.bodies is None else self.bodies.n
        if cell_profile is None:
            cell_profile = np.zeros((g.ncells, NPROFILE))
        self._device = {
            "state": cuda.to_device(np.ascontiguousarray(self._host_state)),
            "spare": cuda.device_array_like(np.ascontiguousarray(self._host_state)),
            "cell_start": cuda.to_device(self._host_start),
            "next_start": cuda.device_array(g.ncells + 1, dtype=np.int64),
            "totals": cuda.device_array((g.ncells + SCAN_CHUNK - 1) // SCAN_CHUNK, dtype=np.int64),
            "offsets": cuda.device_array((g.ncells + SCAN_CHUNK - 1) // SCAN_CHUNK + 1, dtype=np.int64),
            "cell": cuda.device_array(n, dtype=np.int32),
            "counts": cuda.to_device(np.zeros(g.ncells, dtype=np.int32)),
            "fill": cuda.to_device(np.zeros(g.ncells, dtype=np.int32)),
            "order": cuda.device_array(n, dtype=np.int64),
            # the velocity profile: each cell's running (sum v, count) below and above its
            # layer's bin edge since the profile was last taken (a layer's bins do not move)
            "cell_profile": cuda.to_device(np.ascontiguousarray(cell_profile)),
            "layer_rows": cuda.device_array((g.ncy, NPROFILE)),
            "cell_heat": cuda.device_array((g.ncells, 2)),
            "cell_momentum": cuda.device_array((g.ncells, 3)),
            # the bodies: their pack, the body cells of this grid (now) and the next (flags,
            # list), what each listed cell's ghosts gave, and the bounce-back's rows
            "pack": cuda.to_device(np.ascontiguousarray(self._pack)),
            "flags_now": cuda.to_device(self._body_cells_now.flags),
            "cells_now": cuda.to_device(self._body_cells_now.cells),
            "flags_next": cuda.to_device(self._body_cells_next.flags),
            "cells_next": cuda.to_device(self._body_cells_next.cells),
            "listed_transfer": cuda.to_device(self._body_cells_now.transfer),
            "listed_heat": cuda.to_device(self._body_cells_now.heat),
            "rows": cuda.device_array((n if nb else 1, max(nb, 1), coupling.NTRANSFER)),
            "hit": cuda.to_device(np.zeros(n if nb else 1, dtype=np.uint8)),
            "bounce_partial": cuda.device_array(((n + BOUNCE_CHUNK - 1) // BOUNCE_CHUNK, max(nb, 1),
                                                 coupling.NTRANSFER)),
            "host_stale": False,  # the device holds a newer state than the host
            "device_stale": False,  # the host's copy was handed out (and may have been edited)
        }

    def _sync_to_device(self):
        """Send the host's copy back if it was handed out since the last step."""
        d = self._device
        if d["device_stale"]:
            if self._host_state.shape != d["state"].shape:  # replace_particles: new particle arrays
                self._to_device(d["cell_profile"].copy_to_host())
                return
            d["state"].copy_to_device(np.ascontiguousarray(self._host_state))
            d["cell_start"].copy_to_device(self._host_start)
            d["device_stale"] = False

    # --- the step --------------------------------------------------------------------------

    def phases(self):
        """The step as on the CPU (`Simulation.phases`): the body cells' collision, the
        fluid's collision, flight and sort on the device; the bodies' motion and the listing
        of the next grid's body cells on the host (a few bodies: no work for a GPU)."""
        steps = []
        if self.bodies is not None:
            steps += [("collide body cells (body ghosts, GPU)", self._gpu_body_cells),
                      ("bodies: free flight + steric", self._move_bodies),
                      ("list the next grid's body cells", self._gpu_list_next_body_cells)]
        name = "collide" + (" + thermostat" if self.params.thermostat else "") + " + fly + sort (GPU)"
        return steps + [(name, self._gpu_step)]

    def _sum_rows(self, table, n):
        """The sum of the rows table[:n] of a device table, on the device in a fixed order
        (chunks of SUM_CHUNK rows in order, then the chunks in order): only the sums travel."""
        flat = _flat(table)
        ncols = flat.shape[1]
        nchunks = max(1, (n + SUM_CHUNK - 1) // SUM_CHUNK)
        partial = self._cuda.device_array((nchunks, ncols))
        self._kernels["chunk_rows"][_blocks(nchunks * ncols), THREADS_PER_BLOCK](flat, n, partial)
        out = self._cuda.device_array(ncols)
        self._kernels["sum_rows"][_blocks(ncols), THREADS_PER_BLOCK](partial, nchunks, out)
        return out.copy_to_host().reshape(table.shape[1:])

    def _send_pack(self):
        self.bodies.fill_pack(self._pack)
        self._device["pack"].copy_to_device(np.ascontiguousarray(self._pack))

    def _gpu_body_cells(self, sample):
        """`Simulation._collide_body_cells` on the device: the listed cells collide with their
        body ghosts; the bodies receive what the ghosts gained, summed in the list's order."""
        self._sync_to_device()
        d, k, g, now = self._device, self._kernels, self.geometry, self._body_cells_now
        self._send_pack()
        s0, s1, s2 = (float(x) for x in self._shift)
        k["body_cells"][_blocks(now.n), THREADS_PER_BLOCK](
            d["state"], d["cell_start"], g, self.params, self.step, s0, s1, s2, tuple(self._wall_exp()), d["pack"],
            d["cells_now"], now.n, d["listed_transfer"], d["listed_heat"])
        if sample:
            self._listed_heat = self._sum_rows(d["listed_heat"], now.n)
        self.bodies.receive(self._sum_rows(d["listed_transfer"], now.n))
        self.bodies.wrap()
        self.bodies.end_step()
        d["host_stale"] = True

    def _gpu_list_next_body_cells(self, sample):
        """The next grid's body cells listed on the host (`Simulation._list_body_cells`), then
        sent to the device and flagged there."""
        nxt = self._body_cells_next
        self._list_body_cells(nxt, self.step + 1)
        d = self._device
        if nxt.n:
            d["cells_next"][:nxt.n].copy_to_device(nxt.cells[:nxt.n])
        self._kernels["set_flags"][_blocks(nxt.n), THREADS_PER_BLOCK](d["flags_next"], d["cells_next"], nxt.n, 1)

    def _collide(self, sample):
        """Collide the current step's cells on the device (their profile rows added too); the
        body cells, collided already, only give their profile rows."""
        self._sync_to_device()
        d, k, g = self._device, self._kernels, self.geometry
        s0, s1, s2 = (float(x) for x in self._shift)
        k["collide"][_blocks(g.ncells), THREADS_PER_BLOCK](
            d["state"], d["cell_start"], d["flags_now"], g, self.params, self.step, s0, s1, s2,
            tuple(self._wall_exp()), sample, d["cell_profile"], d["cell_heat"], d["cell_momentum"])
        d["host_stale"] = True

    def _gpu_step(self, sample):
        """`Simulation._fluid_step` and `_sort_step` on the device."""
        if self.bodies is not None:
            self._send_pack()
        self._collide(sample)
        d, k, g = self._device, self._kernels, self.geometry
        n = self.n_particles
        next_shift = cells.grid_shift(self.seed, self.step + 1)
        t0, t1, t2 = (float(x) for x in next_shift)
        k["fly"][_blocks(n), THREADS_PER_BLOCK](d["state"], g, self.params, t0, t1, t2, d["cell"], d["counts"],
                                                d["flags_next"], d["pack"], d["rows"], d["hit"])
        if self.bodies is not None:  # what the bounced particles gave, per chunk, added in order
            partial = d["bounce_partial"]
            k["bounce_sums"][_blocks(partial.shape[0]), THREADS_PER_BLOCK](d["rows"], d["hit"], partial)
            self.bodies.receive(self._sum_rows(partial, partial.shape[0]))
        # the histogram's prefix: chunk totals, their prefix in one block, each chunk's starts
        k["chunk_totals"][_blocks(d["totals"].shape[0]), THREADS_PER_BLOCK](d["counts"], d["totals"])
        k["scan"][1, SCAN_THREADS](d["totals"], d["offsets"])
        k["chunk_starts"][_blocks(d["totals"].shape[0]), THREADS_PER_BLOCK](d["counts"], d["offsets"],
                                                                            d["next_start"])
        k["place"][_blocks(n), THREADS_PER_BLOCK](d["cell"], d["next_start"], d["fill"], d["order"])
        k["sort_cells"][_blocks(g.ncells), THREADS_PER_BLOCK](d["next_start"], d["order"])
        k["gather"][_blocks(n), THREADS_PER_BLOCK](d["state"], d["order"], d["spare"])
        k["zero_int"][_blocks(g.ncells), THREADS_PER_BLOCK](d["counts"])
        k["zero_int"][_blocks(g.ncells), THREADS_PER_BLOCK](d["fill"])
        d["state"], d["spare"] = d["spare"], d["state"]
        d["cell_start"], d["next_start"] = d["next_start"], d["cell_start"]
        if sample:  # per-cell rows, reduced in cell order
            momentum = self._sum_rows(d["cell_momentum"], g.ncells)
            heat = self._sum_rows(d["cell_heat"], g.ncells)
            if self.bodies is not None:
                heat = heat + self._listed_heat
                momentum = momentum + self.bodies.sampled_momentum()
            self._sampled = {"momentum": momentum, "heat": heat}
        if self.bodies is not None:  # the next grid's body cells become this grid's
            now = self._body_cells_now
            k["set_flags"][_blocks(now.n), THREADS_PER_BLOCK](d["flags_now"], d["cells_now"], now.n, 0)
            now.clear()
            self._body_cells_now, self._body_cells_next = self._body_cells_next, now
            d["flags_now"], d["flags_next"] = d["flags_next"], d["flags_now"]
            d["cells_now"], d["cells_next"] = d["cells_next"], d["cells_now"]
        self._shift = next_shift
        self.step += 1
        d["host_stale"] = True

    def synchronize(self):
        self._cuda.synchronize()

    def collide_in_place(self):
        """As `Simulation.collide_in_place`: the current step's collision alone, on the device."""
        self._collide(False)

    def fly_in_place(self):
        raise NotImplementedError("fly_in_place: CPU only")

    # --- samples and checkpoints -----------------------------------------------------------

    def _profile_bins(self):
        """The running profile sums (nbins, 4): each layer's cell rows summed on the device in
        cell order, added to the layer's two bins here in layer order (`fluid_pass.profile_bins`)."""
        d, g = self._device, self.geometry
        self._kernels["layer_rows"][_blocks(g.ncy), THREADS_PER_BLOCK](d["cell_profile"], g, d["layer_rows"])
        rows = d["layer_rows"].copy_to_host()
        bins = np.zeros((int(self.box[1]), 4))
        for iy in range(g.ncy):
            lo, hi = fluid_pass.profile_bins(iy + (0 if g.walls else 1), bins.shape[0], g.walls)
            if lo >= 0:
                bins[lo] += rows[iy, :4]
            bins[hi] += rows[iy, 4:]
        return bins

    def take_velocity_profile(self):
        if self._device is None:
            return super().take_velocity_profile()
        bins = self._profile_bins()
        profile = self._device["cell_profile"]
        self._kernels["zero_float"][_blocks(profile.shape[0]), THREADS_PER_BLOCK](profile)
        return diagnostics.reduce_profile(bins[None])

    def state_arrays(self):
        """As on the CPU, and the profile's running cell rows (a resumed run continues those
        sums, so it writes the bytes of an uninterrupted one)."""
        arrays = super().state_arrays()
        arrays["profile_partial"] = self._profile_bins()[None]
        arrays["gpu_cell_profile"] = self._device["cell_profile"].copy_to_host()
        return arrays

    def restore(self, arrays):
        super().restore(arrays)
        self._to_device(arrays.get("gpu_cell_profile"))

    def memory_bytes(self):
        """Bytes of the host's arrays plus the device's."""
        device = sum(a.nbytes for a in self._device.values() if hasattr(a, "nbytes")) if self._device else 0
        return super().memory_bytes() + device
