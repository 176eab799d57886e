"""Rigid spheroids in the fluid: their state, their free flight under steric forces, and
what they receive from the fluid.

Between the fluid's interactions a body moves as a free rigid body under the steric
forces only (Omelyan's rotational Verlet, `rigid_body`); the MPC streaming step needs its
state at t + h/2 (where bounced fluid particles hit it) and at t + h, so the step is
integrated as two half steps (paper Sec. IV A).
"""

import numpy as np
from numba import njit

from . import coupling, rigid_body, steric
from .geometry import minimum_image


class Bodies:
    def __init__(self, scene):
        specs = scene.bodies
        nb = len(specs)
        self.n = nb
        density = scene.fluid.density
        self.box = np.asarray(scene.box, dtype=np.float64)
        self.periodic = np.array([True, not scene.has_walls, True])
        # the shape (semi-axes along and across the axis) and the squirming modes (Eq. 12)
        self.bz = np.array([b.bz for b in specs], dtype=np.float64)
        self.bx = np.array([b.bx for b in specs], dtype=np.float64)
        self.B1 = np.array([b.B1 for b in specs], dtype=np.float64)
        self.B2 = np.array([b.B2 for b in specs], dtype=np.float64)
        self.C = np.array([b.position for b in specs], dtype=np.float64)
        self.U = np.zeros((nb, 3))
        self.L = np.zeros((nb, 3))
        self.q = np.array([rigid_body.quaternion_from_axis(np.array(b.orientation)) for b in specs])
        mi = [rigid_body.spheroid_mass_inertia(b.bz, b.bx, density) for b in specs]
        self.mass = np.array([m for m, _ in mi])
        self.inertia = np.array([i for _, i in mi])
        # the steric energy scale is kT; the walls' potential sits at y = 0 and y = Ly
        self.steric_params = steric.StericParams(
            safety=float(scene.steric.safety_distance), eps0=float(scene.fluid.kT),
            wall_planes=bool(scene.steric.walls), ly=float(self.box[1]), box=self.box, periodic=self.periodic)
        # steric forces only where they can act: between two or more bodies, or with walls
        self.has_steric = nb > 1 or self.steric_params.wall_planes
        self.F = np.zeros((nb, 3))
        self.T = np.zeros((nb, 3))
        self._compute_forces(self.F, self.T)
        # state at t + h/2 and t + h of the current step (filled by advance_free)
        self.C_half = self.C.copy()
        self.U_half = self.U.copy()
        self.W_half = np.zeros((nb, 3))
        self.D_half = self.frames()
        self.D_new = self.frames()
        self.end_step()

    # --- frames ----------------------------------------------------------------------------

    def frames(self):
        """D (lab -> body) of every body, shape (nb, 3, 3)."""
        return rigid_body.rotation_matrices(self.q)

    def axes(self):
        return rigid_body.body_axes(self.q)

    def angular_velocity(self):
        """Omega in the lab frame, (nb, 3)."""
        return rigid_body.angular_velocities_lab(self.q, self.L, self.inertia)

    # --- dynamics --------------------------------------------------------------------------

    def _compute_forces(self, F, T):
        if not self.has_steric:
            F[:] = 0.0
            T[:] = 0.0
            return 0.0
        return steric.steric_forces(self.C, self.axes(), self.bz, self.bx, self.steric_params, F, T)

    def _half_step(self, tau):
        rigid_body.advance_positions(self.C, self.U, self.q, self.L, self.F, self.T, self.mass,
                                     self.inertia, tau)
        F_new = np.empty_like(self.F)
        T_new = np.empty_like(self.T)
        self._compute_forces(F_new, T_new)
        rigid_body.advance_momenta(self.U, self.L, self.F, F_new, self.T, T_new, self.mass, tau)
        self.F, self.T = F_new, T_new

    def advance_free(self, h):
        """Move the bodies from t to t + h under the steric forces, keeping the state at t + h/2."""
        self._half_step(0.5 * h)
        self.C_half = self.C.copy()
        self.U_half = self.U.copy()
        self.W_half = self.angular_velocity()
        self.D_half = self.frames()
        self._half_step(0.5 * h)
        self.D_new = self.frames()

    def fill_pack(self, pack):
        """Write the state the fluid's kernels read into pack (nb, coupling.NPACK)."""
        _fill_pack(pack, self.C, self.D_new, self.C_half, self.D_half, self.U_half, self.W_half, self.U,
                   self.angular_velocity(), self.bz, self.bx, self.B1, self.B2)

    def end_step(self):
        """Keep the state at the end of the step's collision: what samples report."""
        self._at_step_end = (self.C.copy(), self.U.copy(), self.q.copy(), self.L.copy())

    def receive(self, transfer):
        """Add momentum and angular momentum (nb, 6) received from the fluid."""
        self.U += transfer[:, :3] / self.mass[:, None]
        self.L += transfer[:, 3:]

    def wrap(self):
        """Periodic images of the centres inside the box."""
        _wrap_centres(self.C, self.box, self.periodic)

    # --- geometry for the fluid ------------------------------------------------------------

    def inside(self, x):
        """Mask of the points x (n, 3) that lie inside any body."""
        mask = np.zeros(x.shape[0], dtype=bool)
        D = self.frames()
        for b in range(self.n):
            p = minimum_image(x - self.C[b], self.box, self.periodic) @ D[b].T
            scale = np.sqrt((p[:, 0] ** 2 + p[:, 1] ** 2) / self.bx[b] ** 2 + p[:, 2] ** 2 / self.bz[b] ** 2)
            mask |= scale < 1.0
        return mask

    # --- observables and checkpoints -------------------------------------------------------

    def momentum(self):
        return (self.mass[:, None] * self.U).sum(axis=0)

    def sampled_momentum(self):
        return (self.mass[:, None] * self._at_step_end[1]).sum(axis=0)

    def sample(self):
        """Position, axis, velocity, angular velocity and quaternion at the end of the last
        step's collision (the current state is already on its way through the next step)."""
        C, U, q, L = self._at_step_end
        return {"position": C.copy(), "orientation": rigid_body.body_axes(q), "velocity": U.copy(),
                "angular_velocity": rigid_body.angular_velocities_lab(q, L, self.inertia),
                "quaternion": q.copy()}

    def state_arrays(self):
        C, U, q, L = self._at_step_end
        return {"body_C": self.C, "body_U": self.U, "body_q": self.q, "body_L": self.L,
                "body_F": self.F, "body_T": self.T, "body_end_C": C, "body_end_U": U, "body_end_q": q,
                "body_end_L": L}

    def restore(self, arrays):
        for name in ("C", "U", "q", "L", "F", "T"):
            setattr(self, name, np.array(arrays["body_" + name], dtype=np.float64))
        self._at_step_end = tuple(np.array(arrays["body_end_" + name], dtype=np.float64)
                                  for name in ("C", "U", "q", "L"))
        self.D_new = self.frames()


# One compiled call each instead of a dozen numpy operations on arrays of a few numbers: a
# step of the default sweep's 27 000-particle scene (~1.1 ms with 2 threads) spent ~25 us more
# in them (docs/records/performance.md, 2026-12-23).

@njit(cache=True)
def _fill_pack(pack, C, D_new, C_half, D_half, U_half, W_half, U, W, bz, bx, B1, B2):
    for b in range(pack.shape[0]):
        for a in range(3):
            pack[b, coupling.P_C + a] = C[b, a]
            pack[b, coupling.P_C_HALF + a] = C_half[b, a]
            pack[b, coupling.P_U_HALF + a] = U_half[b, a]
            pack[b, coupling.P_W_HALF + a] = W_half[b, a]
            pack[b, coupling.P_U + a] = U[b, a]
            pack[b, coupling.P_W + a] = W[b, a]
            for c in range(3):
                pack[b, coupling.P_D + 3 * a + c] = D_new[b, a, c]
                pack[b, coupling.P_D_HALF + 3 * a + c] = D_half[b, a, c]
        pack[b, coupling.P_BZ] = bz[b]
        pack[b, coupling.P_BX] = bx[b]
        pack[b, coupling.P_B1] = B1[b]
        pack[b, coupling.P_B2] = B2[b]


@njit(cache=True)
def _wrap_centres(C, box, periodic):
    """C - L floor(C / L) along the periodic axes (in place)."""
    for b in range(C.shape[0]):
        for a in range(3):
            if periodic[a]:
                C[b, a] -= box[a] * np.floor(C[b, a] / box[a])
