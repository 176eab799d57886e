"""The body-frame flow field, a sampler the scene asks for (`run.flow_field`).

The fluid's velocity around one body, in that body's frame and averaged over the angle φ
about its axis, on a (ρ, z) grid: ρ the distance from the axis, z along it, bins of side
`spacing` covering ρ ∈ [0, extent), z ∈ [−extent, extent). Every particle adds
(1, v_ρ, v_z) to its bin, v_ρ and v_z being its lab-frame velocity's components along the
body's radial and axial directions at that instant: the field the paper compares with the
squirmer's theory in Fig. 6. Snapshots are summed per block of `block_samples`, so that the
analysis takes the error of the mean from the spread of block means
(analysis.bodies_validation.BodyFrameFlowField reads them from the run file).

The sums run over the particles in their storage order, serially: the same bits for any
thread count.
"""

import math

import numpy as np
from numba import njit

from .geometry import nearest

COUNT, V_RHO, V_Z = 0, 1, 2  # the sums of a bin: particles, their v_ρ, their v_z


@njit(cache=True)
def accumulate_in_body_frame(state, centre, frame, geom, spacing, z_min, sums):
    """Add every particle's (1, v_ρ, v_z) to its (ρ, z) bin of `sums` (3, n_rho, n_z).

    state: particle rows (position 0:3, velocity 3:6); centre (3,) and frame D (3, 3, lab ->
    body) of the body; geom: the box (minimum image along its periodic axes).
    """
    n_rho, n_z = sums.shape[1], sums.shape[2]
    periodic_y = not geom.walls
    for i in range(state.shape[1]):
        d0 = nearest(state[0, i] - centre[0], geom.lx, True)
        d1 = nearest(state[1, i] - centre[1], geom.ly, periodic_y)
        d2 = nearest(state[2, i] - centre[2], geom.lz, True)
        pz = frame[2, 0] * d0 + frame[2, 1] * d1 + frame[2, 2] * d2
        iz = int(math.floor((pz - z_min) / spacing))
        if iz < 0 or iz >= n_z:
            continue
        px = frame[0, 0] * d0 + frame[0, 1] * d1 + frame[0, 2] * d2
        py = frame[1, 0] * d0 + frame[1, 1] * d1 + frame[1, 2] * d2
        rho = math.hypot(px, py)
        ir = int(rho / spacing)
        if ir >= n_rho:
            continue
        v0, v1, v2 = state[3, i], state[4, i], state[5, i]
        ux = frame[0, 0] * v0 + frame[0, 1] * v1 + frame[0, 2] * v2
        uy = frame[1, 0] * v0 + frame[1, 1] * v1 + frame[1, 2] * v2
        uz = frame[2, 0] * v0 + frame[2, 1] * v1 + frame[2, 2] * v2
        sums[COUNT, ir, iz] += 1.0
        sums[V_RHO, ir, iz] += (px * ux + py * uy) / rho if rho > 0.0 else 0.0
        sums[V_Z, ir, iz] += uz


class FlowFieldSampler:
    """Takes the snapshots of a scene's run.flow_field during a run (Runner.run, after each
    step) and keeps their sums per block; `blocks()` are the complete ones, which the run file
    holds."""

    def __init__(self, flow):
        self.flow = flow
        self._blocks = []
        self._current = np.zeros((3, flow.n_rho, flow.n_z))
        self._in_block = 0

    def after_step(self, sim):
        """Take a snapshot if this step is one of the field's."""
        flow = self.flow
        if sim.step % flow.every or sim.time < flow.after:
            return
        bodies = sim.bodies
        accumulate_in_body_frame(sim.state, bodies.C[flow.body], bodies.frames()[flow.body], sim.geometry,
                                 flow.spacing, flow.z_min, self._current)
        self._in_block += 1
        if self._in_block == flow.block_samples:
            self._blocks.append(self._current)
            self._current = np.zeros_like(self._current)
            self._in_block = 0

    def blocks(self):
        """The complete blocks' sums, (blocks, 3, n_rho, n_z): particle counts, Σ v_ρ, Σ v_z."""
        return np.array(self._blocks).reshape(len(self._blocks), 3, self.flow.n_rho, self.flow.n_z)

    def state_arrays(self):
        """What a checkpoint keeps, the incomplete block included."""
        return {"flow_blocks": self.blocks(), "flow_current": self._current,
                "flow_in_block": np.array(self._in_block, dtype=np.int64)}

    def restore(self, arrays):
        self._blocks = list(np.array(arrays["flow_blocks"], dtype=np.float64))
        self._current = np.array(arrays["flow_current"], dtype=np.float64)
        self._in_block = int(arrays["flow_in_block"])
