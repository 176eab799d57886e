"""Rigid-body kinematics and Omelyan's rotational velocity Verlet (paper Eqs. 36, 44–52, App. A).

Conventions
-----------
* A body's state is its centre C, velocity U, unit quaternion q = (q0, q1, q2, q3) and
  angular momentum L, all in the laboratory frame except q.
* ``rotation_matrix(q)`` is the matrix D of the paper's Eq. A1, with its (3,1) element
  corrected to 2(q1q3 + q0q2) (docs/theory.md, "The paper's misprints"): it maps laboratory
  components to body components, v_b = D v_s (Eq. 36).
  D is the transpose of the usual active rotation matrix of q, so v_s = Dᵀ v_b.
* The body axis is e = Dᵀ (0, 0, 1): the body z axis is the spheroid's symmetry axis.
* q̇ = ½ Q(q) (0, Ω_b) with the body-frame angular velocity Ω_b = I_b⁻¹ D L; Q(q) p is the
  Hamilton product q ⊗ p.

Many bodies are stored as arrays C, U, L, F, T of shape (nb, 3), q of shape (nb, 4),
mass of shape (nb,) and the body-frame principal moments inertia_body of shape (nb, 3).
The integrator is split in two halves so that the caller can evaluate forces at the new
positions in between:

    advance_positions(C, U, q, L, F, T, mass, inertia_body, tau)   # C, q -> t + tau
    F_new, T_new = forces(C, q)                                      # caller's job
    advance_momenta(U, L, F, F_new, T, T_new, mass, tau)             # U, L -> t + tau
"""

import math

import numpy as np
from numba import njit


class RigidBodyInputError(ValueError):
    """A rigid-body parameter is outside its domain (the message names it)."""


# ---------------------------------------------------------------------------
# Quaternion algebra and frames
# ---------------------------------------------------------------------------


@njit(cache=True)
def rotation_matrix(q):
    """D(q), lab -> body (v_b = D v_s), Eq. A1 with the (3,1) element corrected."""
    q0, q1, q2, q3 = q[0], q[1], q[2], q[3]
    D = np.empty((3, 3))
    D[0, 0] = q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3
    D[0, 1] = 2.0 * (q1 * q2 + q0 * q3)
    D[0, 2] = 2.0 * (q1 * q3 - q0 * q2)
    D[1, 0] = 2.0 * (q1 * q2 - q0 * q3)
    D[1, 1] = q0 * q0 - q1 * q1 + q2 * q2 - q3 * q3
    D[1, 2] = 2.0 * (q2 * q3 + q0 * q1)
    D[2, 0] = 2.0 * (q1 * q3 + q0 * q2)
    D[2, 1] = 2.0 * (q2 * q3 - q0 * q1)
    D[2, 2] = q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3
    return D


@njit(cache=True)
def rotation_matrices(q):
    """D of many bodies: q (nb, 4) -> (nb, 3, 3)."""
    nb = q.shape[0]
    D = np.empty((nb, 3, 3))
    for b in range(nb):
        D[b] = rotation_matrix(q[b])
    return D


@njit(cache=True)
def body_axis(q):
    """Symmetry axis e = Dᵀ (0, 0, 1) in the lab frame (the third row of D)."""
    e = np.empty(3)
    e[0] = 2.0 * (q[1] * q[3] + q[0] * q[2])
    e[1] = 2.0 * (q[2] * q[3] - q[0] * q[1])
    e[2] = q[0] * q[0] - q[1] * q[1] - q[2] * q[2] + q[3] * q[3]
    return e


@njit(cache=True)
def body_axes(q):
    """Symmetry axes of many bodies: q (nb, 4) -> e (nb, 3)."""
    nb = q.shape[0]
    e = np.empty((nb, 3))
    for b in range(nb):
        e[b, :] = body_axis(q[b])
    return e


@njit(cache=True)
def quaternion_times_pure(q, w):
    """Hamilton product q ⊗ (0, w), i.e. Q(q) (0, w)ᵀ with Q of Eq. A2."""
    p = np.empty(4)
    p[0] = -q[1] * w[0] - q[2] * w[1] - q[3] * w[2]
    p[1] = q[0] * w[0] - q[3] * w[1] + q[2] * w[2]
    p[2] = q[3] * w[0] + q[0] * w[1] - q[1] * w[2]
    p[3] = -q[2] * w[0] + q[1] * w[1] + q[0] * w[2]
    return p


@njit(cache=True)
def _quaternion_from_unit_axis(e):
    """Shortest rotation taking the body z axis onto the unit vector e.

    q = (1 + e_z, -e_y, e_x, 0) / sqrt(2 (1 + e_z)), i.e. a rotation about z × e.
    1 + e_z is formed as (e_x² + e_y²)/(1 - e_z) when e_z < 0 to avoid cancellation;
    e = -z exactly is the half turn about x.
    """
    ex, ey, ez = e[0], e[1], e[2]
    if ez >= 0.0:
        one_plus_ez = 1.0 + ez
    else:
        one_plus_ez = (ex * ex + ey * ey) / (1.0 - ez)
    q = np.zeros(4)
    if one_plus_ez == 0.0:
        q[1] = 1.0
        return q
    norm = math.sqrt(one_plus_ez * one_plus_ez + ex * ex + ey * ey)
    q[0] = one_plus_ez / norm
    q[1] = -ey / norm
    q[2] = ex / norm
    return q


def quaternion_from_axis(e):
    """Unit quaternion q with body_axis(q) == e/|e| (shortest rotation from z to e).

    Raises RigidBodyInputError for a zero or non-finite axis.
    """
    e = np.asarray(e, dtype=np.float64)
    if e.shape != (3,):
        raise RigidBodyInputError(f"orientation axis e must have shape (3,), got {e.shape}")
    norm = float(np.linalg.norm(e))
    if not np.isfinite(norm) or norm == 0.0:
        raise RigidBodyInputError(f"orientation axis e must be finite and non-zero, got {e.tolist()}")
    return _quaternion_from_unit_axis(e / norm)


@njit(cache=True)
def angular_velocity_body(q, L, inertia_body):
    """Ω_b = I_b⁻¹ D L (body frame) from the lab-frame angular momentum L."""
    Lb = rotation_matrix(q) @ L
    return Lb / inertia_body


@njit(cache=True)
def angular_velocity_lab(q, L, inertia_body):
    """Ω_s = Dᵀ I_b⁻¹ D L (lab frame) from the lab-frame angular momentum L."""
    D = rotation_matrix(q)
    return D.T @ ((D @ L) / inertia_body)


@njit(cache=True)
def angular_momentum_lab(q, omega_lab, inertia_body):
    """L = Dᵀ I_b D Ω_s, the inverse of angular_velocity_lab (to set up a body)."""
    D = rotation_matrix(q)
    return D.T @ ((D @ omega_lab) * inertia_body)


@njit(cache=True)
def angular_velocities_lab(q, L, inertia_body):
    """Ω_s of many bodies: q (nb, 4), L (nb, 3), inertia_body (nb, 3) -> (nb, 3)."""
    nb = q.shape[0]
    omega = np.empty((nb, 3))
    for b in range(nb):
        omega[b, :] = angular_velocity_lab(q[b], L[b], inertia_body[b])
    return omega


@njit(cache=True)
def euler_angular_acceleration(omega_b, torque_b, inertia_body):
    """Ω̇_b from Euler's equations (Eq. 47): I_α Ω̇_α = T_α + (I_β − I_γ) Ω_β Ω_γ."""
    Ix, Iy, Iz = inertia_body[0], inertia_body[1], inertia_body[2]
    wx, wy, wz = omega_b[0], omega_b[1], omega_b[2]
    acc = np.empty(3)
    acc[0] = (torque_b[0] + (Iy - Iz) * wy * wz) / Ix
    acc[1] = (torque_b[1] + (Iz - Ix) * wz * wx) / Iy
    acc[2] = (torque_b[2] + (Ix - Iy) * wx * wy) / Iz
    return acc


# ---------------------------------------------------------------------------
# Omelyan's rotational Verlet with the translational velocity Verlet
# ---------------------------------------------------------------------------


@njit(cache=True)
def omelyan_quaternion_step(q, L, T, inertia_body, tau):
    """q(t + τ) by Eqs. 46–50 from q, L and the lab torque T at time t.

    q(t+τ) = (1 − λ̃) q + b with b = q̇ τ + q̈ τ²/2. Eq. 50 is the root of
    |(1 − λ̃) q + b|² = 1 for |q| = 1; we solve that same quadratic without assuming
    |q| = 1, (1 − λ̃) = [−q·b + sqrt((q·b)² − |q|²(|b|² − 1))]/|q|², which equals Eq. 50
    for a unit q and stops round-off in |q| from accumulating over many steps.
    """
    D = rotation_matrix(q)
    omega_b = (D @ L) / inertia_body
    omega_dot_b = euler_angular_acceleration(omega_b, D @ T, inertia_body)
    q_dot = 0.5 * quaternion_times_pure(q, omega_b)
    q_ddot = 0.5 * quaternion_times_pure(q_dot, omega_b) + 0.5 * quaternion_times_pure(q, omega_dot_b)
    b = q_dot * tau + q_ddot * (0.5 * tau * tau)
    qq = np.dot(q, q)
    qb = np.dot(q, b)
    discriminant = qb * qb - qq * (np.dot(b, b) - 1.0)
    if discriminant < 0.0:
        raise ValueError("omelyan_quaternion_step: rotation per step too large (|Omega_b| tau ~ 1); reduce tau")
    one_minus_lambda = (-qb + math.sqrt(discriminant)) / qq
    return one_minus_lambda * q + b


@njit(cache=True)
def advance_positions(C, U, q, L, F, T, mass, inertia_body, tau):
    """First half of the step: C and q to t + τ in place (Eqs. 48–50).

    C, U, L, F, T: (nb, 3) lab frame; q: (nb, 4); mass: (nb,); inertia_body: (nb, 3).
    F and T are the force and torque at time t.
    """
    for b in range(C.shape[0]):
        for k in range(3):
            C[b, k] += U[b, k] * tau + F[b, k] * (0.5 * tau * tau / mass[b])
        q[b, :] = omelyan_quaternion_step(q[b], L[b], T[b], inertia_body[b], tau)


@njit(cache=True)
def advance_momenta(U, L, F_old, F_new, T_old, T_new, mass, tau):
    """Second half of the step: U and L to t + τ in place with the mean force and torque (Eqs. 51–52)."""
    for b in range(U.shape[0]):
        for k in range(3):
            U[b, k] += (0.5 * tau / mass[b]) * (F_old[b, k] + F_new[b, k])
            L[b, k] += (0.5 * tau) * (T_old[b, k] + T_new[b, k])


# ---------------------------------------------------------------------------
# Mass and inertia of a neutrally buoyant spheroid
# ---------------------------------------------------------------------------


def spheroid_mass_inertia(bz, bx, density):
    """Mass and body-frame principal moments of a uniform spheroid (paper, text after Eq. 36).

    M = ρ (4π/3) bz bx², Ix = Iy = M (bx² + bz²)/5, Iz = 2 M bx²/5; bz is the semi-axis
    along the body z axis. For a neutrally buoyant body ρ is the fluid's mass density,
    ⟨Nc⟩ m / a³ (particle mass m = 1). Returns (M, np.array([Ix, Iy, Iz])).
    """
    for name, value in (("bz", bz), ("bx", bx), ("density", density)):
        if not (np.isfinite(value) and value > 0):
            raise RigidBodyInputError(f"{name} must be a positive finite number, got {value!r}")
    mass = density * (4.0 * math.pi / 3.0) * bz * bx * bx
    transverse = mass * (bx * bx + bz * bz) / 5.0
    axial = 2.0 * mass * bx * bx / 5.0
    return mass, np.array([transverse, transverse, axial])
