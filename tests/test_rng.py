"""Philox4x32-10 and the samplers built on it."""

import numpy as np
import pytest
from numba import njit
from scipy import stats

from engine import rng

# Known-answer vectors of Random123 (listed in shared/NOTES.md)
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


@pytest.mark.parametrize("mean", [0.3, 5.0, 10.0])
def test_poisson_mean_and_variance(mean):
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
