"""Friction coefficients of a prolate spheroid and its orientational decorrelation (Eqs. 55–58).

With L = ln((1+e)/(1−e)) = 2 atanh e the textbook forms (Eqs. 56–58; Perrin) are

    ξ∥  = (4/3) 8πη bz³ e³ (1 − e²) / (2e − (1 − e²) L),
    ξ⊥  = (4/3) 8πη bz³ e³ (2 − e²) / (−2e + (1 + e²) L),
    ξt∥ = 6πη bz (8/3) e³ / (−2e + (1 + e²) L),
    ξt⊥ = 6πη bz (16/3) e³ / (2e + (3e² − 1) L).

Each denominator is e³ times a smooth sum of w = e² (gegenbauer.py):
2e − (1−e²)L = 4e³ S2(e²), −2e + (1+e²)L = 2e³ R(e²), 2e + (3e²−1)L = 2e³ Q(e²).
Dividing out e³ removes the 0/0 of the sphere, where all four reduce to 8πηR³ and 6πηR.
"""

import math

import numpy as np

from . import validation
from .gegenbauer import friction_sum_q, friction_sum_r, reduced_h2
from .spheroid import focal_geometry


def rotational_friction(bz, bx, eta):
    """(ξ∥, ξ⊥): rotational friction about the symmetry axis and about a transverse axis."""
    bz, bx = validation.semi_axes(bz, bx)
    eta = validation.positive(eta, "eta")
    _, e2, _ = focal_geometry(bz, bx)
    # 1 − e² = bx²/bz² and 2 − e² = 1 + bx²/bz², exactly as the shape is given.
    axial = 8.0 * math.pi * eta * bz * bx * bx / (3.0 * reduced_h2(e2))
    transverse = 16.0 * math.pi * eta * bz * (bz * bz + bx * bx) / (3.0 * friction_sum_r(e2))
    return axial, transverse


def translational_friction(bz, bx, eta):
    """(ξt∥, ξt⊥): translational friction along and across the symmetry axis (Perrin)."""
    bz, bx = validation.semi_axes(bz, bx)
    eta = validation.positive(eta, "eta")
    _, e2, _ = focal_geometry(bz, bx)
    along = 8.0 * math.pi * eta * bz / friction_sum_r(e2)
    across = 16.0 * math.pi * eta * bz / friction_sum_q(e2)
    return along, across


def orientation_correlation(t, bz, bx, eta, kT=1.0):
    """⟨e(t)·e(0)⟩ = exp(−2 D_R⊥ |t|) with D_R⊥ = kT/ξ⊥ (Eq. 55). Vectorised over t."""
    t = validation.finite(t, "t")
    kT = validation.positive(kT, "kT")
    _, transverse = rotational_friction(bz, bx, eta)
    return np.exp(-2.0 * kT / transverse * np.abs(t))
