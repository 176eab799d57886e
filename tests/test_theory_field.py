"""Physics of the analytic flow field: boundary conditions, Stokes equations, limits.

Each check compares against a law the exact field obeys, with a tolerance derived from
the error of the numerical method used in the check (finite differences, truncated
asymptotics), and a perturbed field is shown to violate the same check.
"""

import math

import numpy as np
import pytest

from analysis.theory import (
    flow_field,
    force_dipole,
    source_doublet,
    stream_function,
    surface_velocity,
    swim_speed,
)
from analysis.theory import gegenbauer

SHAPES = [(1.0, 1.0), (1.0, float(np.nextafter(1.0, 0.0))), (2.0, 1.0), (6.0, 3.0), (1.0, math.sqrt(1 - 0.999**2))]
SHAPE_IDS = ["sphere", "e=1.5e-8", "bz/bx=2", "bz=6,bx=3", "e=0.999"]


def surface_points(bz, bx, n=41, azimuth=0.4):
    zeta = np.cos(np.linspace(0.0, math.pi, n))
    rho = bx * np.sqrt((1 - zeta) * (1 + zeta))
    return np.stack([rho * math.cos(azimuth), rho * math.sin(azimuth), bz * zeta], axis=-1)


def outward_normals(points, bz, bx):
    n = np.stack([points[:, 0] / bx**2, points[:, 1] / bx**2, points[:, 2] / bz**2], axis=-1)
    return n / np.linalg.norm(n, axis=-1, keepdims=True)


def blake_velocity(points, R, B1, B2):
    """Blake's squirmer (lab frame, Blake 1971), the paper's limit bx = bz."""
    r = np.linalg.norm(points, axis=-1)
    rho = np.hypot(points[..., 0], points[..., 1])
    cos_t, sin_t = points[..., 2] / r, rho / r
    s = R / r
    u_r = 2 / 3 * B1 * s**3 * cos_t + B2 * (s**4 - s**2) * (1.5 * cos_t**2 - 0.5)
    u_t = B1 * s**3 * sin_t / 3 + B2 * s**4 * sin_t * cos_t
    v_rho = u_r * sin_t + u_t * cos_t
    with np.errstate(invalid="ignore", divide="ignore"):
        unit_x = np.where(rho > 0, points[..., 0] / rho, 0.0)
        unit_y = np.where(rho > 0, points[..., 1] / rho, 0.0)
    return np.stack([v_rho * unit_x, v_rho * unit_y, u_r * cos_t - u_t * sin_t], axis=-1)


# ------------------------------------------------------------ boundary conditions --------


@pytest.mark.parametrize(("bz", "bx"), SHAPES, ids=SHAPE_IDS)
@pytest.mark.parametrize(("B1", "B2"), [(1.0, 0.0), (0.0, 1.0), (0.3, -1.2)])
def test_surface_velocity_is_the_squirming_velocity(bz, bx, B1, B2):
    """Body frame on the surface: v = u_sq, hence no penetration (u_sq is tangential)."""
    points = surface_points(bz, bx)
    v = flow_field(points, bz, bx, B1, B2, frame="body")
    u_sq = surface_velocity(points, bz, bx, B1, B2)
    scale = abs(B1) + abs(B2)
    normals = outward_normals(points, bz, bx)
    assert np.all(np.isfinite(v))
    assert np.max(np.abs(np.sum(v * normals, axis=-1))) <= 1e-12 * scale
    assert np.max(np.abs(np.sum(u_sq * normals, axis=-1))) <= 1e-14 * scale
    assert np.max(np.linalg.norm(v - u_sq, axis=-1)) <= 1e-12 * scale


@pytest.mark.parametrize(("bz", "bx"), SHAPES, ids=SHAPE_IDS)
def test_body_frame_stream_function_vanishes_on_the_surface(bz, bx):
    points = surface_points(bz, bx)
    psi = stream_function(points, bz, bx, 0.7, 2.0, frame="body")
    psi_lab = stream_function(points, bz, bx, 0.7, 2.0, frame="lab")
    rho2 = points[:, 0] ** 2 + points[:, 1] ** 2
    # Ψ_body = 0 on the surface and Ψ_lab = −U0 ρ²/2 there; the scale of Ψ is B·bz².
    assert np.max(np.abs(psi)) <= 1e-13 * 2.7 * bz**2
    assert np.allclose(psi_lab, -0.5 * swim_speed(bz, bx, 0.7) * rho2, rtol=0, atol=1e-13 * 2.7 * bz**2)


def test_squirming_velocity_of_a_sphere_is_blakes():
    """u_sq = (B1 sin θ + B2 sin θ cos θ) e_θ, projected from any radius."""
    theta = np.linspace(0.0, math.pi, 13)
    phi = 1.1
    directions = np.stack([np.sin(theta) * math.cos(phi), np.sin(theta) * math.sin(phi), np.cos(theta)], axis=-1)
    e_theta = np.stack([np.cos(theta) * math.cos(phi), np.cos(theta) * math.sin(phi), -np.sin(theta)], axis=-1)
    expected = ((0.4 + 1.5 * np.cos(theta)) * np.sin(theta))[:, None] * e_theta
    for radius in (0.3, 2.0, 17.0):  # inside, outside and far: all project to r = 2
        u = surface_velocity(radius * directions, 2.0, 2.0, 0.4, 1.5)
        assert np.allclose(u, expected, rtol=0, atol=1e-15)


def test_squirming_velocity_at_equator_and_poles():
    bz, bx = 2.0, 1.0
    u = surface_velocity(np.array([[1.0, 0, 0], [0, 0, 2.0], [0, 0, -2.0]]), bz, bx, 0.5, 1.0)
    assert np.allclose(u[0], [0, 0, -0.5], atol=1e-16)  # −B1 e_z at the equator
    assert np.allclose(u[1:], 0.0, atol=1e-16)  # stagnation at the poles


# ------------------------------------------------------------ Stokes equations -----------

D1 = np.array([1.0, -8.0, 0.0, 8.0, -1.0]) / 12.0  # 4th-order central first derivative
D2 = np.array([-1.0, 16.0, -30.0, 16.0, -1.0]) / 12.0  # 4th-order central second derivative


def e_squared_terms(f, rho, h):
    """The three terms of E²f = f_ρρ − f_ρ/ρ + f_zz at the centre of a (5, 5) grid f[ρ, z]."""
    f_rr = D2 @ f[:, 2] / h**2
    f_r = D1 @ f[:, 2] / h
    f_zz = D2 @ f[2, :] / h**2
    return f_rr, -f_r / rho, f_zz


def biharmonic_residual(psi_of, rho0, z0, h):
    """E⁴Ψ at (ρ0, z0) by nested 4th-order differences, and the size of its three terms."""
    offsets = np.arange(-4, 5) * h
    rho, z = np.meshgrid(rho0 + offsets, z0 + offsets, indexing="ij")
    psi = psi_of(rho, z)
    e2 = np.empty((5, 5))
    for i in range(5):
        for j in range(5):
            e2[i, j] = sum(e_squared_terms(psi[i : i + 5, j : j + 5], rho0 + (i - 2) * h, h))
    terms = e_squared_terms(e2, rho0, h)
    return sum(terms), max(abs(t) for t in terms)


def psi_on_plane(bz, bx, B1, B2, frame="lab"):
    def psi_of(rho, z):
        points = np.stack([rho, np.zeros_like(rho), z], axis=-1)
        return stream_function(points, bz, bx, B1, B2, frame=frame)

    return psi_of


@pytest.mark.parametrize(("bz", "bx"), [(1.0, 1.0), (2.0, 1.0), (1.0, 0.1)], ids=["sphere", "2:1", "10:1"])
@pytest.mark.parametrize(("rho0", "z0"), [(1.4, 0.9), (0.5, 2.3), (3.0, -1.0)])
def test_force_dipole_mode_is_biharmonic(bz, bx, rho0, z0):
    """E⁴Ψ = 0 (Stokes) for the B2 mode, whose vorticity E²Ψ is not zero.

    The terms of E²(E²Ψ) cancel to ~1e-7 of their size; error budget with h = 0.02:
    truncation ∝ h⁴ ≈ 2e-7, rounding ∝ ε/h⁴ ≈ 1e-8. The same check on a slightly
    non-Stokesian Ψ (× (1 + 0.01 z)) fails by orders of magnitude.
    """
    h = 0.02
    psi_of = psi_on_plane(bz, bx, 0.0, 1.0)
    residual, size = biharmonic_residual(psi_of, rho0, z0, h)
    rho, z = np.meshgrid(rho0 + np.arange(-2, 3) * h, z0 + np.arange(-2, 3) * h, indexing="ij")
    vorticity_terms = e_squared_terms(psi_of(rho, z), rho0, h)
    assert abs(sum(vorticity_terms)) > 1e-2 * max(abs(t) for t in vorticity_terms)  # rotational
    assert abs(residual) <= 2e-5 * size
    perturbed, size_p = biharmonic_residual(lambda r, z: psi_of(r, z) * (1 + 0.01 * z), rho0, z0, h)
    assert abs(perturbed) > 1e-3 * size_p


@pytest.mark.parametrize(("bz", "bx"), [(1.0, 1.0), (2.0, 1.0), (1.0, 0.1)], ids=["sphere", "2:1", "10:1"])
@pytest.mark.parametrize(("rho0", "z0"), [(1.4, 0.9), (0.5, 2.3), (3.0, -1.0)])
def test_swimming_mode_is_a_potential_flow(bz, bx, rho0, z0):
    """E²Ψ = 0 for the B1 mode: H2(τ)G2(ζ) lies in the kernel of E² (Eq. 8), so it is Stokes flow
    with zero vorticity. With h = 2e-3 the terms of E²Ψ cancel up to the truncation error
    (∝ h⁴, ≲ 1e-7 of their size here) and the rounding error (≈ 30 ε |Ψ|/h² from the stencil
    weights); a perturbed Ψ (× (1 + 0.01 z)) exceeds that bound by far."""
    h = 2e-3
    psi_of = psi_on_plane(bz, bx, 1.0, 0.0)
    offsets = np.arange(-2, 3) * h
    rho, z = np.meshgrid(rho0 + offsets, z0 + offsets, indexing="ij")
    psi = psi_of(rho, z)
    terms = e_squared_terms(psi, rho0, h)
    bound = 1e-7 * max(abs(t) for t in terms) + 30 * np.finfo(float).eps * abs(psi[2, 2]) / h**2
    assert abs(sum(terms)) <= bound
    perturbed = e_squared_terms(psi * (1 + 0.01 * z), rho0, h)
    assert abs(sum(perturbed)) > 100 * bound


@pytest.mark.parametrize(("bz", "bx"), [(1.0, 1.0), (2.0, 1.0), (1.0, 0.1)], ids=["sphere", "2:1", "10:1"])
def test_velocity_is_the_curl_of_the_stream_function(bz, bx):
    """v_ρ = (1/ρ) ∂Ψ/∂z and v_z = −(1/ρ) ∂Ψ/∂ρ, in both frames (4th-order differences)."""
    h = 1e-3
    rho0, z0 = 0.8, 1.3
    for frame in ("lab", "body"):
        psi_of = psi_on_plane(bz, bx, 0.6, -1.4, frame)
        steps = np.arange(-2, 3) * h
        dpsi_drho = D1 @ psi_of(rho0 + steps, np.full(5, z0)) / h
        dpsi_dz = D1 @ psi_of(np.full(5, rho0), z0 + steps) / h
        v = flow_field([rho0, 0.0, z0], bz, bx, 0.6, -1.4, frame=frame)
        scale = np.linalg.norm(v)
        assert abs(v[0] - dpsi_dz / rho0) <= 1e-9 * scale
        assert abs(v[2] + dpsi_drho / rho0) <= 1e-9 * scale
        assert v[1] == 0.0


@pytest.mark.parametrize(("bz", "bx"), [(1.0, 1.0), (2.0, 1.0), (1.0, 0.1)], ids=["sphere", "2:1", "10:1"])
def test_velocity_is_divergence_free(bz, bx):
    """∇·v = 0 by 4th-order differences in x, y, z: the three terms cancel to ~1e-9."""
    h = 1e-3
    rng = np.random.default_rng(7)
    directions = rng.normal(size=(6, 3))
    directions /= np.linalg.norm(directions, axis=-1, keepdims=True)
    for d in directions:
        p = 1.7 * d * np.array([bx, bx, bz])  # 1.7 times "outside the surface" along d
        terms = []
        for axis in range(3):
            stencil = p + np.outer(np.arange(-2, 3) * h, np.eye(3)[axis])
            terms.append(D1 @ flow_field(stencil, bz, bx, 0.8, 2.5)[:, axis] / h)
        assert abs(sum(terms)) <= 1e-8 * max(abs(t) for t in terms)


# ------------------------------------------------------------ limits ---------------------


@pytest.mark.parametrize("bx", [1.0, float(np.nextafter(1.0, 0.0))], ids=["bx==bz", "e=1.5e-8"])
@pytest.mark.parametrize("frame", ["lab", "body"])
def test_sphere_is_blakes_squirmer(bx, frame):
    rng = np.random.default_rng(3)
    directions = rng.normal(size=(200, 3))
    directions /= np.linalg.norm(directions, axis=-1, keepdims=True)
    radii = 10 ** rng.uniform(0, 6, size=200)
    radii[:20] = 1.0 + 1e-9
    points = radii[:, None] * directions
    B1, B2 = 0.9, -2.2
    expected = blake_velocity(points, 1.0, B1, B2)
    if frame == "body":
        expected[:, 2] -= 2 * B1 / 3
    v = flow_field(points, 1.0, bx, B1, B2, frame=frame)
    error = np.linalg.norm(v - expected, axis=-1) / np.linalg.norm(expected, axis=-1)
    assert np.max(error) <= 1e-12


def test_small_eccentricity_converges_to_the_sphere_like_e_squared():
    points = np.array([[1.3, 0.2, 0.9], [0.1, 0.0, 2.5], [-3.0, 1.0, -2.0]])
    errors = []
    for e in (1e-2, 1e-3):
        bx = math.sqrt((1 - e) * (1 + e))
        v = flow_field(points, 1.0, bx, 1.0, 2.0)
        errors.append(np.max(np.linalg.norm(v - blake_velocity(points, 1.0, 1.0, 2.0), axis=-1)))
    assert 80 < errors[0] / errors[1] < 120


@pytest.mark.parametrize(("bz", "bx"), [(1.0, 1.0), (2.0, 1.0), (1.0, 0.1)], ids=["sphere", "2:1", "10:1"])
def test_far_field_is_force_dipole_plus_source_doublet(bz, bx):
    """v → P/(8πη r²)(3 cos²θ − 1) r̂ + κ/r³ (3 cos θ r̂ − e_z), corrections O((bz/r)²) relative."""
    eta = 1.7  # any viscosity: P/η is what the field knows
    B1, B2 = 0.6, 1.9
    rng = np.random.default_rng(11)
    directions = rng.normal(size=(50, 3))
    directions /= np.linalg.norm(directions, axis=-1, keepdims=True)
    P = force_dipole(bz, bx, B2, eta)
    kappa = source_doublet(bz, bx, B1)
    for r in (1e2 * bz, 1e4 * bz, 1e6 * bz):
        points = r * directions
        cos_t = directions[:, 2:3]
        dipole = P / (8 * math.pi * eta * r**2) * (3 * cos_t**2 - 1) * directions
        doublet = kappa / r**3 * (3 * cos_t * directions - np.array([0.0, 0.0, 1.0]))
        # each mode separately: its own leading term, corrections relative (bz/r)² (the dipole
        # field vanishes on the cone 3cos²θ = 1, so its corrections are measured against |P|/(8πηr²))
        v1 = flow_field(points, bz, bx, B1, 0.0)
        v2 = flow_field(points, bz, bx, 0.0, B2)
        bound = 3 * (bz / r) ** 2 + 1e-13
        assert np.max(np.linalg.norm(v1 - doublet, axis=-1) / np.linalg.norm(doublet, axis=-1)) <= bound
        dipole_scale = abs(P) / (8 * math.pi * eta * r**2)
        assert np.max(np.linalg.norm(v2 - dipole, axis=-1)) <= bound * dipole_scale
    # a wrong strength (1 % off) is caught at r = 1e6 bz
    assert np.max(np.linalg.norm(v2 - 1.01 * dipole, axis=-1)) > 1e-3 * dipole_scale
    assert np.max(np.linalg.norm(v1 - 1.01 * doublet, axis=-1) / np.linalg.norm(doublet, axis=-1)) > 1e-3


# ------------------------------------------------------------ numerics and conventions ---


@pytest.mark.parametrize(
    "pair",
    [
        (gegenbauer._s2_series, gegenbauer._s2_closed),
        (gegenbauer._s2p_series, gegenbauer._s2p_closed),
        (gegenbauer._s3_series, gegenbauer._s3_closed),
        (gegenbauer._s3p_series, gegenbauer._s3p_closed),
        (gegenbauer._r_series, gegenbauer._r_closed),
        (gegenbauer._q_series, gegenbauer._q_closed),
    ],
    ids=["S2", "S2'", "S3", "S3'", "R", "Q"],
)
def test_series_and_closed_forms_agree_at_the_crossover(pair):
    series, closed = pair
    for w in gegenbauer.W_CROSSOVER * (1 + np.linspace(-1e-3, 1e-3, 21)):
        assert abs(series(w) - closed(math.sqrt(w))) <= 1e-14 * series(w)


def test_reduced_functions_match_their_ufuncs():
    w = np.array([0.0, 1e-20, 1e-6, 0.3, 0.8, 0.81, 0.95, 0.998])
    together = np.array([gegenbauer.reduced_functions(x, math.sqrt(x)) for x in w])
    separate = np.stack(
        [
            gegenbauer.reduced_h2(w),
            gegenbauer.reduced_h2_slope(w),
            gegenbauer.reduced_h3(w),
            gegenbauer.reduced_h3_slope(w),
        ],
        axis=-1,
    )
    assert np.allclose(together, separate, rtol=2e-16, atol=0)
    assert np.allclose(together[0], [1 / 3, 1 / 15, 1 / 15, 1 / 35], rtol=1e-16, atol=0)


def test_inside_points_are_nan_and_boundary_points_are_not():
    bz, bx = 2.0, 1.0
    inside = np.array([[0.0, 0.0, 0.0], [0.5, 0.2, 1.0], [0.0, 0.0, 1.999], [0.999, 0.0, 0.0]])
    on_surface = surface_points(bz, bx, n=9)
    for frame in ("lab", "body"):
        assert np.all(np.isnan(flow_field(inside, bz, bx, 1.0, 1.0, frame=frame)))
        assert np.all(np.isnan(stream_function(inside, bz, bx, 1.0, 1.0, frame=frame)))
        assert np.all(np.isfinite(flow_field(on_surface, bz, bx, 1.0, 1.0, frame=frame)))


def test_on_the_axis_the_flow_is_axial():
    points = np.array([[0.0, 0.0, 2.0], [0.0, 0.0, -2.0], [0.0, 0.0, 7.5], [0.0, 0.0, -1e5]])
    v = flow_field(points, 2.0, 1.0, 1.0, 3.0)
    assert np.all(v[:, :2] == 0.0)
    assert np.allclose(v[:2, 2], swim_speed(2.0, 1.0, 1.0), rtol=1e-14)  # fluid moves with the poles
    # the axis is the limit of nearby off-axis points
    near = flow_field(points + np.array([1e-7, 0.0, 0.0]), 2.0, 1.0, 1.0, 3.0)
    assert np.allclose(near[:, 2], v[:, 2], rtol=1e-10, atol=0)


def test_frames_differ_by_the_swimming_velocity():
    points = np.array([[1.5, -0.3, 0.4], [0.0, 3.0, -4.0]])
    U0 = swim_speed(2.0, 1.0, 0.7)
    lab = flow_field(points, 2.0, 1.0, 0.7, -1.0, frame="lab")
    body = flow_field(points, 2.0, 1.0, 0.7, -1.0, frame="body")
    assert np.array_equal(body[:, :2], lab[:, :2])
    assert np.allclose(body[:, 2], lab[:, 2] - U0, rtol=0, atol=1e-16)
    far = flow_field([[0.0, 1e7, 0.0]], 2.0, 1.0, 0.7, 0.0, frame="body")
    assert np.allclose(far, [[0.0, 0.0, -U0]], rtol=0, atol=1e-20)


def test_mirror_symmetry_of_the_modes():
    """z → −z: the B1 mode is even (v_z even, v_ρ odd), the B2 mode odd."""
    p = np.array([[1.2, 0.3, 0.8]])
    q = p * np.array([1, 1, -1])
    v1p, v1q = flow_field(p, 2, 1, 1.0, 0.0), flow_field(q, 2, 1, 1.0, 0.0)
    v2p, v2q = flow_field(p, 2, 1, 0.0, 1.0), flow_field(q, 2, 1, 0.0, 1.0)
    assert np.allclose(v1q, v1p * np.array([-1, -1, 1]), rtol=1e-15, atol=0)
    assert np.allclose(v2q, v2p * np.array([1, 1, -1]), rtol=1e-15, atol=0)


def test_shapes_and_broadcasting():
    assert flow_field([3.0, 0.0, 0.0], 2, 1, 1, 1).shape == (3,)
    assert flow_field(np.zeros((4, 5, 3)) + [0, 0, 3.0], 2, 1, 1, 1).shape == (4, 5, 3)
    assert flow_field(np.empty((0, 3)), 2, 1, 1, 1).shape == (0, 3)
    assert stream_function(np.zeros((4, 5, 3)) + [0, 0, 3.0], 2, 1, 1, 1).shape == (4, 5)
    assert np.ndim(stream_function([3.0, 0.0, 0.0], 2, 1, 1, 1)) == 0
    assert surface_velocity(np.ones((2, 7, 3)), 2, 1, 1, 1).shape == (2, 7, 3)
    # linear in the modes
    p = np.array([[1.5, 0.5, 1.0]])
    assert np.allclose(
        flow_field(p, 2, 1, 0.3, 0.7), 0.3 * flow_field(p, 2, 1, 1, 0) + 0.7 * flow_field(p, 2, 1, 0, 1), rtol=1e-15
    )
