"""Where a method breaks: the dimensionless numbers of a regime and the threshold fits.

The sweeps `studies/stability_*.py` measure an error against a control parameter; these
pure functions turn the measurements into a threshold (docs/records/stability.md). The
formulas (sound speed, surface speed, transport coefficients) are analysis.theory's, shared
with the engine's warnings (engine/regimes.py).

Units: MPC units, m = a = kT = 1 unless passed.
"""

from __future__ import annotations

import math

import numpy as np

from analysis.theory import max_surface_speed, sound_speed  # noqa: F401  (re-exported: one copy of each)


class StabilityInputError(ValueError):
    """Unusable input to a threshold fit; the message names the parameter and its value."""


def surface_mach_number(bz, bx, B1, beta, kT=1.0, mass=1.0):
    """Ma = max |u_sq| / c: the squirming surface's speed over the sound speed."""
    return max_surface_speed(bz, bx, B1, beta) / sound_speed(kT, mass)


def schmidt_number(eta, density, D, mass=1.0):
    """Sc = η / (ρ D), ρ = density·mass: momentum over mass diffusion (liquids: Sc ≫ 1)."""
    if not (eta > 0 and density > 0 and D > 0 and mass > 0):
        raise StabilityInputError(f"eta = {eta}, density = {density}, D = {D}, mass = {mass} must be > 0")
    return eta / (density * mass * D)


def weighted_polynomial_fit(x, y, yerr, degree):
    """Least-squares polynomial (highest power first, as np.polyval) with weights 1/yerr².

    Returns (coefficients, covariance); the covariance is scaled by the reduced χ² only when
    that is > 1 (errors that were too small are not trusted, errors too large are kept).
    """
    x, y, yerr = (np.asarray(a, dtype=np.float64) for a in (x, y, yerr))
    if not (x.shape == y.shape == yerr.shape and x.ndim == 1):
        raise StabilityInputError(f"x, y, yerr must be 1-D of one length, got {x.shape}, {y.shape}, {yerr.shape}")
    if x.size <= degree + 1:
        raise StabilityInputError(f"{x.size} points cannot constrain a degree-{degree} fit with a χ²")
    if np.any(~(yerr > 0)):
        raise StabilityInputError(f"yerr = {yerr}: every error must be > 0")
    design = np.vander(x, degree + 1) / yerr[:, None]
    coef, *_ = np.linalg.lstsq(design, y / yerr, rcond=None)
    covariance = np.linalg.inv(design.T @ design)
    chi2 = float(np.sum(((np.polyval(coef, x) - y) / yerr) ** 2)) / (x.size - degree - 1)
    return coef, covariance * max(chi2, 1.0)


def first_crossing(x, y, level):
    """First x at which |y| reaches `level`, linearly interpolated on a sampled curve; NaN if never."""
    x, y = np.asarray(x, dtype=np.float64), np.abs(np.asarray(y, dtype=np.float64))
    above = np.nonzero(y >= level)[0]
    if above.size == 0:
        return math.nan
    i = int(above[0])
    if i == 0:
        return float(x[0])
    return float(x[i - 1] + (level - y[i - 1]) * (x[i] - x[i - 1]) / (y[i] - y[i - 1]))


def deviation_threshold(x, y, yerr, level, degree=2, x_max=None, samples=2000, seed=1):
    """Where a smooth fit of y(x), relative to its own x → 0 limit, first deviates by `level`.

    y(x) ≈ p(x) (weighted polynomial of `degree`); the relative deviation is p(x)/p(0) − 1,
    so a constant offset (box size, resolution) cancels and only the growth with x counts.
    Returns (threshold, low, high, coefficients): the crossing of the best fit and a 68 %
    interval from coefficients drawn from the fit's covariance (NaN where it never crosses
    below `x_max`, default the largest x measured).
    """
    coef, cov = weighted_polynomial_fit(x, y, yerr, degree)
    grid = np.linspace(0.0, float(np.max(x) if x_max is None else x_max), 2001)

    def crossing(c):
        return first_crossing(grid, np.polyval(c, grid) / c[-1] - 1.0, level)

    draws = np.random.default_rng(seed).multivariate_normal(coef, cov, size=samples)
    found = np.array([crossing(c) for c in draws])
    found = np.sort(np.where(np.isnan(found), np.inf, found))  # never crossing: beyond the range
    low, high = found[int(0.16 * samples)], found[int(0.84 * samples)]
    return crossing(coef), float(low), float(high), coef


def exponential_decay_rate(t, amplitude, floor):
    """Rate γ of amplitude ≈ A0 exp(−γ t), from a straight-line fit of ln A over A > floor.

    Only the samples before the amplitude first falls below `floor` are used (beyond it the
    thermal noise dominates the logarithm). Returns (γ, its least-squares standard error).
    """
    t, amplitude = np.asarray(t, dtype=np.float64), np.asarray(amplitude, dtype=np.float64)
    below = np.nonzero(amplitude <= floor)[0]
    stop = int(below[0]) if below.size else t.size
    if stop < 4:
        raise StabilityInputError(f"floor = {floor}: only {stop} samples above it, need >= 4")
    (slope, _), cov = np.polyfit(t[:stop], np.log(amplitude[:stop]), 1, cov=True)
    return float(-slope), float(math.sqrt(cov[0, 0]))
