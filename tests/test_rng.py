"""Philox4x32-10 and the samplers built on it."""

import numpy as np
import pytest
from numba import njit
from scipy import stats

from engine import rng
from engine.intrinsics import log_approx

# Known-answer vectors of Random123 (Salmon et al., SC'11, kat_vectors)
KAT = [
    ((0, 0, 0, 0), (0, 0), (0x6627E8D5, 0xE169C58D, 0xBC57AC4C, 0x9B00DBD8)),
    ((0xFFFFFFFF,) * 4, (0xFFFFFFFF,) * 2, (0x408F276D, 0x41C83B0E, 0xA20BC7C6, 0x6D5451FD)),
    ((0x243F6A88, 0x85A308D3, 0x13198A2E, 0x03707344), (0xA4093822, 0x299F31D0),
     (0xD16CFE09, 0x94FDCCEB, 0x5001E420, 0x24126EA1)),
]


@pytest.mark.parametrize("counter, key, expected", KAT)
def test_philox_known_answers(counter, key, expected):
    out = rng.philox_block(*counter, *key)
    assert tuple(int(w) for w in out) == expected


@njit(cache=True)
def _draw(kind, n, shape):
    out = np.empty(n)
    for i in range(n):
        if kind == 0:
            out[i], _ = rng.uniform2(7, 9, 3, i, 0)
        elif kind == 1:
            out[i], _ = rng.normal2(7, 9, 3, i, 0)
        elif kind == 2:
            out[i] = rng.gamma(shape, 7, 9, 3, i, 0)
        else:
            k, _ = rng.poisson(shape, 7, 9, 3, i, 0)
            out[i] = k
    return out


N = 200_000


def test_uniform_is_uniform():
    u = _draw(0, N, 0.0)
    assert u.min() >= 0.0 and u.max() < 1.0
    assert stats.kstest(u, "uniform").pvalue > 1e-3


def test_normal_is_standard_normal():
    assert stats.kstest(_draw(1, N, 0.0), "norm").pvalue > 1e-3


@pytest.mark.parametrize("shape", [0.5, 1.5, 13.5])
def test_gamma_matches_its_distribution(shape):
    g = _draw(2, N, shape)
    assert stats.kstest(g, "gamma", args=(shape,)).pvalue > 1e-3


@pytest.mark.parametrize("mean", [0.3, 5.0, 10.0, rng.POISSON_MEAN_MAX])
def test_poisson_mean_and_variance(mean):
    """Up to POISSON_MEAN_MAX: there exp(-mean) < 1e-300, and a walk that stopped at the first
    term below 1e-300 (not only past the mode) returned 1 for every draw."""
    k = _draw(3, N, mean)
    # standard errors: sqrt(mean/N) for the mean, ~ mean*sqrt(2/N) for the variance
    assert abs(k.mean() - mean) < 5 * np.sqrt(mean / N)
    assert abs(k.var() - mean) < 5 * mean * np.sqrt(2.0 / N) + 5 * np.sqrt(mean / N)


@njit(cache=True)
def _unit_vectors(n):
    out = np.empty((n, 3))
    for i in range(n):
        out[i, 0], out[i, 1], out[i, 2] = rng.unit_vector(1, rng.ROTATION_AXIS, 0, i, 0)
    return out


def test_unit_vectors_are_isotropic():
    e = _unit_vectors(N)
    assert np.allclose(np.linalg.norm(e, axis=1), 1.0, atol=1e-14)
    # <e e^T> = 1/3 for an isotropic distribution, std of each entry ~ 0.3/sqrt(N)
    assert np.allclose(e.T @ e / N, np.eye(3) / 3.0, atol=5 * 0.3 / np.sqrt(N))


def test_streams_of_different_purposes_differ():
    a = rng.philox_block(1, 2, 0, 0, 5, rng.THERMOSTAT)
    b = rng.philox_block(1, 2, 0, 0, 5, rng.ROTATION_AXIS)
    assert not np.array_equal(a, b)


@njit(cache=True)
def _axes_both_ways(n):
    exact = np.empty((n, 3))
    fast = np.empty((n, 3))
    accepted = np.empty(n, dtype=np.bool_)
    for i in range(n):
        exact[i, 0], exact[i, 1], exact[i, 2] = rng.unit_vector(1, rng.ROTATION_AXIS, 7, i, 0)
        fast[i, 0], fast[i, 1], fast[i, 2], accepted[i] = rng.unit_vector_two_blocks(1, rng.ROTATION_AXIS, 7, i)
    return exact, fast, accepted


def test_vectorised_axis_is_the_exact_axis_whenever_it_accepts():
    exact, fast, accepted = _axes_both_ways(N)
    assert np.array_equal(exact[accepted], fast[accepted])
    # four Marsaglia tries fail together with probability (1 - pi/4)^4 = 0.21 %
    p = (1.0 - np.pi / 4.0) ** 4
    assert abs((~accepted).mean() - p) < 5 * np.sqrt(p / N)


@njit(cache=True)
def _gammas_both_ways(shape, n):
    exact = np.empty(n)
    fast = np.empty(n)
    accepted = np.empty(n, dtype=np.bool_)
    for i in range(n):
        exact[i] = rng.gamma(shape, 3, rng.THERMOSTAT, 11, i, 0)
        w0, _, w2, _ = rng.words4(3, rng.THERMOSTAT, 11, i, 0)
        fast[i], accepted[i] = rng.gamma_first_try(shape, w0, w2)
    return exact, fast, accepted


@pytest.mark.parametrize("shape", [1.5, 4.5, 13.5, 40.0])
def test_vectorised_gamma_is_the_exact_gamma_whenever_it_accepts(shape):
    exact, fast, accepted = _gammas_both_ways(shape, N)
    np.testing.assert_allclose(fast[accepted], exact[accepted], rtol=1e-14, atol=0)
    # the first try fails when the ziggurat leaves its rectangle (1.2 %) or Marsaglia-Tsang
    # rejects (a few % at small shapes): the scalar sampler takes over that rarely
    assert 0.005 < (~accepted).mean() < 0.06


@njit(cache=True)
def _logs(x):
    out = np.empty_like(x)
    for i in range(x.shape[0]):
        out[i] = log_approx(x[i])
    return out


def test_log_approx_meets_its_error_bound():
    r = np.random.default_rng(5)
    x = np.concatenate([r.random(200_000), 10.0 * r.random(200_000), 2.0 ** -np.arange(1.0, 1000.0, 0.37),
                        [1.0, 2.0, 0.5, np.sqrt(2.0), 1.0 - 2.0 ** -53, 1.0 + 2.0 ** -52]])
    exact = np.log(x)
    assert np.all(np.abs(_logs(x) - exact) <= 1e-14 * np.abs(exact) + 1e-16)

