"""Pair observables: cos θ, the surface distance of two spheroids, the swimming speed."""

import numpy as np
import pytest
import xarray as xr
from scipy.optimize import brentq
from scipy.spatial import cKDTree

from analysis.observables import (
    ObservableInputError,
    cos_theta,
    spheroid_surface_distance,
    surface_distance,
    swimming_speed,
)
from engine.steric import contact_function

Z = np.array([0.0, 0.0, 1.0])
X = np.array([1.0, 0.0, 0.0])


def unit(v):
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def surface_points(C, e, bz, bx, u, v):
    """Points of the spheroid surface at polar angle u (from e) and azimuth v."""
    b1 = unit(np.cross(e, [0.3, 0.5, 0.7]))
    b2 = np.cross(e, b1)
    return (C + (bx * np.sin(u) * np.cos(v))[..., None] * b1 + (bx * np.sin(u) * np.sin(v))[..., None] * b2
            + (bz * np.cos(u))[..., None] * e)


def brute_force_distance(C1, e1, bz1, bx1, C2, e2, bz2, bx2, n=120, n_patch=31, refinements=11):
    """Min distance between densely sampled surface points: an n × n (u, v) grid on each whole
    surface, then n_patch × n_patch grids on patches around the best pair, shrinking 3-fold per
    level. Every sample lies on a surface, so this is an upper bound of the true distance,
    close to it within the final sampling resolution."""
    bodies = [(C1, unit(e1), bz1, bx1), (C2, unit(e2), bz2, bx2)]
    centres = [(np.pi / 2, np.pi), (np.pi / 2, np.pi)]
    half_u, half_v = np.pi / 2, np.pi
    best = np.inf
    for level in range(refinements + 1):
        m = n if level == 0 else n_patch
        samples = []
        for (uc, vc), body in zip(centres, bodies):
            u, v = np.meshgrid(np.linspace(uc - half_u, uc + half_u, m), np.linspace(vc - half_v, vc + half_v, m),
                               indexing="ij")
            u, v = u.ravel(), v.ravel()
            samples.append((u, v, surface_points(*body, u, v)))
        if level == 0:
            dist, j = cKDTree(samples[1][2]).query(samples[0][2])
        else:  # on a tiny patch a k-d tree degenerates: all pairs, about the patch centre
            a = samples[0][2] - samples[0][2].mean(axis=0)  # |a| small: |a − b|² loses only ε |b|²
            b = samples[1][2] - samples[0][2].mean(axis=0)
            pair_sq = (a * a).sum(1)[:, None] + (b * b).sum(1)[None, :] - 2.0 * a @ b.T
            j = np.argmin(pair_sq, axis=1)
            dist = np.linalg.norm(a - b[j], axis=1)
        i = int(np.argmin(dist))
        best = min(best, dist[i])
        centres = [(samples[0][0][i], samples[0][1][i]), (samples[1][0][j[i]], samples[1][1][j[i]])]
        half_u, half_v = 4 * (2 * half_u / (m - 1)), 4 * (2 * half_v / (m - 1))
    return best


# --- the surface distance of two spheroids --------------------------------------------------


@pytest.mark.parametrize("d", [5.0, 6.0, 6.5, 9.0])
def test_parallel_side_by_side_distance_is_d_minus_2bx(d):
    """Also when overlapping (d < 2bx): the shortest separating translation is sideways."""
    got = spheroid_surface_distance([0, 0, 0], Z, 6.0, 3.0, [0, d, 0], Z, 6.0, 3.0)
    assert got == pytest.approx(d - 6.0, abs=1e-13)


@pytest.mark.parametrize("d", [12.0, 12.3, 20.0])
def test_tip_to_tip_distance_is_d_minus_2bz(d):
    got = spheroid_surface_distance([1, 2, 3], -Z, 6.0, 3.0, np.add([1, 2, 3], [0, 0, d]), Z, 6.0, 3.0)
    assert got == pytest.approx(d - 12.0, abs=1e-13)


@pytest.mark.parametrize("d", [3.0, 5.0, 5.01, 8.0])
def test_spheres_distance_is_d_minus_radii(d):
    direction = unit([0.2, -0.7, 0.4])
    got = spheroid_surface_distance([0, 0, 0], X, 2.0, 2.0, d * direction, Z, 3.0, 3.0)
    assert got == pytest.approx(d - 5.0, abs=1e-13)


CROSSED_CASES = [  # (seed, bz2, bx2, target distance): random orientations and directions
    (1, 6.0, 3.0, 0.02),
    (2, 9.0, 3.0, 0.3),
    (3, 4.0, 2.0, 1.5),
    (4, 6.0, 1.5, 0.005),
]


def random_pair_at(seed, bz2, bx2, target):
    """Body 1 (bz = 6, bx = 3) at the origin, body 2 along a random direction at the given distance."""
    rng = np.random.default_rng(seed)
    e1, e2, n = (unit(rng.normal(size=3)) for _ in range(3))

    def excess(t):  # d grows monotonically with t along n; at t = 0 the bodies overlap
        return spheroid_surface_distance(np.zeros(3), e1, 6.0, 3.0, t * n, e2, bz2, bx2) - target

    t = brentq(excess, 0.0, 30.0, xtol=1e-15, rtol=1e-15)
    return e1, e2, t * n


@pytest.mark.parametrize("seed, bz2, bx2, target", CROSSED_CASES)
def test_crossed_configurations_against_dense_surface_sampling(seed, bz2, bx2, target):
    e1, e2, C2 = random_pair_at(seed, bz2, bx2, target)
    exact = spheroid_surface_distance(np.zeros(3), e1, 6.0, 3.0, C2, e2, bz2, bx2)
    sampled = brute_force_distance(np.zeros(3), e1, 6.0, 3.0, C2, e2, bz2, bx2)
    assert exact == pytest.approx(target, abs=1e-9)
    # the samples are surface points: never below the true distance, and close above it
    assert -1e-12 <= sampled - exact <= 1e-9


def test_nearly_parallel_offset_needles_where_the_centre_line_is_a_bad_start():
    """Along R̂ the bodies overlap in projection (f(R̂) < 0) although they are apart."""
    e = unit([0, 0.02, 1])
    C2 = np.array([3.2, 0.0, 9.0])
    exact = spheroid_surface_distance(np.zeros(3), Z, 8.0, 1.5, C2, e, 8.0, 1.5)
    sampled = brute_force_distance(np.zeros(3), Z, 8.0, 1.5, C2, e, 8.0, 1.5)
    assert exact > 0 and -1e-12 <= sampled - exact <= 1e-9


def test_distance_is_symmetric_in_the_bodies():
    rng = np.random.default_rng(5)
    C1, C2 = rng.normal(size=(50, 3)) * 4, rng.normal(size=(50, 3)) * 4 + [9, 0, 0]
    e1, e2 = rng.normal(size=(50, 3)), rng.normal(size=(50, 3))
    bz1, bx1, bz2, bx2 = rng.uniform([4, 1, 4, 1], [9, 4, 9, 4], size=(50, 4)).T
    d12 = spheroid_surface_distance(C1, e1, bz1, bx1, C2, e2, bz2, bx2)
    d21 = spheroid_surface_distance(C2, e2, bz2, bx2, C1, e1, bz1, bx1)
    np.testing.assert_allclose(d12, d21, rtol=0, atol=1e-12)
    assert (d12 < 0).any() and (d12 > 0).any()  # the sample covers both signs


def test_sign_agrees_with_the_contact_function_and_overlap_depth_is_the_shortest_separation():
    rng = np.random.default_rng(6)
    for _ in range(20):
        e1, e2 = unit(rng.normal(size=3)), unit(rng.normal(size=3))
        C2 = rng.normal(size=3) * 5
        d, n, x1, x2 = spheroid_surface_distance(np.zeros(3), e1, 6.0, 3.0, C2, e2, 5.0, 2.5, return_points=True)
        F = contact_function(np.zeros(3), e1, 6.0, 3.0, C2, e2, 5.0, 2.5)
        assert (d > 0) == (F > 1)
        if d < 0:
            # pushed apart by |d| along n the bodies just touch ...
            F_moved = contact_function(np.zeros(3), e1, 6.0, 3.0, C2 - d * n, e2, 5.0, 2.5)
            assert F_moved == pytest.approx(1.0, abs=1e-9)
            # ... and a slightly shorter push in any other direction leaves them overlapping
            for m in rng.normal(size=(100, 3)):
                moved = C2 + 0.999 * abs(d) * unit(m)
                assert contact_function(np.zeros(3), e1, 6.0, 3.0, moved, e2, 5.0, 2.5) < 1.0
        else:
            assert np.linalg.norm(x2 - x1) == pytest.approx(d, rel=1e-10)


def test_minimum_image_across_a_periodic_boundary():
    box, periodic = np.array([40.0, 20.0, 30.0]), np.array([True, False, True])
    C1, C2 = np.array([1.0, 10.0, 15.0]), np.array([38.0, 10.0, 15.0])  # 3 apart through x = 0
    d = spheroid_surface_distance(C1, Z, 6.0, 1.0, C2, Z, 6.0, 1.0, box=box, periodic=periodic)
    assert d == pytest.approx(1.0, abs=1e-13)
    C2y = np.array([1.0, 17.5, 15.0])  # y is not periodic: 7.5 apart, not 12.5
    d = spheroid_surface_distance(C1, Z, 6.0, 1.0, C2y, Z, 6.0, 1.0, box=box, periodic=periodic)
    assert d == pytest.approx(5.5, abs=1e-13)
    with pytest.raises(ObservableInputError, match="box and periodic"):
        spheroid_surface_distance(C1, Z, 6.0, 1.0, C2, Z, 6.0, 1.0, box=box)


def test_bad_geometry_raises():
    with pytest.raises(ObservableInputError, match="bx2"):
        spheroid_surface_distance(np.zeros(3), Z, 6.0, 3.0, [9, 0, 0], Z, 6.0, -3.0)
    with pytest.raises(ObservableInputError, match="e1"):
        spheroid_surface_distance(np.zeros(3), [0, 0, 0], 6.0, 3.0, [9, 0, 0], Z, 6.0, 3.0)


# --- observables of a run Dataset -----------------------------------------------------------


def make_run(C, e, U, walls="slit", box=(90.0, 7.0, 90.0), bz=(6.0, 6.0), bx=(3.0, 3.0)):
    C, e, U = (np.asarray(v, float) for v in (C, e, U))
    n_time, n_body = C.shape[:2]
    q = np.zeros((n_time, n_body, 4))
    q[..., 0] = 1.0
    dims = ("time", "body", "component")
    return xr.Dataset(
        {"position": (dims, C), "orientation": (dims, e), "velocity": (dims, U),
         "angular_velocity": (dims, np.zeros_like(C)),
         "quaternion": (("time", "body", "quaternion_component"), q),
         "bz": ("body", np.array(bz, dtype=float)), "bx": ("body", np.array(bx, dtype=float))},
        coords={"time": np.arange(n_time) * 0.5, "component": ["x", "y", "z"]},
        attrs={"box": np.array(box), "walls": walls},
    )


def test_pair_observables_of_a_run():
    n_time = 5
    angles = np.linspace(0, np.pi / 2, n_time)
    gaps = np.array([0.1, 0.5, 1.0, 2.0, 4.0])
    C = np.zeros((n_time, 2, 3))
    C[:, 0] = [45.0, 3.5, 45.0]
    C[:, 1] = [45.0, 3.5, 57.0]
    C[:, 1, 2] += gaps  # tip to tip along z: the surface distance is exactly the gap
    e = np.zeros((n_time, 2, 3))
    e[..., 2] = 2.0  # unnormalised axes are renormalised
    U = np.zeros((n_time, 2, 3))
    U[:, 0] = [0.0, 0.0, 0.04]
    U[:, 1] = [0.03, 0.0, 0.0]
    ds = make_run(C, e, U)
    distance, cos = surface_distance(ds), cos_theta(ds)
    assert distance.dims == ("time",) and cos.dims == ("time",)
    np.testing.assert_allclose(distance.values, gaps, atol=1e-13)
    np.testing.assert_allclose(cos.values, 1.0)
    np.testing.assert_allclose(distance["time"].values, ds["time"].values)

    # body 1 turns in the x-z plane, well away from body 0
    e[:, 1] = 2.0 * np.stack([np.sin(angles), np.zeros(n_time), np.cos(angles)], -1)
    C[:, 1, 0] += 20.0
    ds = make_run(C, e, U)
    np.testing.assert_allclose(cos_theta(ds).values, np.cos(angles), atol=1e-15)
    speed = swimming_speed(ds)
    assert speed.dims == ("time", "body")
    np.testing.assert_allclose(speed.isel(body=0).values, 0.04)
    np.testing.assert_allclose(speed.isel(body=1).values, 0.03 * np.sin(angles), atol=1e-15)
    # explicit semi-axes override the attributes
    d_small = surface_distance(ds, bz=[5.0, 5.0], bx=[3.0, 3.0])
    assert np.all(d_small.values > surface_distance(ds).values)


def test_run_minimum_image_follows_the_walls_attribute():
    C = np.array([[[1.0, 3.5, 10.0], [88.0, 3.5, 10.0]]])  # 3 apart through x = 0
    e = np.array([[Z, Z]])
    ds = make_run(C, e, np.zeros_like(C), bx=(1.0, 1.0))
    assert surface_distance(ds).values[0] == pytest.approx(1.0, abs=1e-13)
    C = np.array([[[1.0, 1.0, 10.0], [1.0, 26.0, 10.0]]])  # 25 apart in y, 5 through y = 0 if periodic
    ds_slit = make_run(C, e, np.zeros_like(C), walls="slit", box=(90.0, 30.0, 90.0), bx=(1.0, 1.0))
    ds_open = make_run(C, e, np.zeros_like(C), walls="none", box=(90.0, 30.0, 90.0), bx=(1.0, 1.0))
    assert surface_distance(ds_slit).values[0] == pytest.approx(23.0, abs=1e-13)
    assert surface_distance(ds_open).values[0] == pytest.approx(3.0, abs=1e-13)


def test_run_input_errors_name_the_problem():
    C = np.zeros((2, 1, 3))
    ds = make_run(C, np.ones_like(C), np.zeros_like(C), bz=(6.0,), bx=(3.0,))
    with pytest.raises(ObservableInputError, match="2 bodies"):
        cos_theta(ds)
    C = np.array([[[0.0, 3.5, 0.0], [0.0, 3.5, 20.0]]])
    ds = make_run(C, np.array([[Z, Z]]), np.zeros_like(C), walls="periodic")
    with pytest.raises(ObservableInputError, match="walls"):
        surface_distance(ds)
    ds = make_run(C, np.array([[Z, Z]]), np.zeros_like(C))
    ds = ds.drop_vars("bx")
    with pytest.raises(ObservableInputError, match="'bx'"):
        surface_distance(ds)
