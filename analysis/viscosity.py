"""Shear viscosity of the MPC fluid from the steady Poiseuille profile of a slit.

A constant force g along x on every particle of a slit with no-slip walls at y = 0 and
y = Ly drives the steady profile (mass density ρ = n m)

    v_x(y) = ρ g y (Ly − y) / (2η)  (+ a slip velocity, ideally zero),

an exact solution of the Navier–Stokes equation (the inertial term vanishes for a flow
along x that varies only along y). We fit the general parabola a + b y + c y² to the
late-time mean profile and read off

    η = −ρ g / (2c).

The engine's profile is the mean velocity in bins one cell wide, i.e. the *bin average* of
v_x(y), not its value at the bin centre. The fit therefore uses the bin averages of 1, y
and y² as its basis (the mean of y² over [y0, y1] is ȳ² + (y1 − y0)²/12), which is exact
for a parabola; fitting centre values would shift `a` by c/12.

Statistics. Thermal noise in the profile is correlated in time (the slowest mode of the
slit relaxes in τ₁ = ρ Ly² / (π² η)) and across bins (a slow mode moves all bins together).
So the retained samples are cut into `n_blocks` contiguous blocks, each much longer than
τ₁, and the block means are treated as independent measurements:

* weights: 1/σ_j² with σ_j the sample-to-sample spread of bin j (its many degrees of
  freedom keep the weights steady; only their ratios matter);
* η: from the weighted fit to the mean profile over all retained samples;
* its error: the same weighted fit is made to every block's mean profile; the standard
  error of the block values of c, std(c_k)/sqrt(K), propagates to η as η σ_c/|c|. This is
  the block-averaging estimate (Flyvbjerg & Petersen 1989); it includes the bin-to-bin
  correlations that a least-squares covariance with diagonal weights would ignore.

The transient (the flow starts from rest) decays like exp(−t/τ₁); by default the first
`DISCARD_RELAXATION_TIMES` τ₁ are discarded, with τ₁ taken self-consistently from the
measured η.

Kolmogorov flow (a periodic box with f_x = A sin(2π y/Ly)) would be an independent
check without walls; the engine has only a constant force so far, so it is not here.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

__all__ = [
    "ViscosityInputError",
    "ShortBlockWarning",
    "ParabolaFit",
    "PoiseuilleViscosity",
    "fit_bin_averaged_parabola",
    "slowest_relaxation_time",
    "poiseuille_viscosity",
    "DISCARD_RELAXATION_TIMES",
]

DISCARD_RELAXATION_TIMES = 8.0  # exp(-8) = 3e-4: the transient's left-over in v_max
MIN_BLOCK_RELAXATION_TIMES = 2.0  # blocks shorter than this many τ₁ are not independent
MIN_BLOCKS = 4


class ViscosityInputError(ValueError):
    """An input of the viscosity analysis is unusable; the message names it and its value."""


class ShortBlockWarning(UserWarning):
    """Blocks are not much longer than the slowest relaxation time: the error is underestimated."""


# --- the parabola fit --------------------------------------------------------------------


@dataclass(frozen=True)
class ParabolaFit:
    """Weighted least-squares parabola v(y) = a + b y + c y² through bin averages."""

    coefficients: np.ndarray  # (a, b, c)
    covariance: np.ndarray  # 3 × 3, from the weights (independent bins and samples assumed)
    chi2: float
    dof: int

    def __call__(self, y):
        a, b, c = self.coefficients
        y = np.asarray(y, dtype=np.float64)
        return a + b * y + c * y * y

    @property
    def vertex(self) -> float:
        """Position of the extremum, −b/(2c)."""
        _, b, c = self.coefficients
        return -b / (2.0 * c)

    @property
    def extremum(self) -> float:
        """Velocity at the vertex, a − b²/(4c)."""
        a, b, c = self.coefficients
        return a - b * b / (4.0 * c)


def _bin_average_basis(y_lo, y_hi):
    """Rows (⟨1⟩, ⟨y⟩, ⟨y²⟩) of the bin averages over [y_lo, y_hi]."""
    centre = 0.5 * (y_lo + y_hi)
    width = y_hi - y_lo
    return np.column_stack([np.ones_like(centre), centre, centre * centre + width * width / 12.0])


def fit_bin_averaged_parabola(y_lo, y_hi, v, sigma=None) -> ParabolaFit:
    """Fit v_j = bin average over [y_lo_j, y_hi_j] of a + b y + c y², weights 1/sigma_j².

    Without `sigma` (or with any sigma_j = 0) the fit is unweighted and the covariance is
    scaled by the residual variance.
    """
    y_lo = np.asarray(y_lo, dtype=np.float64)
    y_hi = np.asarray(y_hi, dtype=np.float64)
    v = np.asarray(v, dtype=np.float64)
    if not (y_lo.shape == y_hi.shape == v.shape) or v.ndim != 1:
        raise ViscosityInputError(f"bins and velocities must be 1-D of one length, got shapes "
                                  f"{y_lo.shape}, {y_hi.shape}, {v.shape}")
    if v.size < 4:
        raise ViscosityInputError(f"a parabola fit with an error needs at least 4 bins, got {v.size}")
    if not np.all(np.isfinite(v)):
        raise ViscosityInputError(f"velocity profile has non-finite values: {v}")
    if np.any(y_hi <= y_lo):
        raise ViscosityInputError("every bin must have y_hi > y_lo")
    weighted = sigma is not None and np.all(np.asarray(sigma) > 0)
    sigma = np.asarray(sigma, dtype=np.float64) if weighted else np.ones_like(v)
    basis = _bin_average_basis(y_lo, y_hi)
    a_w = basis / sigma[:, None]
    v_w = v / sigma
    coefficients, *_ = np.linalg.lstsq(a_w, v_w, rcond=None)
    residual = v_w - a_w @ coefficients
    chi2 = float(residual @ residual)
    dof = v.size - 3
    covariance = np.linalg.inv(a_w.T @ a_w)
    if not weighted:
        covariance *= chi2 / dof
    return ParabolaFit(coefficients, covariance, chi2, dof)


def slowest_relaxation_time(mass_density, ly, viscosity):
    """τ₁ = ρ Ly² / (π² η): decay time of the slowest shear mode sin(π y / Ly) of a slit."""
    return mass_density * ly * ly / (math.pi**2 * viscosity)


# --- the measurement ---------------------------------------------------------------------


@dataclass(frozen=True)
class PoiseuilleViscosity:
    """η from a slit's Poiseuille profile, with its block-averaging error and no-slip check."""

    viscosity: float
    viscosity_error: float  # one standard error, from the block values of c
    fit: ParabolaFit  # weighted fit to the mean profile of the retained samples
    max_velocity: float  # the fitted parabola's extremum (negative for a force along −x)
    wall_velocity: tuple  # the fitted parabola at y = 0 and y = Ly
    wall_slip: float  # max |v_wall| / |v_max|
    wall_slip_error: float  # standard error of wall_slip from the blocks
    vertex: float  # position of the maximum (Ly/2 for a symmetric profile)
    vertex_error: float
    ly: float
    mass_density: float
    force: float
    discard_time: float  # samples whose interval began before this were dropped
    n_samples: int  # samples retained
    n_blocks: int
    block_duration: float
    relaxation_time: float  # τ₁ from the measured η
    mean_profile: np.ndarray  # the retained samples' mean v_x per bin
    profile_error: np.ndarray  # its standard error per bin (from the blocks)
    reduced_chi2: float  # of the fit against profile_error: ≈ 1 for a parabolic profile (noisy:
    #                      K − 1 degrees of freedom per error, bins correlated)
    bin_edges: np.ndarray  # (nbins + 1,)

    @property
    def slip_length(self) -> float:
        """b = v_wall / |v'(wall)|, the mean of both walls (in cells; 0 for no slip)."""
        b, c = self.fit.coefficients[1:]
        v0, v1 = self.wall_velocity
        return 0.5 * (v0 / b + v1 / -(b + 2.0 * c * self.ly))

    @property
    def relative_error(self) -> float:
        return self.viscosity_error / self.viscosity


    def summary(self) -> str:
        return (f"eta = {self.viscosity:.4g} ± {self.viscosity_error:.2g} "
                f"({100 * self.relative_error:.2f} %), v_max = {self.max_velocity:.4g}, "
                f"wall slip = {100 * self.wall_slip:.2f} ± {100 * self.wall_slip_error:.2f} % "
                f"(slip length {self.slip_length:.3f}), "
                f"vertex = {self.vertex:.3f} ± {self.vertex_error:.3f} (Ly/2 = {self.ly / 2:g}), "
                f"chi2/dof = {self.reduced_chi2:.2f}, {self.n_samples} samples after t = "
                f"{self.discard_time:.4g} in {self.n_blocks} blocks of {self.block_duration:.4g} "
                f"(tau_1 = {self.relaxation_time:.3g})")


def _number(value, name, positive=True):
    try:
        value = float(value)
    except (TypeError, ValueError) as err:
        raise ViscosityInputError(f"{name} must be a number, got {value!r}") from err
    if not math.isfinite(value) or (value <= 0.0 if positive else value == 0.0):
        raise ViscosityInputError(f"{name} must be finite and {'> 0' if positive else 'non-zero'}, got {value!r}")
    return value


def _read_run(run, density, force, scene):
    """(time, v_x[time, bin], bin_edges, number density, force g along x) from any input form."""
    attrs: Mapping[str, Any] = {}
    y = None
    if scene is not None:
        density = scene.fluid.density if density is None else density
        force = scene.fluid.force[0] if force is None else force
    if hasattr(run, "data_vars") and hasattr(run, "attrs"):  # an xarray Dataset (RUN.nc)
        attrs = run.attrs
        if "velocity_profile" not in run:
            raise ViscosityInputError("dataset has no variable 'velocity_profile'")
        profile = run["velocity_profile"]
        if "component" in profile.dims:
            profile = profile.sel(component="x") if profile["component"].dtype.kind in "US" \
                else profile.isel(component=0)
        profile = profile.transpose("time", "y").values
        time = np.asarray(run["time"].values, dtype=np.float64)
        y = np.asarray(run["y"].values, dtype=np.float64)
        if density is None and "fluid_density" in attrs:
            density = attrs["fluid_density"]
        if force is None and "fluid_force" in attrs:
            f = np.atleast_1d(attrs["fluid_force"])
            force = f[0]
            if np.any(f[1:] != 0.0):
                raise ViscosityInputError(f"fluid_force = {list(f)}: the analysis wants a force along x only")
        if str(attrs.get("walls", "slit")) != "slit":
            raise ViscosityInputError(f"walls = {attrs['walls']!r}: Poiseuille flow needs walls: slit")
    elif isinstance(run, Mapping):  # Runner.sample_arrays()
        if "velocity_profile" not in run:
            raise ViscosityInputError(f"samples have no 'velocity_profile' (keys: {sorted(run)})")
        profile = np.asarray(run["velocity_profile"], dtype=np.float64)
        time = np.asarray(run["time"], dtype=np.float64) if "time" in run else None
    else:  # a bare array of profiles, samples along axis 0
        profile = np.asarray(run, dtype=np.float64)
        time = None
    if profile.ndim == 3:
        profile = profile[:, :, 0]
    if profile.ndim != 2:
        raise ViscosityInputError(f"velocity profile must be (time, y) or (time, y, component), "
                                  f"got shape {profile.shape}")
    nsamples, nbins = profile.shape
    if time is None:
        time = np.arange(1, nsamples + 1, dtype=np.float64)  # in sampling intervals
    if time.shape != (nsamples,) or np.any(np.diff(time) <= 0):
        raise ViscosityInputError(f"time must increase strictly and have one entry per sample, got {time}")
    # bins are one cell wide from y = 0 (the engine's convention); check a given y against it
    edges = np.arange(nbins + 1, dtype=np.float64)
    if y is not None and not np.allclose(y, edges[:-1] + 0.5):
        raise ViscosityInputError(f"y = {y}: expected bin centres 0.5, 1.5, ... of unit bins")
    if "box" in attrs and int(np.atleast_1d(attrs["box"])[1]) != nbins:
        raise ViscosityInputError(f"box = {list(attrs['box'])} but the profile has {nbins} bins")
    if density is None:
        raise ViscosityInputError("density is needed (pass density=... or scene=..., or a run dataset)")
    if force is None:
        raise ViscosityInputError("force is needed (pass force=... or scene=..., or a run dataset)")
    return time, profile, edges, _number(density, "density"), _number(force, "force", positive=False)


def _reduced_chi2(fit, y_lo, y_hi, v, sigma):
    if not np.all(sigma > 0):
        return float("nan")
    residual = (v - _bin_average_basis(y_lo, y_hi) @ fit.coefficients) / sigma
    return float(residual @ residual) / fit.dof


def _block_means(values, n_blocks):
    """Means of n_blocks equal contiguous blocks along axis 0; the earliest remainder is dropped."""
    per_block = values.shape[0] // n_blocks
    kept = values[values.shape[0] - per_block * n_blocks:]
    return kept.reshape(n_blocks, per_block, *values.shape[1:]).mean(axis=1)


def _analyse(time, interval_start, profile, edges, rho, g, discard_time, n_blocks, exclude_wall_bins):
    keep = interval_start >= discard_time - 1e-9 * max(1.0, abs(discard_time))
    n_kept = int(np.count_nonzero(keep))
    if n_kept < n_blocks:
        raise ViscosityInputError(f"discard_time = {discard_time:.6g} leaves {n_kept} samples, "
                                  f"fewer than n_blocks = {n_blocks}")
    samples = profile[keep]
    ly = edges[-1]
    lo, hi = edges[:-1], edges[1:]
    inner = slice(exclude_wall_bins, len(lo) - exclude_wall_bins)
    blocks = _block_means(samples, n_blocks)[:, inner]
    lo, hi = lo[inner], hi[inner]
    per_block = samples.shape[0] // n_blocks
    used = samples[samples.shape[0] - per_block * n_blocks:, inner]  # the samples in the blocks
    mean = blocks.mean(axis=0)
    # weights from the sample-to-sample spread of each bin: hundreds of degrees of freedom, so
    # the weights hardly fluctuate (weights from the ten block means would, and would make
    # the block fits look more consistent than they are); the scale assumes independent
    # samples, the error below does not
    sigma = used.std(axis=0, ddof=1) / math.sqrt(used.shape[0])
    block_sigma = blocks.std(axis=0, ddof=1) / math.sqrt(n_blocks)  # honest error of the mean
    fit = fit_bin_averaged_parabola(lo, hi, mean, sigma)
    c = fit.coefficients[2]
    if not c * g < 0.0:
        raise ViscosityInputError(f"the fitted parabola (c = {c:.3g}) does not bulge along the force "
                                  f"g = {g:.3g}: no Poiseuille flow (is the run long enough?)")

    def slip(f):
        v_max = f.extremum
        return max(abs(f(0.0)), abs(f(ly))) / abs(v_max)

    block_fits = [fit_bin_averaged_parabola(lo, hi, blocks[k], sigma) for k in range(n_blocks)]
    c_blocks = np.array([f.coefficients[2] for f in block_fits])
    root_k = math.sqrt(n_blocks)
    eta = -rho * g / (2.0 * c)
    eta_error = eta * (c_blocks.std(ddof=1) / root_k) / abs(c)
    dt_sample = np.median(np.diff(time)) if time.size > 1 else time[0]
    return PoiseuilleViscosity(
        viscosity=float(eta),
        viscosity_error=float(eta_error),
        fit=fit,
        max_velocity=float(fit.extremum),
        wall_velocity=(float(fit(0.0)), float(fit(ly))),
        wall_slip=float(slip(fit)),
        wall_slip_error=float(np.std([slip(f) for f in block_fits], ddof=1) / root_k),
        vertex=float(fit.vertex),
        vertex_error=float(np.std([f.vertex for f in block_fits], ddof=1) / root_k),
        ly=float(ly),
        mass_density=rho,
        force=g,
        discard_time=float(discard_time),
        n_samples=per_block * n_blocks,
        n_blocks=n_blocks,
        block_duration=float(per_block * dt_sample),
        relaxation_time=slowest_relaxation_time(rho, ly, eta),
        mean_profile=mean,
        profile_error=block_sigma,
        reduced_chi2=_reduced_chi2(fit, lo, hi, mean, block_sigma),
        bin_edges=np.concatenate([lo, hi[-1:]]),
    )


def poiseuille_viscosity(run, *, density=None, force=None, scene=None, mass=1.0,
                         discard_time="auto", n_blocks=10, exclude_wall_bins=0) -> PoiseuilleViscosity:
    """Measure η from the late-time Poiseuille profile of a slit run.

    run: a run dataset (``engine.io.read_run(RUN.nc)``: density, force and Ly come from its
        attributes), ``Runner.sample_arrays()``, or an array of profiles (time, y[, component]).
        Bins are one cell wide from y = 0 to Ly; only v_x is used.
    density, force: number density n and the force g along x per particle (either sign), needed unless
        the dataset or `scene` (an engine Scene) provides them. Mass density ρ = n · mass.
    discard_time: samples whose sampling interval began before this time are dropped.
        "auto": DISCARD_RELAXATION_TIMES × τ₁ with τ₁ = ρ Ly²/(π² η) of the measured η,
        iterated from a first fit to the second half of the run. Without time stamps (a
        bare array) times count sampling intervals.
    n_blocks: blocks for the weights and the error; each should last several τ₁
        (a ShortBlockWarning says when a block is shorter than 2 τ₁).
    exclude_wall_bins: leave this many bins next to each wall out of the fit (a check for
        wall artefacts; the wall velocity is still evaluated at y = 0 and Ly).
    """
    n_blocks = int(n_blocks)
    if n_blocks < MIN_BLOCKS:
        raise ViscosityInputError(f"n_blocks = {n_blocks}: need at least {MIN_BLOCKS} for an error estimate")
    mass = _number(mass, "mass")
    time, profile, edges, n, g = _read_run(run, density, force, scene)
    if exclude_wall_bins < 0 or len(edges) - 1 - 2 * exclude_wall_bins < 4:
        raise ViscosityInputError(f"exclude_wall_bins = {exclude_wall_bins} leaves fewer than 4 of "
                                  f"{len(edges) - 1} bins")
    rho = n * mass
    interval_start = time - np.diff(time, prepend=0.0)
    if isinstance(discard_time, str):
        if discard_time != "auto":
            raise ViscosityInputError(f"discard_time = {discard_time!r}: a time or 'auto'")
        # a first estimate from the second half of the run, then discard = 8 tau_1 of the
        # measured eta until that is self-consistent (two or three passes)
        discard = interval_start[len(time) // 2]
        for _ in range(6):
            result = _analyse(time, interval_start, profile, edges, rho, g, discard, n_blocks,
                              exclude_wall_bins)
            wanted = DISCARD_RELAXATION_TIMES * result.relaxation_time
            if abs(wanted - discard) <= 0.05 * wanted:
                break
            discard = wanted
    else:
        discard = float(discard_time)
        if not (math.isfinite(discard) and discard >= 0.0):
            raise ViscosityInputError(f"discard_time = {discard_time!r}: must be >= 0")
        result = _analyse(time, interval_start, profile, edges, rho, g, discard, n_blocks, exclude_wall_bins)
    if result.block_duration < MIN_BLOCK_RELAXATION_TIMES * result.relaxation_time:
        warnings.warn(f"blocks of {result.block_duration:.3g} time units are shorter than "
                      f"{MIN_BLOCK_RELAXATION_TIMES:g} tau_1 = {MIN_BLOCK_RELAXATION_TIMES * result.relaxation_time:.3g}: "
                      "block means are correlated and the error is underestimated; use fewer blocks or a longer run",
                      ShortBlockWarning, stacklevel=2)
    return result
