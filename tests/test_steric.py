"""Steric spheroid–spheroid and spheroid–wall interactions (paper App. C)."""

import math

import mpmath
import numpy as np
import pytest
from numba import njit
from scipy.optimize import brentq

from engine.steric import (
    WCA_CUTOFF_OVER_SIGMA,
    StericInputError,
    StericParams,
    brent_root_finder,
    contact_function,
    spheroid_wall_gap,
    spheroids_overlap,
    steric_forces,
    wca_energy_and_force,
)

DV = 0.05  # the paper's safety distance
SIGMA0 = 2 * DV
CUTOFF = WCA_CUTOFF_OVER_SIGMA * SIGMA0
BIG_BOX = np.array([1e3, 1e3, 1e3])
ALL_PERIODIC = np.array([True, True, True])


def unit(v):
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def rotate(v, axis, angle):
    """Rodrigues rotation of v about the unit axis by angle."""
    axis = unit(axis)
    return (v * math.cos(angle) + np.cross(axis, v) * math.sin(angle)
            + axis * np.dot(axis, v) * (1 - math.cos(angle)))


def energy_forces(C, e, bz, bx, box=BIG_BOX, periodic=ALL_PERIODIC, walls=False, Ly=0.0):
    C = np.ascontiguousarray(C, dtype=float)
    e = np.ascontiguousarray(e, dtype=float)
    F = np.zeros_like(C)
    T = np.zeros_like(C)
    params = StericParams(DV, 1.0, walls, float(Ly), np.asarray(box, float), np.asarray(periodic))
    U = steric_forces(C, e, np.asarray(bz, float), np.asarray(bx, float), params, F, T)
    return U, F, T


def directional_distance(C1, e1, bz1, bx1, C2, e2, bz2, bx2):
    """dR of the steric shapes (semi-axes inflated by DV)."""
    F = contact_function(C1, e1, bz1 + DV, bx1 + DV, C2, e2, bz2 + DV, bx2 + DV)
    return np.linalg.norm(np.subtract(C2, C1)) * (1 - F ** -0.5)


def place_at_gap(e1, bz1, bx1, e2, bz2, bx2, direction, gap):
    """C2 = t · direction with the directional contact distance dR equal to gap (C1 = 0)."""
    n = unit(direction)
    zero = np.zeros(3)

    def residual(t):
        return directional_distance(zero, e1, bz1, bx1, t * n, e2, bz2, bx2) - gap

    t = brentq(residual, 1e-3, 2 * (bz1 + bz2) + 1.0, xtol=1e-14, rtol=1e-15)
    return t * n


# Pair configurations: (e1, bz1, bx1, e2, bz2, bx2, direction of C2 − C1, dR)
PAIR_CASES = [
    ([0, 0, 1], 6.0, 3.0, [0.1, 0.2, 1.0], 6.0, 3.0, [1, 0.1, 0.05], 0.005),  # nearly parallel, side by side
    ([1, 0, 0], 6.0, 3.0, [0, 0, 1], 6.0, 3.0, [0.3, 1, 0.2], 0.008),  # crossed
    ([0.6, 0.8, 0], 6.0, 3.0, [-0.6, 0.8, 0.3], 4.0, 2.0, [1, -0.4, 0.7], 0.002),  # unequal bodies
    ([0.3, -0.2, 0.9], 9.0, 3.0, [0.7, 0.7, 0.1], 6.0, 3.0, [0.2, 0.5, 1.0], -0.03),  # near tip, compressed
]


@pytest.mark.parametrize("case", PAIR_CASES)
def test_pair_force_and_torque_are_minus_the_energy_gradient(case):
    e1, bz1, bx1, e2, bz2, bx2, direction, gap = case
    e1, e2 = unit(e1), unit(e2)
    C1 = np.array([1.0, 2.0, 3.0])
    C2 = C1 + place_at_gap(e1, bz1, bx1, e2, bz2, bx2, direction, gap)
    bz, bx = [bz1, bz2], [bx1, bx2]
    U, F, T = energy_forces([C1, C2], [e1, e2], bz, bx)
    assert U > 0 and np.linalg.norm(F[0]) > 1.0

    step = 1e-6
    force_num = np.empty(3)
    torque_num = np.empty((2, 3))
    for k in range(3):
        dk = np.eye(3)[k] * step
        Up = energy_forces([C1 + dk, C2], [e1, e2], bz, bx)[0]
        Um = energy_forces([C1 - dk, C2], [e1, e2], bz, bx)[0]
        force_num[k] = -(Up - Um) / (2 * step)
        for body in range(2):
            ep, em = [e1.copy(), e2.copy()], [e1.copy(), e2.copy()]
            ep[body] = rotate(ep[body], np.eye(3)[k], step)
            em[body] = rotate(em[body], np.eye(3)[k], -step)
            Up = energy_forces([C1, C2], ep, bz, bx)[0]
            Um = energy_forces([C1, C2], em, bz, bx)[0]
            torque_num[body, k] = -(Up - Um) / (2 * step)
    assert np.linalg.norm(force_num - F[0]) <= 1e-6 * np.linalg.norm(F[0])
    assert np.linalg.norm(torque_num[0] - T[0]) <= 1e-6 * np.linalg.norm(T[0])
    assert np.linalg.norm(torque_num[1] - T[1]) <= 1e-6 * np.linalg.norm(T[1])


@pytest.mark.parametrize("case", PAIR_CASES)
def test_pair_action_reaction_and_angular_momentum_balance(case):
    e1, bz1, bx1, e2, bz2, bx2, direction, gap = case
    e1, e2 = unit(e1), unit(e2)
    C1 = np.array([-4.0, 0.5, 2.0])
    C2 = C1 + place_at_gap(e1, bz1, bx1, e2, bz2, bx2, direction, gap)
    U, F, T = energy_forces([C1, C2], [e1, e2], [bz1, bz2], [bx1, bx2])
    scale = np.linalg.norm(F[0])
    np.testing.assert_allclose(F[0] + F[1], 0.0, atol=1e-14 * scale)
    balance = T[0] + T[1] + np.cross(C1, F[0]) + np.cross(C2, F[1])
    assert np.linalg.norm(balance) <= 1e-12 * scale * np.linalg.norm(C2)
    # a spheroid cannot be torqued about its own symmetry axis
    assert abs(np.dot(T[0], e1)) <= 1e-12 * np.linalg.norm(T[0])
    assert abs(np.dot(T[1], e2)) <= 1e-12 * np.linalg.norm(T[1])


def test_energy_is_zero_beyond_the_cutoff_and_continuous_at_it():
    e1, e2 = unit([0, 0, 1]), unit([0.3, 0.1, 1])
    C2 = place_at_gap(e1, 6.0, 3.0, e2, 6.0, 3.0, [1, 0.2, 0.1], CUTOFF * (1 + 1e-9))
    U, F, T = energy_forces([np.zeros(3), C2], [e1, e2], [6.0, 6.0], [3.0, 3.0])
    assert U == 0.0 and not F.any() and not T.any()
    C2 = place_at_gap(e1, 6.0, 3.0, e2, 6.0, 3.0, [1, 0.2, 0.1], CUTOFF * (1 - 1e-6))
    U, F, T = energy_forces([np.zeros(3), C2], [e1, e2], [6.0, 6.0], [3.0, 3.0])
    assert 0.0 < U < 1e-8  # U ∝ (dR − cut)² there: the shifted WCA is C¹
    # beyond the quick-rejection distance nothing is computed at all
    far = np.array([0, 0, 2 * 6.0 + 2 * DV + CUTOFF + 1e-9])
    assert energy_forces([np.zeros(3), far], [e1, e1], [6.0, 6.0], [3.0, 3.0])[0] == 0.0


def test_quick_rejection_bound_holds_for_random_pairs():
    """dR ≥ R − (largest steric semi-axis of 1) − (of 2), the bound behind the skip test."""
    rng = np.random.default_rng(7)
    for _ in range(200):
        e1, e2, n = (unit(rng.normal(size=3)) for _ in range(3))
        bz1, bx1, bz2, bx2 = rng.uniform([4, 1, 4, 1], [9, 4, 9, 4])
        R = rng.uniform(0.5, 1.2) * (bz1 + bz2 + 2 * DV)
        dR = directional_distance(np.zeros(3), e1, bz1, bx1, R * n, e2, bz2, bx2)
        assert dR >= R - (bz1 + bz2 + 2 * DV) - 1e-12


@pytest.mark.parametrize("d_over_contact", [0.7, 1.0, 1.3, 2.5])
def test_contact_function_of_aligned_configurations(d_over_contact):
    """sqrt(F) is the scale factor that brings the shapes into contact, so along a symmetry
    line F = (d / contact distance)², and F = 1 exactly at contact."""
    bz, bx = 6.05, 3.05
    z = [0, 0, 1]
    x = [1, 0, 0]
    for e1, e2, direction, contact in [
        (z, z, [1, 0, 0], 2 * bx),  # parallel, side by side
        (z, z, [0, 0, 1], 2 * bz),  # tip to tip
        (x, z, [1, 0, 0], bz + bx),  # T shape, tip of 1 against the side of 2
        (x, z, [0, 1, 0], 2 * bx),  # crossed, stacked
    ]:
        d = d_over_contact * contact
        F = contact_function([0, 0, 0], e1, bz, bx, np.multiply(direction, d), e2, bz, bx)
        assert F == pytest.approx(d_over_contact ** 2, rel=2e-15, abs=0)


def test_overlap_predicate_brackets_contact():
    bz, bx = 6.0, 3.0
    e1, e2 = unit([1, 0.2, 0.3]), unit([-0.2, 1, 0.5])
    n = unit([0.4, 0.1, 1.0])

    def F_at(t):
        return contact_function([0, 0, 0], e1, bz, bx, t * n, e2, bz, bx)

    t_contact = brentq(lambda t: F_at(t) - 1.0, 1.0, 20.0, xtol=1e-14)
    assert spheroids_overlap([0, 0, 0], e1, bz, bx, (t_contact - 1e-9) * n, e2, bz, bx)
    assert not spheroids_overlap([0, 0, 0], e1, bz, bx, (t_contact + 1e-9) * n, e2, bz, bx)
    # at contact the two surfaces share a point: check by dense sampling of surface 1
    u, v = np.meshgrid(np.linspace(0, np.pi, 801), np.linspace(0, 2 * np.pi, 1601), indexing="ij")
    body = np.stack([bx * np.sin(u) * np.cos(v), bx * np.sin(u) * np.sin(v), bz * np.cos(u)], -1)
    b1, b2 = unit(np.cross(e1, [1, 0, 0])), None
    b2 = np.cross(e1, b1)
    points = body[..., 0:1] * b1 + body[..., 1:2] * b2 + body[..., 2:3] * e1
    rel = points - t_contact * n
    A2 = (np.eye(3) - np.outer(e2, e2)) / bx**2 + np.outer(e2, e2) / bz**2
    level = np.einsum("...i,ij,...j->...", rel, A2, rel)
    assert level.min() == pytest.approx(1.0, abs=2e-4)  # sampling resolution ~ (π/800)² bz²/bx²


def test_sphere_pair_reduces_to_radial_lennard_jones():
    R1, R2 = 2.0, 3.0
    direction = unit([0.3, -0.5, 0.8])
    for gap in [-0.05, 0.0, 0.006, 0.0119]:
        d = R1 + R2 + 2 * DV + gap
        C1 = np.array([5.0, 5.0, 5.0])
        C2 = C1 + d * direction
        U, F, T = energy_forces([C1, C2], [[0, 0, 1], [1, 0, 0]], [R1, R2], [R1, R2])
        s = SIGMA0 / (gap + SIGMA0)
        assert U == pytest.approx(4 * (s**12 - s**6) + 1, rel=1e-12)
        u_prime = 24 / SIGMA0 * (2 * s**13 - s**7)
        np.testing.assert_allclose(F[0], -u_prime * direction, rtol=1e-11, atol=1e-11 * u_prime)
        assert np.linalg.norm(T[0]) <= 1e-12 * u_prime * d


def test_minimum_image_across_a_periodic_boundary():
    box = np.array([40.0, 30.0, 50.0])
    e1, e2 = unit([0, 0.2, 1]), unit([0.5, 0, 1])
    offset = place_at_gap(e1, 6.0, 3.0, e2, 6.0, 3.0, [-1, 0.1, 0.2], 0.004)
    C1 = np.array([1.0, 15.0, 25.0])
    C2_image = C1 + offset  # x < 0: lies outside the box
    C2_wrapped = C2_image + np.array([box[0], 0, 0])
    U_ref, F_ref, T_ref = energy_forces([C1, C2_image], [e1, e2], [6, 6], [3, 3], box=box)
    U, F, T = energy_forces([C1, C2_wrapped], [e1, e2], [6, 6], [3, 3], box=box)
    assert U_ref > 0 and U == pytest.approx(U_ref, rel=1e-12)
    np.testing.assert_allclose(F, F_ref, rtol=1e-9)
    np.testing.assert_allclose(T, T_ref, rtol=1e-9)
    # not periodic in x: the wrapped body is far away
    U_open, F_open, _ = energy_forces([C1, C2_wrapped], [e1, e2], [6, 6], [3, 3], box=box,
                                      periodic=np.array([False, True, True]))
    assert U_open == 0.0 and not F_open.any()


def wall_energy(C, e, bz, bx, Ly):
    return energy_forces([C], [e], [bz], [bx], walls=True, Ly=Ly, periodic=np.array([True, False, True]))


@pytest.mark.parametrize("near_top", [False, True])
def test_wall_force_and_torque_by_finite_differences(near_top):
    bz, bx, Ly = 6.0, 3.0, 9.0
    e = unit([0.8, 0.45, 0.4])
    extent = math.sqrt((bx + DV) ** 2 + ((bz + DV) ** 2 - (bx + DV) ** 2) * e[1] ** 2)
    h = 0.004
    y = Ly - h - DV - extent if near_top else h + DV + extent
    C = np.array([3.0, y, 4.0])
    U, F, T = wall_energy(C, e, bz, bx, Ly)
    assert U > 0 and abs(F[0, 1]) > 1
    assert F[0, 1] < 0 if near_top else F[0, 1] > 0
    assert F[0, 0] == 0.0 and F[0, 2] == 0.0
    step = 1e-6
    dy = np.array([0, step, 0])
    Fy_num = -(wall_energy(C + dy, e, bz, bx, Ly)[0] - wall_energy(C - dy, e, bz, bx, Ly)[0]) / (2 * step)
    assert Fy_num == pytest.approx(F[0, 1], rel=1e-6)
    T_num = np.array([
        -(wall_energy(C, rotate(e, np.eye(3)[k], step), bz, bx, Ly)[0]
          - wall_energy(C, rotate(e, np.eye(3)[k], -step), bz, bx, Ly)[0]) / (2 * step)
        for k in range(3)
    ])
    assert np.linalg.norm(T_num - T[0]) <= 1e-6 * np.linalg.norm(T[0])
    assert T[0, 1] == 0.0


def test_sphere_wall_is_lennard_jones_in_the_gap_and_switchable():
    R, Ly = 3.0, 7.0
    for gap in [0.001, 0.01]:
        C = np.array([1.0, R + 2 * DV + gap, 1.0])
        U, F, T = wall_energy(C, [0, 0, 1], R, R, Ly)
        s = SIGMA0 / (gap + SIGMA0)
        assert U == pytest.approx(4 * (s**12 - s**6) + 1, rel=1e-12)
        assert F[0, 1] == pytest.approx(24 / SIGMA0 * (2 * s**13 - s**7), rel=1e-12)
        assert np.all(T == 0.0)
    # wall_planes off: no wall potential; on with periodic y: the "walls removed, potential kept" control
    C = np.array([[1.0, R + 2 * DV + 0.001, 1.0]])
    U_off = energy_forces(C, [[0, 0, 1]], [R], [R], walls=False, Ly=Ly)[0]
    U_on_periodic = energy_forces(C, [[0, 0, 1]], [R], [R], walls=True, Ly=Ly, periodic=ALL_PERIODIC)[0]
    assert U_off == 0.0 and U_on_periodic > 0.0


def test_interpenetration_raises():
    with pytest.raises(ValueError):
        energy_forces([[0, 0, 0], [5.0, 0, 0]], [[0, 0, 1], [0, 0, 1]], [6, 6], [3, 3])
    with pytest.raises(ValueError):
        wca_energy_and_force(-SIGMA0, SIGMA0, 1.0)


def test_wall_gap_helper_against_surface_sampling():
    bz, bx, Ly = 6.0, 3.0, 14.0
    e = unit([0.3, 0.7, 0.2])
    C = np.array([2.0, 6.5, -1.0])
    u, v = np.meshgrid(np.linspace(0, np.pi, 1201), np.linspace(0, 2 * np.pi, 1201), indexing="ij")
    b1 = unit(np.cross(e, [1, 0, 0]))
    b2 = np.cross(e, b1)
    y = C[1] + (bx * np.sin(u) * np.cos(v) * b1[1] + bx * np.sin(u) * np.sin(v) * b2[1] + bz * np.cos(u) * e[1])
    sampled = min(y.min(), Ly - y.max())
    assert spheroid_wall_gap(C, e, bz, bx, Ly) == pytest.approx(sampled, abs=1e-4)
    assert spheroid_wall_gap([0, 2.0, 0], [0, 1, 0], bz, bx, Ly) == pytest.approx(-4.0)
    with pytest.raises(StericInputError, match="bx"):
        spheroid_wall_gap(C, e, bz, -1.0, Ly)
    with pytest.raises(StericInputError, match="axis"):
        spheroids_overlap(C, [0, 0, 0], bz, bx, C + 20, e, bz, bx)


# --- Brent's method on functions with known roots ------------------------------------------


@njit
def _cos_minus_x(x, p):
    return math.cos(x) - x


@njit
def _cubic(x, p):
    return x * x * x - 2.0 * x - 5.0


@njit
def _steep_tanh(x, p):
    return math.tanh(p[0] * (x - p[1]))


@njit
def _flat_near_root(x, p):
    return (x - p[0]) ** 3


BRENT_CASES = [
    (_cos_minus_x, np.zeros(1), 0.0, 1.0, mpmath.findroot(lambda x: mpmath.cos(x) - x, 0.7)),
    (_cubic, np.zeros(1), 2.0, 3.0, mpmath.findroot(lambda x: x**3 - 2 * x - 5, 2.1)),
    (_steep_tanh, np.array([200.0, 0.123456789012345]), -1.0, 1.0, mpmath.mpf("0.123456789012345")),
    (_flat_near_root, np.array([1 / 3]), 0.0, 1.0, mpmath.mpf(1) / 3),
]


@pytest.mark.parametrize("f, params, a, b, exact", BRENT_CASES)
def test_brent_finds_roots_to_1e_14(f, params, a, b, exact):
    solve = brent_root_finder(f)
    root, n_eval = solve(params, a, b, 1e-15, 4 * np.finfo(float).eps, 200)
    assert abs(root - float(exact)) < 1e-14  # a bracketing method: holds for the triple root too
    assert n_eval < 200


def test_brent_rejects_an_interval_without_a_sign_change():
    solve = brent_root_finder(_cubic)
    with pytest.raises(ValueError):
        solve(np.zeros(1), 3.0, 4.0, 1e-15, 1e-15, 100)


# --- steric forces driving the rigid-body integrator ----------------------------------------


def integrate(C, e, U, omega, tau, t_end, walls=False, Ly=0.0):
    """Spheroids (bz = 6, bx = 3, neutrally buoyant at ρ = 10) under the steric forces alone,
    integrated by Omelyan's scheme. Returns the initial energy, the largest steric energy, the
    largest energy error, the largest change of the total momentum and the final velocities."""
    from engine.rigid_body import (advance_momenta, advance_positions, angular_momentum_lab, angular_velocity_body,
                                   body_axes, quaternion_from_axis, spheroid_mass_inertia)

    nb = len(C)
    M, I = spheroid_mass_inertia(6.0, 3.0, 10.0)
    mass, inertia = np.full(nb, M), np.tile(I, (nb, 1))
    bz, bx = np.full(nb, 6.0), np.full(nb, 3.0)
    C, U = np.array(C, float), np.array(U, float)
    q = np.array([quaternion_from_axis(axis) for axis in e])
    L = np.array([angular_momentum_lab(q[b], np.asarray(omega[b], float), I) for b in range(nb)])
    box, periodic = np.full(3, 100.0), np.array([True, not walls, True])

    def forces():
        F, T = np.zeros((nb, 3)), np.zeros((nb, 3))
        params = StericParams(DV, 1.0, walls, Ly, box, periodic)
        return steric_forces(C, body_axes(q), bz, bx, params, F, T), F, T

    def energy(potential):
        kinetic = 0.5 * (mass[:, None] * U * U).sum()
        for b in range(nb):
            w = angular_velocity_body(q[b], L[b], inertia[b])
            kinetic += 0.5 * np.dot(w * inertia[b], w)
        return kinetic + potential

    potential, F, T = forces()
    E0, P0 = energy(potential), (mass[:, None] * U).sum(0)
    peak, worst, dP = 0.0, 0.0, 0.0
    for _ in range(int(round(t_end / tau))):
        advance_positions(C, U, q, L, F, T, mass, inertia, tau)
        potential, F_new, T_new = forces()
        advance_momenta(U, L, F, F_new, T, T_new, mass, tau)
        F, T = F_new, T_new
        peak, worst = max(peak, potential), max(worst, abs(energy(potential) - E0))
        dP = max(dP, np.abs((mass[:, None] * U).sum(0) - P0).max())
    return E0, peak, worst, dP / (M * np.abs(U).max()), U


def collide(tau):
    """Two bodies, off-centre and tilted, surfaces 0.65 apart, closing at 0.1."""
    return integrate(C=[[40.0, 3.6, 40.0], [47.2, 3.6, 43.0]], e=[[0.0, 0.1, 1.0], [0.4, -0.1, 1.0]],
                     U=[[0.05, 0.0, 0.0], [-0.05, 0.0, 0.0]], omega=[[0.0, 0.0, 0.002], [0.0, 0.001, 0.0]],
                     tau=tau, t_end=6.0)


def test_a_steric_collision_conserves_energy_to_second_order_in_tau():
    E0, peak, err_coarse, dP, U = collide(0.004)
    _, _, err_fine, _, _ = collide(0.002)
    assert peak > 1.0  # the bodies really pressed into the potential (peak ≈ 4.2 kT)
    assert U[0, 0] < 0 < U[1, 0]  # and bounced
    assert dP < 1e-13  # F1 = −F2 exactly
    assert err_coarse < 2e-3 * E0
    assert 3.5 < err_coarse / err_fine < 4.5


def test_a_wall_collision_conserves_energy_to_second_order_in_tau():
    def bounce(tau):  # a tilted, spinning body thrown at the wall y = 0 of a slit of width 12
        return integrate(C=[[50.0, 3.6, 50.0]], e=[[0.5, 0.3, 1.0]], U=[[0.01, -0.08, 0.0]],
                         omega=[[0.003, 0.0, 0.002]], tau=tau, t_end=4.0, walls=True, Ly=12.0)

    E0, peak, err_coarse, _, U = bounce(0.004)
    _, _, err_fine, _, _ = bounce(0.002)
    assert peak > 1.0 and U[0, 1] > 0  # pressed into the wall potential and bounced
    assert err_coarse < 2e-3 * E0
    assert 3.5 < err_coarse / err_fine < 4.5
