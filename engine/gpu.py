"""The fluid's step on a GPU (numba-cuda): `python -m engine run SCENE --device gpu`.

One physics, two targets: every per-particle and per-cell formula here is the CPU engine's
own `@njit` function (the flight `fluid_pass.fly`, `geometry.cell_of`, the sums
`cell_sums.add_particle`, the rule `collision.cell_rule_exact` with its Philox axis and
thermostat draw, `collision.collided`); numba-cuda compiles a CPU function called from a
CUDA kernel as a device function. The same counter-based random numbers (seed, purpose,
step, cell) are drawn, so a GPU step agrees with the CPU step up to floating-point rounding
(the CPU contracts a * b + c into fused multiply-adds where the GPU may not, and Kolmogorov
forcing takes the device's sine).

What this module adds is the parallel layout, one thread per cell or per particle:

    collide   one thread per cell: its 23 sums over its particles in storage order (and over
              a cut cell's wall ghosts, `walls.add_wall_ghosts`: the same numbers), its rule
              (the exact scalar samplers: the same rule as the CPU's vector loop), its
              particles' new velocities; the cell's share of the velocity profile, and on
              sampled steps its momentum and temperature terms, into per-cell rows
    fly       one thread per particle: the flight into the next grid and its cell there;
              the histogram by integer atomics (exact, so deterministic)
    scan      the histogram's exclusive prefix: the next grid's cell starts
    place     every particle into its cell's range by an integer atomic: an order within
              each cell that depends on thread timing, so then
    order     one thread per cell sorts its range by the particles' storage index: the
              stable counting sort of the CPU engine (`cells.sort_by_cell`), the same order
    gather    every row moved into the new order

Floating-point sums are never taken by atomics: the per-cell rows are reduced in a fixed
order (the profile by layer on the device, momentum and temperature on the host), so a run
is deterministic on a given device.

Scenes the GPU cannot run yet (bodies) are refused before any work (`unsupported`), saying
why.
"""

import math

import numba
import numpy as np
from numba import cuda, float64

from . import cells, diagnostics, fluid_pass
from .walls import add_wall_ghosts
from .cell_sums import NSUMS, add_particle
from .collision import NRULE, R_E2, R_KAPPA, cell_rule, cell_rule_exact, collided
from .geometry import cell_of, is_cut_layer
from .simulation import Simulation

# Threads per block. No result depends on them (a thread's work is one cell or one particle,
# and the scan's partial sums are integers); numba's simulator runs every thread as a Python
# thread, so it gets small blocks.
SIMULATOR = bool(numba.config.ENABLE_CUDASIM)
THREADS_PER_BLOCK = 32 if SIMULATOR else 128
SCAN_THREADS = 32 if SIMULATOR else 256  # one block of the histogram's prefix
NPROFILE = 8  # a cell's share of the velocity profile: (sum v, count) below and above its bin edge


def unsupported(scene):
    """Why the GPU cannot run `scene` (None if it can): checked before any work."""
    if scene.has_bodies:
        return "bodies (the fluid-body coupling runs on the CPU only, so far)"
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

    @cuda.jit
    def collide(p, cell_start, geom, fluid, step, s0, s1, s2, wall_exp, sample, cell_profile, cell_heat,
                cell_momentum):
        """One thread per cell: sums (and a cut cell's wall ghosts), rule, collided velocities,
        and the cell's sample rows. wall_exp: `walls.layer_exp_minus_mean` of the step."""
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
        for k in range(NPROFILE):
            cell_profile[c, k] = prof[k]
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

    @cuda.jit
    def layer_profile(cell_profile, geom, s1, profile):
        """One thread per y layer: its cells' profile rows summed in cell order, added to the
        layer's two y bins (the upper bin of the last layer: bin 0 if periodic, the last bin
        itself in a slit, whose first layer has no lower bin)."""
        iy = cuda.grid(1)
        if iy >= geom.ncy:
            return
        acc = cuda.local.array(NPROFILE, float64)
        for k in range(NPROFILE):
            acc[k] = 0.0
        for iz in range(geom.ncz):
            row = (iz * geom.ncy + iy) * geom.ncx
            for ix in range(geom.ncx):
                for k in range(NPROFILE):
                    acc[k] += cell_profile[row + ix, k]
        nbins = profile.shape[0]
        lo_bin = int(math.floor(iy - (1.0 if geom.walls else 0.0) + s1))
        hi_bin = lo_bin + 1
        if hi_bin >= nbins:
            hi_bin = nbins - 1 if geom.walls else 0
        for k in range(4):
            if lo_bin >= 0:
                profile[lo_bin, k] += acc[k]
        for k in range(4):
            profile[hi_bin, k] += acc[4 + k]

    @cuda.jit
    def fly(p, geom, fluid, t0, t1, t2, cell, counts):
        """One thread per particle: the flight into the grid shifted by t, its cell there, the
        histogram."""
        i = cuda.grid(1)
        if i >= p.shape[1]:
            return
        x0, x1, x2, v0, v1, v2 = fluid_pass.fly(p[0, i], p[1, i], p[2, i], p[3, i], p[4, i], p[5, i], geom, fluid,
                                                t0, t1, t2)
        p[0, i], p[1, i], p[2, i] = x0, x1, x2
        p[3, i], p[4, i], p[5, i] = v0, v1, v2
        c = cell_of(x0, x1, x2, t0, t1, t2, geom)
        cell[i] = c
        cuda.atomic.add(counts, c, 1)

    @cuda.jit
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

    @cuda.jit
    def place(cell, cell_start, fill, order):
        """One thread per particle: a slot in its cell's range (in an order of thread timing)."""
        i = cuda.grid(1)
        if i >= cell.shape[0]:
            return
        c = cell[i]
        order[cell_start[c] + cuda.atomic.add(fill, c, 1)] = i

    @cuda.jit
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

    @cuda.jit
    def gather(src, order, dst):
        """One thread per particle slot: every row of the particle that goes there."""
        j = cuda.grid(1)
        if j >= order.shape[0]:
            return
        i = order[j]
        for row in range(src.shape[0]):
            dst[row, j] = src[row, i]

    @cuda.jit
    def zero_int(a):
        i = cuda.grid(1)
        if i < a.shape[0]:
            a[i] = 0

    return {"collide": collide, "layer_profile": layer_profile, "fly": fly, "scan": scan, "place": place,
            "sort_cells": sort_cells, "gather": gather, "zero_int": zero_int}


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
        super().__init__(scene, track_particles=track_particles)
        self._to_device()
        self.components = self.components + ["on the GPU"]

    # --- the host's copy, kept in step with the device's -----------------------------------

    @property
    def state(self):
        """The particles on the host. Reading it after a GPU step fetches them; the copy handed
        out may be edited, so it is sent back before the next step."""
        d = self._device
        if d is not None:
            if d["host_stale"]:
                self._host_state = d["state"].copy_to_host()
                self._host_start = d["cell_start"].copy_to_host()
                d["host_stale"] = False
            d["device_stale"] = True
        return self._host_state

    @state.setter
    def state(self, value):
        self._host_state = value
        if self._device is not None:
            self._device["device_stale"] = True

    @property
    def cell_start(self):
        self.state  # noqa: B018 - fetches both
        return self._host_start

    @cell_start.setter
    def cell_start(self, value):
        self._host_start = value
        if self._device is not None:
            self._device["device_stale"] = True

    @property
    def n_particles(self):
        return self._host_state.shape[1]  # the same on both sides: no fetch

    def _to_device(self):
        cuda = self._cuda
        g = self.geometry
        n = self.n_particles
        self._device = {
            "state": cuda.to_device(np.ascontiguousarray(self._host_state)),
            "spare": cuda.device_array_like(np.ascontiguousarray(self._host_state)),
            "cell_start": cuda.to_device(self._host_start),
            "next_start": cuda.device_array(g.ncells + 1, dtype=np.int64),
            "cell": cuda.device_array(n, dtype=np.int32),
            "counts": cuda.to_device(np.zeros(g.ncells, dtype=np.int32)),
            "fill": cuda.to_device(np.zeros(g.ncells, dtype=np.int32)),
            "order": cuda.device_array(n, dtype=np.int64),
            "cell_profile": cuda.device_array((g.ncells, NPROFILE)),
            "cell_heat": cuda.device_array((g.ncells, 2)),
            "cell_momentum": cuda.device_array((g.ncells, 3)),
            "profile": cuda.to_device(np.ascontiguousarray(self.profile_partial.sum(axis=0))),
            "host_stale": False,  # the device holds a newer state than the host
            "device_stale": False,  # the host's copy was handed out (and may have been edited)
        }

    def _sync_to_device(self):
        """Send the host's copy back if it was handed out since the last step."""
        d = self._device
        if d["device_stale"]:
            if self._host_state.shape != d["state"].shape:  # replace_particles
                self._to_device()
                return
            d["state"] = self._cuda.to_device(np.ascontiguousarray(self._host_state))
            d["cell_start"] = self._cuda.to_device(self._host_start)
            d["device_stale"] = False

    # --- the step --------------------------------------------------------------------------

    def phases(self):
        name = "collide" + (" + thermostat" if self.params.thermostat else "") + " + fly + sort (GPU)"
        return [(name, self._gpu_step)]

    def _collide(self, sample):
        """Collide the current step's cells on the device (their profile rows added too)."""
        self._sync_to_device()
        d, k, g = self._device, self._kernels, self.geometry
        s0, s1, s2 = (float(x) for x in self._shift)
        k["collide"][_blocks(g.ncells), THREADS_PER_BLOCK](
            d["state"], d["cell_start"], g, self.params, self.step, s0, s1, s2, tuple(self._wall_exp()), sample,
            d["cell_profile"], d["cell_heat"], d["cell_momentum"])
        k["layer_profile"][_blocks(g.ncy), THREADS_PER_BLOCK](d["cell_profile"], g, s1, d["profile"])
        d["host_stale"] = True

    def _gpu_step(self, sample):
        self._collide(sample)
        d, k, g = self._device, self._kernels, self.geometry
        n = self.n_particles
        next_shift = cells.grid_shift(self.seed, self.step + 1)
        t0, t1, t2 = (float(x) for x in next_shift)
        k["fly"][_blocks(n), THREADS_PER_BLOCK](d["state"], g, self.params, t0, t1, t2, d["cell"], d["counts"])
        k["scan"][1, SCAN_THREADS](d["counts"], d["next_start"])
        k["place"][_blocks(n), THREADS_PER_BLOCK](d["cell"], d["next_start"], d["fill"], d["order"])
        k["sort_cells"][_blocks(g.ncells), THREADS_PER_BLOCK](d["next_start"], d["order"])
        k["gather"][_blocks(n), THREADS_PER_BLOCK](d["state"], d["order"], d["spare"])
        k["zero_int"][_blocks(g.ncells), THREADS_PER_BLOCK](d["counts"])
        k["zero_int"][_blocks(g.ncells), THREADS_PER_BLOCK](d["fill"])
        d["state"], d["spare"] = d["spare"], d["state"]
        d["cell_start"], d["next_start"] = d["next_start"], d["cell_start"]
        if sample:  # per-cell rows, reduced on the host in cell order
            momentum = d["cell_momentum"].copy_to_host().sum(axis=0)
            heat = d["cell_heat"].copy_to_host().sum(axis=0)
            self._sampled = {"momentum": momentum, "heat": heat}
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

    def take_velocity_profile(self):
        if self._device is None:
            return super().take_velocity_profile()
        rows = self._device["profile"].copy_to_host()
        self._device["profile"] = self._cuda.to_device(np.zeros_like(rows))
        return diagnostics.reduce_profile(rows[None])

    def state_arrays(self):
        arrays = super().state_arrays()
        arrays["profile_partial"] = self._device["profile"].copy_to_host()[None]
        return arrays

    def restore(self, arrays):
        super().restore(arrays)
        self._to_device()

    def memory_bytes(self):
        """Bytes of the host's arrays plus the device's."""
        device = sum(a.nbytes for a in self._device.values() if hasattr(a, "nbytes")) if self._device else 0
        return super().memory_bytes() + device
