"""Swimming speed, far-field strengths, friction coefficients, SRD transport and bad input."""

import math

import mpmath as mp
import numpy as np
import pytest

from analysis.theory import (
    TheoryParameterError,
    flow_field,
    force_dipole,
    orientation_correlation,
    peclet_number,
    reynolds_number,
    rotational_friction,
    source_doublet,
    srd_self_diffusion,
    srd_viscosity,
    stream_function,
    surface_velocity,
    swim_speed,
    translational_friction,
)

ECCENTRICITIES = [1e-6, 1e-3, 0.1, 0.5, 0.9, 0.99, 0.999]


def semi_axes(e, bz=6.0):
    return bz, bz * math.sqrt((1 - e) * (1 + e))


def closed_forms(bz, bx, B1, B2, eta, dps=80):
    """The textbook closed forms (Eqs. 21–31, 56–58; Perrin) at high precision, for the exact float shape."""
    with mp.workdps(dps):
        bz, bx, B1, B2, eta = (mp.mpf(float(q)) for q in (bz, bx, B1, B2, eta))
        c = mp.sqrt(bz**2 - bx**2)
        e, tau0 = c / bz, bz / c
        k0 = mp.acoth(tau0)
        U0 = B1 * tau0 * (tau0 - (tau0**2 - 1) * k0)
        alpha2 = 2 * c**2 * (U0 * (tau0**2 + 1) - 2 * B1 * tau0**2) / ((tau0**2 + 1) * k0 - tau0)
        alpha6 = c**2 * B2 * tau0 * (mp.mpf(2) / 3 - tau0**2 + tau0 * (tau0**2 - 1) * k0) / (
            3 * tau0 + (1 - 3 * tau0**2) * k0
        )
        L = mp.log((1 + e) / (1 - e))
        xi_par = mp.mpf(4) / 3 * 8 * mp.pi * eta * bz**3 * e**3 * (1 - e**2) / (2 * e - (1 - e**2) * L)
        xi_perp = mp.mpf(4) / 3 * 8 * mp.pi * eta * bz**3 * e**3 * (2 - e**2) / (-2 * e + (1 + e**2) * L)
        xt_par = 6 * mp.pi * eta * bz * mp.mpf(8) / 3 * e**3 / (-2 * e + (1 + e**2) * L)
        xt_perp = 6 * mp.pi * eta * bz * mp.mpf(16) / 3 * e**3 / (2 * e + (3 * e**2 - 1) * L)
        return dict(U0=U0, P=-8 * mp.pi * eta * alpha6, kappa=-c * alpha2 / 6,
                    xi=(xi_par, xi_perp), xt=(xt_par, xt_perp))


def close(value, exact, rtol):
    return abs(float(value) - float(exact)) <= rtol * abs(float(exact))


# ------------------------------------------------------------ squirmer coefficients -------


@pytest.mark.parametrize("e", ECCENTRICITIES)
def test_coefficients_against_closed_forms(e):
    bz, bx = semi_axes(e)
    # the closed forms cancel like e⁻⁴: give mpmath the digits for that
    exact = closed_forms(bz, bx, 0.05, -0.2, 17.8, dps=40 + int(-4 * math.log10(e)))
    assert close(swim_speed(bz, bx, 0.05), exact["U0"], 1e-13)
    assert close(force_dipole(bz, bx, -0.2, 17.8), exact["P"], 1e-13)
    assert close(source_doublet(bz, bx, 0.05), exact["kappa"], 1e-13)
    for mine, ref in zip(rotational_friction(bz, bx, 17.8), exact["xi"]):
        assert close(mine, ref, 1e-13)
    for mine, ref in zip(translational_friction(bz, bx, 17.8), exact["xt"]):
        assert close(mine, ref, 1e-13)


def test_sphere_limits():
    R, eta = 3.0, 2.5
    for bx in (R, float(np.nextafter(R, 0.0))):
        assert close(swim_speed(R, bx, 0.3), 0.2, 1e-15)
        assert close(force_dipole(R, bx, 0.7, eta), -4 * math.pi * eta * 0.7 * R**2, 1e-15)
        assert close(source_doublet(R, bx, 0.3), 0.3 * R**3 / 3, 1e-15)
        for xi in rotational_friction(R, bx, eta):
            assert close(xi, 8 * math.pi * eta * R**3, 1e-15)
        for xi in translational_friction(R, bx, eta):
            assert close(xi, 6 * math.pi * eta * R, 1e-15)


def test_small_eccentricity_series():
    """Series of Eqs. 29, 56–57 (docs/theory.md): U0/B1 = Σ 2e^(2k−2)/(4k²−1), ξ∥ and ξ⊥ (independent of our sums)."""
    e = 0.3
    bz, bx = semi_axes(e, bz=1.0)
    series = sum(2 * e ** (2 * k - 2) / (4 * k * k - 1) for k in range(1, 80))
    assert close(swim_speed(bz, bx, 1.0), series, 1e-14)
    e = 1e-3
    bz, bx = semi_axes(e, bz=1.0)
    xi_par, xi_perp = rotational_friction(bz, bx, 1.0)
    assert close(xi_par, 8 * math.pi * (1 - e**2) / (1 + e**2 / 5 + 3 * e**4 / 35), 1e-14)
    assert close(xi_perp, 8 * math.pi * (1 - e**2 / 2) / (1 + 2 * e**2 / 5 + 9 * e**4 / 35), 1e-14)


def test_swim_speed_grows_from_two_thirds_to_one():
    e = np.linspace(0.0, 0.999999, 200)
    speed = swim_speed(np.ones_like(e), np.sqrt((1 - e) * (1 + e)), 1.0)
    assert speed.shape == e.shape
    assert np.all(np.diff(speed) > 0)
    assert speed[0] == pytest.approx(2 / 3, rel=1e-15)
    assert 0.99 < speed[-1] < 1.0


def test_scalar_functions_broadcast():
    bz = np.array([2.0, 4.0, 6.0])
    assert swim_speed(bz, 1.0, np.array([[0.1], [0.2]])).shape == (2, 3)
    assert np.shape(force_dipole(bz, 1.0, 0.1, 1.0)) == (3,)
    assert np.shape(rotational_friction(bz, 1.0, 1.0)[1]) == (3,)
    assert np.shape(orientation_correlation(np.linspace(0, 10, 7), 6.0, 3.0, 17.8)) == (7,)


def test_orientation_correlation():
    t = np.array([0.0, 10.0, 1e3, 1e4])
    xi_perp = rotational_friction(6.0, 3.0, 17.8)[1]
    corr = orientation_correlation(t, 6.0, 3.0, 17.8, kT=1.0)
    assert corr[0] == 1.0
    assert np.allclose(corr, np.exp(-2 * t / xi_perp), rtol=1e-15)
    assert np.allclose(orientation_correlation(t, 6.0, 3.0, 17.8, kT=2.0), corr**2, rtol=1e-14)
    assert np.array_equal(orientation_correlation(-t, 6.0, 3.0, 17.8), corr)  # even in t


# ------------------------------------------------------------ fluid and numbers -----------


def test_srd_viscosity_quoted_values():
    assert srd_viscosity(10, 130, 0.02) == pytest.approx(41.17, abs=0.005)
    assert srd_viscosity(5, 130, 0.1) == pytest.approx(3.96, abs=0.005)
    # kinetic part alone at the paper's parameters (0.097, docs/theory.md); it is ∝ h
    kinetic = srd_viscosity(10, 130, 0.02) - (1 - math.cos(math.radians(130))) * (9 + math.exp(-10)) / (18 * 0.02)
    assert kinetic == pytest.approx(0.097, abs=5e-4)


def test_srd_viscosity_units():
    """Same fluid in other units: cell 2, density/8, time step 2, mass 3, kT 3·(2/2)²."""
    eta = srd_viscosity(10, 130, 0.02)
    # lengths ×2, time ×2, mass ×3 ⇒ velocities ×1, energies ×3, viscosity ×3/(2·2)
    scaled = srd_viscosity(10 / 8, 130, 0.04, kT=3.0, mass=3.0, cell=2.0)
    assert scaled == pytest.approx(eta * 3 / 4, rel=1e-14)


def test_srd_self_diffusion():
    assert srd_self_diffusion(10, 130, 0.02) == pytest.approx(0.0103, abs=5e-5)
    # lengths ×2, time ×2: D = length²/time ×2
    assert srd_self_diffusion(10 / 8, 130, 0.04, kT=3.0, mass=3.0, cell=2.0) == pytest.approx(
        2 * srd_self_diffusion(10, 130, 0.02), rel=1e-14
    )


def test_peclet_and_reynolds_numbers_of_the_paper():
    """bz = 6, bx = 3, B1 = 0.05, η = 17.8: Pe = U0/(2 D_R⊥ σ) ≈ 60 (docs/theory.md), Re = ρ U0 bz/η."""
    U0 = swim_speed(6.0, 3.0, 0.05)
    xi_perp = rotational_friction(6.0, 3.0, 17.8)[1]
    pe = peclet_number(6.0, 3.0, 0.05, 17.8)
    assert pe == pytest.approx(U0 * xi_perp / (2 * 12.0), rel=1e-15)
    assert pe == pytest.approx(60, rel=0.05)
    re = reynolds_number(U0, 6.0, 17.8)
    assert re == pytest.approx(10 * U0 * 6 / 17.8, rel=1e-15)
    assert 0.1 < re < 0.2
    assert reynolds_number(-U0, 6.0, 17.8, density=5.0, mass=2.0) == pytest.approx(re, rel=1e-15)


# ------------------------------------------------------------ bad input --------------------

POINT = [[0.0, 0.0, 5.0]]
SHAPE_CALLS = {
    "swim_speed": lambda bz, bx: swim_speed(bz, bx, 1.0),
    "source_doublet": lambda bz, bx: source_doublet(bz, bx, 1.0),
    "force_dipole": lambda bz, bx: force_dipole(bz, bx, 1.0, 1.0),
    "flow_field": lambda bz, bx: flow_field(POINT, bz, bx, 1.0, 1.0),
    "stream_function": lambda bz, bx: stream_function(POINT, bz, bx, 1.0, 1.0),
    "surface_velocity": lambda bz, bx: surface_velocity(POINT, bz, bx, 1.0, 1.0),
    "rotational_friction": lambda bz, bx: rotational_friction(bz, bx, 1.0),
    "translational_friction": lambda bz, bx: translational_friction(bz, bx, 1.0),
    "orientation_correlation": lambda bz, bx: orientation_correlation(1.0, bz, bx, 1.0),
    "peclet_number": lambda bz, bx: peclet_number(bz, bx, 1.0, 1.0),
}


@pytest.mark.parametrize("call", SHAPE_CALLS.values(), ids=SHAPE_CALLS.keys())
@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan"), float("inf")])
def test_bad_semi_axes_raise_naming_the_parameter(call, bad):
    with pytest.raises(ValueError, match=r"\bbz\b"):
        call(bad, 1.0)
    with pytest.raises(ValueError, match=r"\bbx\b"):
        call(2.0, bad)


@pytest.mark.parametrize("call", SHAPE_CALLS.values(), ids=SHAPE_CALLS.keys())
def test_oblate_shape_raises(call):
    with pytest.raises(ValueError, match=r"bx must not exceed bz.*oblate"):
        call(1.0, 1.0 + 1e-15)


def test_other_bad_parameters_raise_naming_them():
    cases = [
        (lambda: flow_field(POINT, 2, 1, float("nan"), 1), "B1"),
        (lambda: flow_field(POINT, 2, 1, 1, float("inf")), "B2"),
        (lambda: flow_field(POINT, 2, 1, 1, 1, frame="rest"), "frame"),
        (lambda: flow_field([[1.0, 2.0]], 2, 1, 1, 1), "points"),
        (lambda: flow_field(POINT, [2, 3], 1, 1, 1), "bz"),
        (lambda: stream_function(POINT, 2, 1, 1, 1, frame=None), "frame"),
        (lambda: force_dipole(2, 1, 1, 0.0), "eta"),
        (lambda: rotational_friction(2, 1, -1.0), "eta"),
        (lambda: orientation_correlation(float("nan"), 2, 1, 1.0), "t"),
        (lambda: orientation_correlation(1.0, 2, 1, 1.0, kT=0.0), "kT"),
        (lambda: srd_viscosity(0, 130, 0.02), "density"),
        (lambda: srd_viscosity(10, float("nan"), 0.02), "angle"),
        (lambda: srd_viscosity(10, 130, -0.02), "dt"),
        (lambda: srd_self_diffusion(10, 130, 0.02, mass=0), "mass"),
        (lambda: srd_viscosity(10, 130, 0.02, cell=-1), "cell"),
        (lambda: reynolds_number(float("nan"), 6, 17.8), "U"),
        (lambda: reynolds_number(0.04, 6, 17.8, density=-1), "density"),
        (lambda: swim_speed(2, 1, "fast"), "B1"),
    ]
    for call, name in cases:
        with pytest.raises(TheoryParameterError, match=rf"\b{name}\b"):
            call()
    assert issubclass(TheoryParameterError, ValueError)
