"""Rigid-body frames, quaternions and Omelyan's rotational Verlet (paper Eqs. 36, 44–52, App. A)."""

import math

import numpy as np
import pytest
from scipy.integrate import quad

from engine.rigid_body import (
    RigidBodyInputError,
    advance_momenta,
    advance_positions,
    angular_momentum_lab,
    angular_velocity_body,
    angular_velocity_lab,
    body_axis,
    quaternion_from_axis,
    rotation_matrix,
    spheroid_mass_inertia,
)


def random_unit_quaternions(n, seed):
    q = np.random.default_rng(seed).normal(size=(n, 4))
    return q / np.linalg.norm(q, axis=1)[:, None]


def rodrigues(axis, angle):
    """Active rotation matrix by angle about the unit axis."""
    n = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -n[2], n[1]], [n[2], 0, -n[0]], [-n[1], n[0], 0]])
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K


def run(q, L, inertia, tau, n_steps, torque=None, force=None, mass=1.0, C=None, U=None):
    """Integrate one body with a constant lab force and torque through the two half steps."""
    C = np.zeros((1, 3)) if C is None else np.array(C, float).reshape(1, 3)
    U = np.zeros((1, 3)) if U is None else np.array(U, float).reshape(1, 3)
    q = np.array(q, float).reshape(1, 4)
    L = np.array(L, float).reshape(1, 3)
    F = np.zeros((1, 3)) if force is None else np.array(force, float).reshape(1, 3)
    T = np.zeros((1, 3)) if torque is None else np.array(torque, float).reshape(1, 3)
    m = np.array([mass])
    I = np.array(inertia, float).reshape(1, 3)
    for _ in range(n_steps):
        advance_positions(C, U, q, L, F, T, m, I, tau)
        advance_momenta(U, L, F, F, T, T, m, tau)
    return C[0], U[0], q[0], L[0]


def test_rotation_matrix_is_a_proper_rotation():
    for q in random_unit_quaternions(50, seed=1):
        D = rotation_matrix(q)
        np.testing.assert_allclose(D @ D.T, np.eye(3), atol=1e-15)
        assert np.linalg.det(D) == pytest.approx(1.0, abs=1e-14)


def test_rotation_matrix_of_a_known_rotation():
    """q = (cos θ/2, sin θ/2 n) rotates body vectors into the lab by R(n, θ): D = Rᵀ."""
    rng = np.random.default_rng(2)
    for _ in range(20):
        n = rng.normal(size=3)
        n /= np.linalg.norm(n)
        theta = rng.uniform(-np.pi, np.pi)
        q = np.concatenate([[math.cos(theta / 2)], math.sin(theta / 2) * n])
        np.testing.assert_allclose(rotation_matrix(q), rodrigues(n, theta).T, atol=1e-15)
    # a quarter turn about z: the body x axis points along lab y, so D maps lab y to body x
    q = np.array([math.cos(np.pi / 4), 0, 0, math.sin(np.pi / 4)])
    np.testing.assert_allclose(rotation_matrix(q) @ [0, 1, 0], [1, 0, 0], atol=1e-15)
    np.testing.assert_allclose(body_axis(np.array([1.0, 0, 0, 0])), [0, 0, 1])


def test_quaternion_from_axis_round_trip():
    rng = np.random.default_rng(3)
    axes = list(rng.normal(size=(100, 3)))
    axes += [np.array(v, float) for v in ([0, 0, 1], [0, 0, -1], [1, 0, 0], [0, 0, -5.0],
                                          [1e-9, 0, -1], [0, -3e-12, -1], [1e-300, 0, 1])]
    for e in axes:
        q = quaternion_from_axis(e)
        assert np.dot(q, q) == pytest.approx(1.0, abs=5e-16)
        np.testing.assert_allclose(body_axis(q), e / np.linalg.norm(e), rtol=0, atol=1e-15)
    for bad in ([0, 0, 0], [np.nan, 0, 1], [1, 2]):
        with pytest.raises(RigidBodyInputError, match="axis"):
            quaternion_from_axis(bad)


def test_angular_velocity_and_momentum_are_inverse():
    inertia = np.array([3.0, 3.0, 1.2])
    for q in random_unit_quaternions(10, seed=4):
        L = np.random.default_rng(5).normal(size=3)
        omega = angular_velocity_lab(q, L, inertia)
        np.testing.assert_allclose(angular_momentum_lab(q, omega, inertia), L, atol=1e-14)
        np.testing.assert_allclose(rotation_matrix(q) @ omega, angular_velocity_body(q, L, inertia), atol=1e-14)
    # a sphere: Ω = L / I in any orientation
    np.testing.assert_allclose(angular_velocity_lab(q, L, np.full(3, 2.0)), L / 2.0, atol=1e-15)


def free_top_errors(tau, inertia, L0, q0, t_end):
    """Largest kinetic-energy error of a torque-free top over [0, t_end]."""
    q, L = q0.copy(), L0.copy()
    omega = angular_velocity_body(q, L, inertia)
    E0 = 0.5 * np.dot(omega * inertia, omega)
    worst = 0.0
    n_steps = int(round(t_end / tau))
    for _ in range(n_steps):
        _, _, q, L = run(q, L, inertia, tau, 1)
        omega = angular_velocity_body(q, L, inertia)
        worst = max(worst, abs(0.5 * np.dot(omega * inertia, omega) - E0))
    return worst / E0, q, L


def test_free_asymmetric_top_energy_error_is_second_order():
    inertia = np.array([1.0, 2.0, 3.0])  # rotation near the unstable middle axis is avoided
    L0 = np.array([0.3, 1.0, 0.5])
    q0 = quaternion_from_axis(np.array([1.0, 2.0, 3.0]))
    errors = []
    for tau in (0.02, 0.01, 0.005):
        err, q, L = free_top_errors(tau, inertia, L0, q0, t_end=10.0)
        errors.append(err)
        np.testing.assert_array_equal(L, L0)  # no torque: the lab angular momentum is constant
        assert np.linalg.norm(rotation_matrix(q) @ L) == pytest.approx(np.linalg.norm(L0), rel=1e-14)
    ratios = [errors[0] / errors[1], errors[1] / errors[2]]
    assert errors[0] < 1e-5
    assert all(3.6 < r < 4.4 for r in ratios), (errors, ratios)


def test_symmetric_top_precesses_about_L_at_L_over_I_perp():
    """A torque-free symmetric top: e rotates rigidly about L with rate |L| / I⊥."""
    mass, inertia = spheroid_mass_inertia(6.0, 3.0, 10.0)
    e0 = np.array([0.0, 0.6, 0.8])
    q0 = quaternion_from_axis(e0)
    L0 = np.array([0.0, 0.0, 1.0]) * inertia[0] * 0.05  # precession rate 0.05
    t_end = 40.0  # two radians of precession
    exact = rodrigues(L0, np.linalg.norm(L0) / inertia[0] * t_end) @ e0
    errors = []
    for tau in (0.1, 0.05, 0.025):
        _, _, q, _ = run(q0, L0, inertia, tau, int(round(t_end / tau)))
        errors.append(np.linalg.norm(body_axis(q) - exact))
    assert errors[0] < 1e-3
    assert 3.6 < errors[0] / errors[1] < 4.4 and 3.6 < errors[1] / errors[2] < 4.4, errors


def test_constant_torque_changes_L_linearly_and_spins_up_a_sphere():
    inertia = np.full(3, 2.5)
    torque = np.array([0.0, 0.3, 0.4])  # |T| = 0.5
    tau, n_steps = 0.01, 400
    e0 = np.array([1.0, 0.0, 0.0])  # the body axis starts perpendicular to T
    q0 = quaternion_from_axis(e0)
    _, _, q, L = run(q0, np.zeros(3), inertia, tau, n_steps, torque=torque)
    t = tau * n_steps
    np.testing.assert_allclose(L, torque * t, rtol=1e-13)
    # the sphere turns about the fixed axis T by θ = |T| t² / (2 I)
    angle = np.linalg.norm(torque) * t * t / (2 * inertia[0])
    exact = rodrigues(torque, angle) @ e0
    assert np.linalg.norm(body_axis(q) - exact) < 1e-4 * angle


def test_translational_verlet_is_exact_for_a_constant_force():
    C0, U0, force, mass = np.array([1.0, -2.0, 0.5]), np.array([0.1, 0.2, -0.3]), np.array([0.7, -0.2, 0.05]), 3.0
    tau, n_steps = 0.05, 2000
    C, U, _, _ = run([1.0, 0, 0, 0], np.zeros(3), np.ones(3), tau, n_steps, force=force, mass=mass, C=C0, U=U0)
    t = tau * n_steps
    np.testing.assert_allclose(C, C0 + U0 * t + force * t * t / (2 * mass), rtol=1e-12)
    np.testing.assert_allclose(U, U0 + force * t / mass, rtol=1e-12)


def test_quaternion_stays_normalised_over_1e5_steps():
    mass, inertia = spheroid_mass_inertia(6.0, 3.0, 10.0)
    q = quaternion_from_axis(np.array([0.3, -0.4, 0.8]))
    L = np.array([1.0, -2.0, 0.5]) * inertia[0] * 0.5  # |Ω| τ ≈ 0.04 per step
    torque = np.array([0.2, 0.1, -0.3]) * inertia[0] * 0.01
    worst = 0.0
    for _ in range(100):
        q_out = run(q, L, inertia, 0.03, 1000, torque=torque)
        q, L = q_out[2], q_out[3]
        worst = max(worst, abs(np.linalg.norm(q) - 1.0))
    assert worst < 1e-14


def test_spheroid_mass_and_inertia_by_quadrature():
    bz, bx, rho = 6.0, 3.0, 10.0
    M, I = spheroid_mass_inertia(bz, bx, rho)

    def r2(z):  # squared radius of the cross-section at height z
        return bx * bx * (1 - z * z / (bz * bz))

    mass = quad(lambda z: rho * math.pi * r2(z), -bz, bz)[0]
    Iz = quad(lambda z: rho * math.pi * r2(z) ** 2 / 2, -bz, bz)[0]  # stacked discs
    Ix = quad(lambda z: rho * math.pi * (r2(z) ** 2 / 4 + z * z * r2(z)), -bz, bz)[0]
    assert M == pytest.approx(mass, rel=1e-13)
    np.testing.assert_allclose(I, [Ix, Ix, Iz], rtol=1e-13)
    M_sphere, I_sphere = spheroid_mass_inertia(2.0, 2.0, 1.0)
    np.testing.assert_allclose(I_sphere, 0.4 * M_sphere * 4.0, rtol=1e-15)
    with pytest.raises(RigidBodyInputError, match="bx"):
        spheroid_mass_inertia(6.0, 0.0, 10.0)
    with pytest.raises(RigidBodyInputError, match="density"):
        spheroid_mass_inertia(6.0, 3.0, float("nan"))
