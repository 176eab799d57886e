"""The critical puller strength beta_c, with an interval, from a beta scan.

Below beta_c colliding pullers part again; above it they are captured into the cooperative
state (the paper, Sec. VI, in words: beta_c = 3.7, 3.6, 3.4 for bz/bx = 2, 3, 4). Every seed
of every beta is one trial, captured or not (analysis.fixed_points: d_s below the capture
distance throughout the late window). The capture probability is modelled as a logistic
curve in beta,

    P(captured | beta) = 1 / (1 + exp(-(beta - beta_c) / w - logit(level))),

so that P(beta_c) = level (the fixed-point criterion's min_captured_fraction). beta_c and the
width w > 0 are fitted by maximum likelihood over the binomial counts, and the interval of
beta_c is the profile-likelihood one: every beta_c whose likelihood, maximised over w, lies
within chi2_1(confidence) / 2 of the best. That interval stays honest where a logistic fit is
degenerate: a scan whose seeds separate perfectly (none captured up to some beta, all from the
next one) has its best beta_c anywhere in the gap, and the interval covers the gap and what
the seed counts cannot exclude around it. An interval that reaches the end of the profiled
range is reported open (-inf or inf): the scan does not bound beta_c on that side.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import optimize, special, stats


@dataclass(frozen=True)
class CriticalBeta:
    estimate: float  # NaN without a scan (fewer than two beta values with seeds)
    low: float  # -inf: not bounded below by the scan
    high: float  # inf: not bounded above
    betas: int  # beta values in the fit
    seeds: int  # trials in all

    def text(self) -> str:
        if not np.isfinite(self.estimate):
            return "no scan"
        low = "-inf" if np.isneginf(self.low) else f"{self.low:.2f}"
        high = "inf" if np.isposinf(self.high) else f"{self.high:.2f}"
        return f"{self.estimate:.2f} [{low}, {high}] (logistic fit of capture, {self.seeds} seeds at {self.betas} beta)"

    def contains(self, value: float) -> bool:
        return bool(self.low <= value <= self.high)


def _log_likelihood(beta, captured, seeds, beta_c, log_width, offset):
    z = (beta - beta_c) / np.exp(log_width) + offset
    # log p = -log(1 + e^-z), log (1 - p) = -log(1 + e^z), both without overflow
    return float(np.sum(-captured * np.logaddexp(0.0, -z) - (seeds - captured) * np.logaddexp(0.0, z)))


def fit_critical_beta(beta, captured, seeds, level: float = 0.5, confidence: float = 0.95,
                      grid_points: int = 801) -> CriticalBeta:
    """beta_c with its profile-likelihood interval from per-beta counts (captured of seeds)."""
    if not 0.0 < level < 1.0 or not 0.0 < confidence < 1.0:
        raise ValueError(f"level = {level}, confidence = {confidence}: both must lie in (0, 1)")
    beta, captured, seeds = (np.asarray(a, dtype=float) for a in (beta, captured, seeds))
    if np.any(captured < 0) or np.any(captured > seeds):
        raise ValueError(f"captured = {captured}, seeds = {seeds}: need 0 <= captured <= seeds")
    keep = seeds > 0
    beta, captured, seeds = beta[keep], captured[keep], seeds[keep]
    nan = float("nan")
    if np.unique(beta).size < 2:
        return CriticalBeta(nan, nan, nan, int(np.unique(beta).size), int(seeds.sum()))
    offset = special.logit(level)
    span = float(np.ptp(beta))
    gaps = np.diff(np.unique(beta))
    # widths from far below the smallest gap (a step) to far above the scan (flat)
    log_width_bounds = (np.log(1e-3 * gaps.min()), np.log(1e2 * span))
    grid = np.linspace(beta.min() - span, beta.max() + span, grid_points)

    def profile(beta_c):
        best = optimize.minimize_scalar(lambda lw: -_log_likelihood(beta, captured, seeds, beta_c, lw, offset),
                                        bounds=log_width_bounds, method="bounded")
        return -best.fun

    profiled = np.array([profile(b) for b in grid])
    # the best beta_c: refined around the best grid point, or the middle of a flat top
    top = grid[profiled >= profiled.max() - 1e-9]
    if top.size == 1:
        i = int(np.argmax(profiled))
        bracket = (grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)])
        refined = optimize.minimize_scalar(lambda b: -profile(b), bounds=bracket, method="bounded")
        estimate, best = float(refined.x), max(-float(refined.fun), profiled.max())
    else:
        estimate, best = float(0.5 * (top.min() + top.max())), profiled.max()
    cut = best - stats.chi2.ppf(confidence, df=1) / 2.0
    inside = np.flatnonzero(profiled >= cut)
    # each end found between the last grid point inside and the first outside
    edge = lambda a, b: float(optimize.brentq(lambda x: profile(x) - cut, a, b, xtol=1e-6))  # noqa: E731
    low = -np.inf if inside[0] == 0 else edge(grid[inside[0] - 1], grid[inside[0]])
    high = np.inf if inside[-1] == grid.size - 1 else edge(grid[inside[-1]], grid[inside[-1] + 1])
    return CriticalBeta(estimate, low, high, int(np.unique(beta).size), int(seeds.sum()))
