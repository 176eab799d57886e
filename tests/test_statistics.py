"""Block statistics (analysis.statistics) on series whose error is known."""

import math

import numpy as np
import pytest

from analysis.statistics import BlockInputError, block_mean, block_means


def _ar1(rng, n, components, correlation):
    """Unit-variance AR(1) series (n, components) with lag-1 correlation `correlation`."""
    from scipy.signal import lfilter

    noise = rng.standard_normal((n, components)) * math.sqrt(1 - correlation**2)
    noise[0] /= math.sqrt(1 - correlation**2)  # start in the stationary state
    return lfilter([1.0], [1.0, -correlation], noise, axis=0)


def test_block_error_matches_the_known_error_of_a_correlated_series():
    # AR(1) with lag-1 correlation r: variance of the mean = (1 + r)/(1 − r) / n
    rng = np.random.default_rng(7)
    r, n = 0.9, 200_000
    x = _ar1(rng, n, 4, r)
    _, error = block_mean(x, n_blocks=40)
    exact = math.sqrt((1 + r) / (1 - r) / n)
    naive = 1 / math.sqrt(n)
    # 40 blocks: the error estimate itself scatters by 1/sqrt(2*39) ≈ 11 %
    assert np.all(np.abs(error / exact - 1) < 0.35)
    assert np.all(error > 3 * naive)  # the naive error would be far too small


def test_the_samples_left_over_are_dropped_at_the_end_asked_for_and_components_are_kept():
    x = np.stack([np.arange(11.0), -np.arange(11.0)], axis=1)  # 11 samples, 2 components, 3 blocks
    np.testing.assert_array_equal(block_means(x, 3), [[1, -1], [4, -4], [7, -7]])
    np.testing.assert_array_equal(block_means(x, 3, drop="head"), [[3, -3], [6, -6], [9, -9]])


def test_block_mean_rejects_too_few_samples():
    with pytest.raises(BlockInputError, match="n_blocks"):
        block_mean(np.ones(10), n_blocks=1)
    with pytest.raises(BlockInputError, match="5 samples"):
        block_mean(np.ones(5), n_blocks=20)
    with pytest.raises(BlockInputError, match="drop = 'middle'"):
        block_means(np.ones(5), 2, drop="middle")
