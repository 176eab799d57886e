"""Reduced Gegenbauer functions of the second kind, evaluated without cancellation.

The flow field of the spheroidal squirmer is built from the Gegenbauer functions
(Appendix B of the paper, Eqs. B5–B6), with coth⁻¹x = ½ ln((x+1)/(x−1)),

    H2(τ) = (1 − τ²) coth⁻¹(τ)/2 + τ/2,
    H3(τ) = (1 − τ²) τ coth⁻¹(τ)/2 + (3τ² − 2)/6.

Both decay at large τ although their terms grow like τ and τ²: the closed forms lose
about 2·log10 τ and 4·log10 τ digits. Every τ of the problem is ≥ τ0 = 1/e, so a nearly
spherical body (e → 0) and the far field (τ → ∞) are both "large τ". We therefore work
with the variable w = 1/τ² ∈ [0, 1) (y = √w = 1/τ) and the reduced functions

    S2(w)  = τ H2(τ)   = Σ_k w^k / ((2k+1)(2k+3))        = 1/3 + w/15 + w²/35 + …
    S2'(w) = dS2/dw    = Σ_k (k+1) w^k / ((2k+3)(2k+5))  = 1/15 + 2w/35 + …
    S3(w)  = τ² H3(τ)  = Σ_k w^k / ((2k+3)(2k+5))        = 1/15 + w/35 + …
    S3'(w) = dS3/dw    = Σ_k (k+1) w^k / ((2k+5)(2k+7))  = 1/35 + 2w/63 + …

and, for the friction coefficients of a spheroid (Eqs. 56–58, y = e),

    R(w) = ((1 + y²) atanh y − y)/y³  = Σ_{k≥1} 4k w^(k−1)/(4k² − 1)     = 4/3 + 8w/15 + …
    Q(w) = ((3y² − 1) atanh y + y)/y³ = Σ_{k≥1} 4(k+1) w^(k−1)/(4k² − 1) = 8/3 + 4w/5 + …

All are finite, smooth and positive on [0, 1). Below the crossover W_CROSSOVER the power
series (positive terms, summed until the next term is below 1e-18 of the sum) is used;
above it the closed form in y, whose relative rounding error there is below 5e-15 for
all six functions (S3' is the worst: its closed form cancels like y⁻⁶).
"""

import math

import numpy as np
from numba import njit, vectorize

# y = 0.9: the closed forms are accurate to < 5e-15 from here on, and the series still
# converges (≈ 190 terms at the crossover, a handful in the far field).
W_CROSSOVER = 0.81
_SERIES_TERMS = 256
_SERIES_RTOL = 1e-18

_k = np.arange(_SERIES_TERMS, dtype=np.float64)
_K = _k + 1.0  # the k ≥ 1 index of the friction sums
_COEF_S2 = 1.0 / ((2 * _k + 1) * (2 * _k + 3))
_COEF_S2P = (_k + 1) / ((2 * _k + 3) * (2 * _k + 5))
_COEF_S3 = 1.0 / ((2 * _k + 3) * (2 * _k + 5))
_COEF_S3P = (_k + 1) / ((2 * _k + 5) * (2 * _k + 7))
_COEF_R = 4 * _K / (4 * _K * _K - 1)
_COEF_Q = 4 * (_K + 1) / (4 * _K * _K - 1)


@njit(cache=True)
def _power_series(coef, w):
    """Σ coef[k] w^k for positive coefficients and 0 ≤ w < 1, truncated adaptively."""
    total = 0.0
    power = 1.0
    for k in range(coef.size):
        term = coef[k] * power
        total += term
        if term <= _SERIES_RTOL * total:
            break
        power *= w
    return total


# Closed forms in y = 1/τ; (1 − y)(1 + y) keeps 1 − y² accurate for y near 1.
@njit(cache=True)
def _s2_closed(y):
    return (y - (1.0 - y) * (1.0 + y) * math.atanh(y)) / (2.0 * y**3)


@njit(cache=True)
def _s2p_closed(y):
    return ((3.0 - y * y) * math.atanh(y) - 3.0 * y) / (4.0 * y**5)


@njit(cache=True)
def _s3_closed(y):
    return (y * (3.0 - 2.0 * y * y) - 3.0 * (1.0 - y) * (1.0 + y) * math.atanh(y)) / (6.0 * y**5)


@njit(cache=True)
def _s3p_closed(y):
    return ((15.0 - 9.0 * y * y) * math.atanh(y) + 4.0 * y**3 - 15.0 * y) / (12.0 * y**7)


@njit(cache=True)
def _r_closed(y):
    return ((1.0 + y * y) * math.atanh(y) - y) / y**3


@njit(cache=True)
def _q_closed(y):
    return ((3.0 * y * y - 1.0) * math.atanh(y) + y) / y**3


@njit(cache=True)
def _s2_series(w):
    return _power_series(_COEF_S2, w)


@njit(cache=True)
def _s2p_series(w):
    return _power_series(_COEF_S2P, w)


@njit(cache=True)
def _s3_series(w):
    return _power_series(_COEF_S3, w)


@njit(cache=True)
def _s3p_series(w):
    return _power_series(_COEF_S3P, w)


@njit(cache=True)
def _r_series(w):
    return _power_series(_COEF_R, w)


@njit(cache=True)
def _q_series(w):
    return _power_series(_COEF_Q, w)


@njit(cache=True)
def reduced_functions(w, y):
    """(S2, S2', S3, S3') at w = y², y = 1/τ ∈ [0, 1): the four functions the flow needs.

    y is passed alongside w so that the closed forms see the unrounded 1/τ.
    """
    if w >= W_CROSSOVER:
        return _s2_closed(y), _s2p_closed(y), _s3_closed(y), _s3p_closed(y)
    # One loop for the four series: their coefficients decay alike.
    s2 = 0.0
    s2p = 0.0
    s3 = 0.0
    s3p = 0.0
    power = 1.0
    for k in range(_SERIES_TERMS):
        t2 = _COEF_S2[k] * power
        t3p = _COEF_S3P[k] * power
        s2 += t2
        s2p += _COEF_S2P[k] * power
        s3 += _COEF_S3[k] * power
        s3p += t3p
        # S2 has the fastest-decaying, S3' the slowest-decaying coefficients.
        if t2 <= _SERIES_RTOL * s2 and t3p <= _SERIES_RTOL * s3p:
            break
        power *= w
    return s2, s2p, s3, s3p


# numpy ufuncs of w = y² ∈ [0, 1), vectorised over arrays (coefficients, tests).
@vectorize(["float64(float64)"], cache=True)
def reduced_h2(w):
    """S2(w) = τ H2(τ) at w = 1/τ²."""
    return _s2_closed(math.sqrt(w)) if w >= W_CROSSOVER else _s2_series(w)


@vectorize(["float64(float64)"], cache=True)
def reduced_h2_slope(w):
    """S2'(w), the w-derivative of τ H2(τ)."""
    return _s2p_closed(math.sqrt(w)) if w >= W_CROSSOVER else _s2p_series(w)


@vectorize(["float64(float64)"], cache=True)
def reduced_h3(w):
    """S3(w) = τ² H3(τ) at w = 1/τ²."""
    return _s3_closed(math.sqrt(w)) if w >= W_CROSSOVER else _s3_series(w)


@vectorize(["float64(float64)"], cache=True)
def reduced_h3_slope(w):
    """S3'(w), the w-derivative of τ² H3(τ)."""
    return _s3p_closed(math.sqrt(w)) if w >= W_CROSSOVER else _s3p_series(w)


@vectorize(["float64(float64)"], cache=True)
def friction_sum_r(w):
    """R(w) = ((1 + e²) atanh e − e)/e³ at w = e²."""
    return _r_closed(math.sqrt(w)) if w >= W_CROSSOVER else _r_series(w)


@vectorize(["float64(float64)"], cache=True)
def friction_sum_q(w):
    """Q(w) = ((3e² − 1) atanh e + e)/e³ at w = e²."""
    return _q_closed(math.sqrt(w)) if w >= W_CROSSOVER else _q_series(w)
