"""Block statistics of correlated time series.

Successive samples of a run are correlated (a body's velocity relaxes in M/ξ, a flow profile
in ρ Ly²/η), so an error bar comes from block averaging: the series is cut into `n_blocks`
contiguous blocks, each much longer than the correlation time, and the spread of the block
means gives the standard error of the mean (Flyvbjerg & Petersen 1989).

>>> import numpy as np
>>> block_means(np.arange(10.0), 3)              # 9 samples in 3 blocks, the last one left out
array([1., 4., 7.])
>>> block_means(np.arange(10.0), 3, drop="head")  # the first one left out (the start-up)
array([2., 5., 8.])
>>> mean, error = block_mean(np.arange(10.0), 3)  # the mean of all ten, the error of the blocks'
>>> float(mean), round(float(error), 4)
(4.5, 1.7321)
"""

import math

import numpy as np


class BlockInputError(ValueError):
    """Samples that cannot be cut into the blocks asked for; the message names the numbers."""


def block_means(samples, n_blocks, drop="tail"):
    """Means of `n_blocks` equal contiguous blocks along axis 0 (further axes kept). The
    samples that fill no whole block are left out at the end (`drop="tail"`) or at the start
    (`drop="head"`: the earliest, nearest the start-up)."""
    samples = np.asarray(samples, dtype=np.float64)
    n_blocks = int(n_blocks)
    if n_blocks < 1 or samples.shape[0] < n_blocks:
        raise BlockInputError(f"{samples.shape[0]} samples cannot fill n_blocks = {n_blocks} blocks")
    if drop not in ("tail", "head"):
        raise BlockInputError(f"drop = {drop!r}: must be 'tail' or 'head'")
    length = samples.shape[0] // n_blocks
    kept = samples[: length * n_blocks] if drop == "tail" else samples[samples.shape[0] - length * n_blocks:]
    return kept.reshape((n_blocks, length) + samples.shape[1:]).mean(axis=1)


def block_mean(samples, n_blocks=20):
    """Mean of `samples` along axis 0 and its standard error from `n_blocks` block means
    (further axes kept: one mean and error per component). The tail that fills no whole block
    is left out of the error, not of the mean."""
    samples = np.asarray(samples, dtype=np.float64)
    if int(n_blocks) < 2:
        raise BlockInputError(f"n_blocks must be at least 2, got {n_blocks}")
    blocks = block_means(samples, n_blocks)
    return samples.mean(axis=0), blocks.std(axis=0, ddof=1) / math.sqrt(int(n_blocks))
