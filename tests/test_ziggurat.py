"""The ziggurat normal sampler (engine.rng.normal_from_word) against the normal distribution.

Its layout is easy to get subtly wrong (a layer table off by one, the tail restarted instead
of sampled, shared bits between layer and value), and each mistake shows in one of these:
the layer tables' own definition, a chi-square test over bins whose edges are the layer
boundaries (where an error in a table would pile up), the tail probabilities beyond the
ziggurat's R, and the moments.
"""

import math

import numpy as np
import pytest
from numba import njit
from scipy import stats

from engine import rng

N_BLOCKS = 1_000_000  # 4 normals per block: 4e6 draws


@njit(cache=True)
def _normals(n_blocks, seed):
    out = np.empty(4 * n_blocks)
    for k in range(n_blocks):
        r0, r1, r2, r3 = rng.words4(seed, rng.WALL_GHOSTS, 11, k, 0)
        out[4 * k] = rng.normal_from_word(r0, seed, rng.WALL_GHOSTS, 11, k, 0, 0)
        out[4 * k + 1] = rng.normal_from_word(r1, seed, rng.WALL_GHOSTS, 11, k, 0, 1)
        out[4 * k + 2] = rng.normal_from_word(r2, seed, rng.WALL_GHOSTS, 11, k, 0, 2)
        out[4 * k + 3] = rng.normal_from_word(r3, seed, rng.WALL_GHOSTS, 11, k, 0, 3)
    return out


@pytest.fixture(scope="module")
def normals():
    return _normals(N_BLOCKS, 2024)


def test_layers_have_equal_area_and_close_at_zero():
    x, f = rng.ZIG_X, rng.ZIG_F
    v = rng._ZIG_V
    # layer i >= 1: rectangle X[i] x (F[i+1] - F[i]); the base layer: R f(R) + the tail
    areas = x[1:-1] * (f[2:] - f[1:-1])
    assert np.allclose(areas[:-1], v, rtol=1e-9)
    tail = math.sqrt(math.pi / 2) * math.erfc(rng._ZIG_R / math.sqrt(2))
    assert rng._ZIG_R * f[1] + tail == pytest.approx(v, rel=1e-6)
    # the top layer ends at x = 0, height 1, with the same area
    assert x[-2] * (1.0 - f[-2]) == pytest.approx(v, rel=1e-6)
    assert np.all(np.diff(x[1:]) < 0)


def test_chi_square_over_the_layer_boundaries(normals):
    inner = np.sort(np.concatenate([-rng.ZIG_X[1:-1], rng.ZIG_X[1:-1]]))
    edges = np.concatenate([[-np.inf], inner, [np.inf]])
    counts, _ = np.histogram(normals, edges)
    expected = np.diff(stats.norm.cdf(edges)) * normals.size
    assert stats.chisquare(counts, expected * counts.sum() / expected.sum()).pvalue > 1e-3


def test_kolmogorov_smirnov(normals):
    assert stats.kstest(normals, "norm").pvalue > 1e-3


@pytest.mark.parametrize("c", [2.0, 3.0, rng._ZIG_R, 4.0])
def test_tail_probabilities(normals, c):
    """Beyond R every draw comes from the tail branch: its rate must be the normal's."""
    expected = 2 * stats.norm.sf(c)
    observed = np.mean(np.abs(normals) > c)
    assert abs(observed - expected) < 4 * np.sqrt(expected / normals.size)


def test_moments(normals):
    n = normals.size
    assert abs(normals.mean()) < 4 / np.sqrt(n)
    assert abs(normals.var() - 1.0) < 4 * np.sqrt(2.0 / n)
    assert abs(stats.kurtosis(normals)) < 4 * np.sqrt(24.0 / n)


def test_same_word_same_number():
    """A pure function of the word and the key: what makes runs thread-count independent."""
    a = _normals(1000, 5)
    b = _normals(1000, 5)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, _normals(1000, 6))
