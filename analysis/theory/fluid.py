"""Transport coefficients of the plain SRD fluid and the squirmer's dimensionless numbers.

SRD (stochastic rotation dynamics) with rotation angle α, time step h, cell size a and
N_c = n a³ particles per cell on average; f = N_c − 1 + e^(−N_c) (Kikuchi et al. 2003;
Tüzel et al. 2003):

    η = η_kin + η_col,
    η_kin = (n kT h/2) [5 N_c / (f (2 − cos α − cos 2α)) − 1]     (Kikuchi et al. 2003),
    η_col = m (1 − cos α) f / (18 a h),
    D     = (kT h/(2m)) [3 N_c / ((1 − cos α) f) − 1]               (self-diffusion).

These are the plain-SRD values; the paper's fluid (SRD with angular-momentum conservation)
has no verified closed form, so its viscosity must be measured (≈ 17.8 at the paper's
parameters, against 41.2 of plain SRD).
"""

import numpy as np

from . import validation
from .friction import rotational_friction
from .squirmer import swim_speed


def _srd_parameters(density, angle, dt, kT, mass, cell):
    density = validation.positive(density, "density")
    angle = validation.finite(angle, "angle")
    dt = validation.positive(dt, "dt")
    kT = validation.positive(kT, "kT")
    mass = validation.positive(mass, "mass")
    cell = validation.positive(cell, "cell")
    per_cell = density * cell**3
    fluctuation = per_cell - 1.0 + np.exp(-per_cell)
    return density, np.deg2rad(angle), dt, kT, mass, cell, per_cell, fluctuation


def srd_viscosity(density, angle, dt, kT=1.0, mass=1.0, cell=1.0):
    """Shear viscosity η of plain SRD; density = particles per unit volume, angle in degrees.

    >>> round(float(srd_viscosity(10, 130, 0.02)), 2)  # the paper's fluid without the angular correction
    41.17
    """
    density, alpha, dt, kT, mass, cell, per_cell, f = _srd_parameters(density, angle, dt, kT, mass, cell)
    kinetic = 0.5 * density * kT * dt * (5.0 * per_cell / (f * (2.0 - np.cos(alpha) - np.cos(2.0 * alpha))) - 1.0)
    collisional = mass * (1.0 - np.cos(alpha)) * f / (18.0 * cell * dt)
    return kinetic + collisional


def srd_self_diffusion(density, angle, dt, kT=1.0, mass=1.0, cell=1.0):
    """Self-diffusion coefficient D of plain SRD (molecular chaos); angle in degrees."""
    density, alpha, dt, kT, mass, cell, per_cell, f = _srd_parameters(density, angle, dt, kT, mass, cell)
    return 0.5 * kT * dt / mass * (3.0 * per_cell / ((1.0 - np.cos(alpha)) * f) - 1.0)


def sound_speed(kT=1.0, mass=1.0):
    """Adiabatic sound speed of the MPC ideal gas, c = sqrt(γ kT/m) with γ = 5/3.

    >>> round(sound_speed(), 4)
    1.291
    """
    kT = validation.positive(kT, "kT")
    mass = validation.positive(mass, "mass")
    return float(np.sqrt(5.0 * kT / (3.0 * mass)))


def reynolds_number(U, bz, eta, density=10.0, mass=1.0):
    """Re = ρ |U| bz / η with mass density ρ = density·mass (the paper's definition)."""
    U = validation.finite(U, "U")
    bz = validation.positive(bz, "bz")
    eta = validation.positive(eta, "eta")
    density = validation.positive(density, "density")
    mass = validation.positive(mass, "mass")
    return density * mass * np.abs(U) * bz / eta


def peclet_number(bz, bx, B1, eta, kT=1.0):
    """Pe = |U0| / (2 D_R⊥ σ) with σ = 2 bz, U0 of Eq. 29 and D_R⊥ = kT/ξ⊥."""
    kT = validation.positive(kT, "kT")
    speed = np.abs(swim_speed(bz, bx, B1))  # checks bz, bx and B1
    _, transverse = rotational_friction(bz, bx, eta)
    diameter = 2.0 * np.asarray(bz, dtype=np.float64)
    return speed * transverse / (2.0 * kT * diameter)
