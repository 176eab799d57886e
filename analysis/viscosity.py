"""Shear viscosity of the MPC fluid from a steady shear flow: Poiseuille flow in a slit, and
Kolmogorov flow in a periodic box.

Poiseuille flow.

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

Kolmogorov flow. A force f_x = A sin(k y), k = 2π m/Ly, on every particle of a box that is
periodic in y drives (again an exact Navier–Stokes solution, with no walls at all)

    v_x(y) = (ρ A/(η k²)) sin(k y) = u sin(k y),   so   η = ρ A/(k² u).

The bin average of sin(k y) over [y0, y0 + w] is sin(k ȳ) · sin(k w/2)/(k w/2), exactly; the
fit uses the bin averages of 1, sin(k y) and cos(k y) as its basis (the cosine should come out
zero: a check of the phase; the constant is a uniform drift of the whole fluid). A periodic
box is homogeneous, so every bin has the same noise and the fit is unweighted; on the uniform
grid of bins the three basis vectors are orthogonal, so u is a plain Fourier projection. The
noise of u is the thermal fluctuation of the forced mode itself: variance 2kT/(ρV) per sample,
relaxing in τ_k = ρ/(η k²), the time scale of the transient too. The error is again from the
block values of u; the first DISCARD_RELAXATION_TIMES τ_k are discarded.

The engine samples the profile right after streaming, i.e. after the step's kick f h and before
the collision. The particles' velocity averaged over the flight is f h/2 less: the fit is made
to the sampled profile and the mid-step amplitude u = u_sampled − A h/2 enters η. (For the
constant force of Poiseuille flow this is a uniform offset and drops out of the curvature; here
it is a relative h/(2τ_k), e.g. 0.6 % for plain SRD at ρ = 10, h = 0.02 and Ly = 16.)

MPC's viscosity depends on the wavenumber at k a ~ 1 (collisions average over cells of side a),
so η from Kolmogorov flow is η(k); use a wavelength of many cells and compare two.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from analysis.statistics import block_means

__all__ = [
    "ViscosityInputError",
    "ShortBlockWarning",
    "ParabolaFit",
    "PoiseuilleViscosity",
    "fit_bin_averaged_parabola",
    "slowest_relaxation_time",
    "poiseuille_viscosity",
    "SineFit",
    "KolmogorovViscosity",
    "fit_bin_averaged_sine",
    "shear_mode_relaxation_time",
    "kolmogorov_viscosity",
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


def _checked_bins(y_lo, y_hi, v, what):
    y_lo = np.asarray(y_lo, dtype=np.float64)
    y_hi = np.asarray(y_hi, dtype=np.float64)
    v = np.asarray(v, dtype=np.float64)
    if not (y_lo.shape == y_hi.shape == v.shape) or v.ndim != 1:
        raise ViscosityInputError(f"bins and velocities must be 1-D of one length, got shapes "
                                  f"{y_lo.shape}, {y_hi.shape}, {v.shape}")
    if v.size < 4:
        raise ViscosityInputError(f"a {what} fit with an error needs at least 4 bins, got {v.size}")
    if not np.all(np.isfinite(v)):
        raise ViscosityInputError(f"velocity profile has non-finite values: {v}")
    if np.any(y_hi <= y_lo):
        raise ViscosityInputError("every bin must have y_hi > y_lo")
    return y_lo, y_hi, v


def _least_squares(basis, v, sigma):
    """(coefficients, covariance, chi2, dof) of v ≈ basis @ coefficients, weights 1/sigma².

    Without `sigma` (or with any sigma_j = 0) the fit is unweighted and the covariance is
    scaled by the residual variance.
    """
    weighted = sigma is not None and np.all(np.asarray(sigma) > 0)
    sigma = np.asarray(sigma, dtype=np.float64) if weighted else np.ones_like(v)
    a_w = basis / sigma[:, None]
    v_w = v / sigma
    coefficients, *_ = np.linalg.lstsq(a_w, v_w, rcond=None)
    residual = v_w - a_w @ coefficients
    chi2 = float(residual @ residual)
    dof = v.size - basis.shape[1]
    covariance = np.linalg.inv(a_w.T @ a_w)
    if not weighted:
        covariance *= chi2 / dof
    return coefficients, covariance, chi2, dof


def fit_bin_averaged_parabola(y_lo, y_hi, v, sigma=None) -> ParabolaFit:
    """Fit v_j = bin average over [y_lo_j, y_hi_j] of a + b y + c y², weights 1/sigma_j².

    Without `sigma` (or with any sigma_j = 0) the fit is unweighted and the covariance is
    scaled by the residual variance.
    """
    y_lo, y_hi, v = _checked_bins(y_lo, y_hi, v, "parabola")
    return ParabolaFit(*_least_squares(_bin_average_basis(y_lo, y_hi), v, sigma))


@dataclass(frozen=True)
class SineFit:
    """Least-squares v(y) = c0 + s sin(k y) + c cos(k y) through bin averages."""

    coefficients: np.ndarray  # (c0, s, c)
    covariance: np.ndarray  # 3 × 3 (residual-scaled when unweighted)
    chi2: float
    dof: int
    wavenumber: float

    def __call__(self, y):
        c0, s, c = self.coefficients
        ky = self.wavenumber * np.asarray(y, dtype=np.float64)
        return c0 + s * np.sin(ky) + c * np.cos(ky)

    @property
    def sine(self) -> float:
        return float(self.coefficients[1])

    @property
    def cosine(self) -> float:
        return float(self.coefficients[2])


def _sinc(x):
    """sin(x)/x, 1 at x = 0."""
    x = np.asarray(x, dtype=np.float64)
    return np.sinc(x / np.pi)  # numpy's sinc is sin(πx)/(πx)


def _bin_average_sine_basis(y_lo, y_hi, k):
    """Rows (⟨1⟩, ⟨sin ky⟩, ⟨cos ky⟩) of the bin averages over [y_lo, y_hi].

    ⟨sin ky⟩ = (cos k y_lo − cos k y_hi)/(k w) = sin(k ȳ) sinc(k w/2), likewise for cos.
    """
    centre = 0.5 * (y_lo + y_hi)
    damping = _sinc(0.5 * k * (y_hi - y_lo))
    return np.column_stack([np.ones_like(centre), damping * np.sin(k * centre), damping * np.cos(k * centre)])


def fit_bin_averaged_sine(y_lo, y_hi, v, wavenumber, sigma=None) -> SineFit:
    """Fit v_j = bin average over [y_lo_j, y_hi_j] of c0 + s sin(k y) + c cos(k y), k = wavenumber.

    Weights 1/sigma_j²; without `sigma` unweighted, with the covariance scaled by the residuals.
    """
    y_lo, y_hi, v = _checked_bins(y_lo, y_hi, v, "sine")
    k = _number(wavenumber, "wavenumber")
    return SineFit(*_least_squares(_bin_average_sine_basis(y_lo, y_hi, k), v, sigma), wavenumber=k)


def slowest_relaxation_time(mass_density, ly, viscosity):
    """τ₁ = ρ Ly² / (π² η): decay time of the slowest shear mode sin(π y / Ly) of a slit."""
    return mass_density * ly * ly / (math.pi**2 * viscosity)


def shear_mode_relaxation_time(mass_density, wavenumber, viscosity):
    """τ_k = ρ / (η k²): decay time of a shear mode of wavenumber k (the Kolmogorov transient)."""
    return mass_density / (viscosity * wavenumber * wavenumber)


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
    def slip_length_error(self) -> float:
        """Standard error of the slip length, from that of the wall velocity (the wall's shear
        rate |v'(wall)| is known far better)."""
        b, c = self.fit.coefficients[1:]
        shear = 0.5 * (abs(b) + abs(b + 2.0 * c * self.ly))
        return self.wall_slip_error * abs(self.max_velocity) / shear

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


def _read_profiles(run):
    """(time, v_x[time, bin], bin_edges, attrs) from a run dataset, sample arrays or an array.

    attrs are the dataset's global attributes ({} for the other forms); without time stamps
    times count sampling intervals.
    """
    attrs: Mapping[str, Any] = {}
    y = None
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
        if time.size and time[0] == 0.0:  # the initial state ends no interval: no profile
            profile, time = profile[1:], time[1:]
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
    return time, profile, edges, attrs


def _read_run(run, density, force, scene):
    """(time, v_x[time, bin], bin_edges, number density, force g along x) of a Poiseuille run."""
    if scene is not None:
        density = scene.fluid.density if density is None else density
        force = scene.fluid.force[0] if force is None else force
    time, profile, edges, attrs = _read_profiles(run)
    if density is None and "fluid_density" in attrs:
        density = attrs["fluid_density"]
    if force is None and "fluid_force" in attrs:
        f = np.atleast_1d(attrs["fluid_force"])
        force = f[0]
        if np.any(f[1:] != 0.0):
            raise ViscosityInputError(f"fluid_force = {list(f)}: the analysis wants a force along x only")
    if str(attrs.get("walls", "slit")) != "slit":
        raise ViscosityInputError(f"walls = {attrs['walls']!r}: Poiseuille flow needs walls: slit")
    if density is None:
        raise ViscosityInputError("density is needed (pass density=... or scene=..., or a run dataset)")
    if force is None:
        raise ViscosityInputError("force is needed (pass force=... or scene=..., or a run dataset)")
    return time, profile, edges, _number(density, "density"), _number(force, "force", positive=False)


def _reduced_chi2_of(basis, fit, v, sigma):
    """χ²/dof of a fit (coefficients over `basis`) against the errors sigma; NaN if any is 0."""
    if not np.all(sigma > 0):
        return float("nan")
    residual = (v - basis @ fit.coefficients) / sigma
    return float(residual @ residual) / fit.dof


def _reduced_chi2(fit, y_lo, y_hi, v, sigma):
    return _reduced_chi2_of(_bin_average_basis(y_lo, y_hi), fit, v, sigma)


def _retained(interval_start, profile, discard_time, n_blocks):
    """The samples whose sampling interval began at or after discard_time."""
    keep = interval_start >= discard_time - 1e-9 * max(1.0, abs(discard_time))
    n_kept = int(np.count_nonzero(keep))
    if n_kept < n_blocks:
        raise ViscosityInputError(f"discard_time = {discard_time:.6g} leaves {n_kept} samples, "
                                  f"fewer than n_blocks = {n_blocks}")
    return profile[keep]


def _with_discard(analyse, interval_start, discard_time):
    """analyse(discard) for a given discard time, or for "auto" at DISCARD_RELAXATION_TIMES
    relaxation times of the measured η: a first estimate from the second half of the run,
    then iterated until self-consistent (two or three passes)."""
    if isinstance(discard_time, str):
        if discard_time != "auto":
            raise ViscosityInputError(f"discard_time = {discard_time!r}: a time or 'auto'")
        discard = interval_start[len(interval_start) // 2]
        for _ in range(6):
            result = analyse(discard)
            wanted = DISCARD_RELAXATION_TIMES * result.relaxation_time
            if abs(wanted - discard) <= 0.05 * wanted:
                break
            discard = wanted
        return result
    discard = float(discard_time)
    if not (math.isfinite(discard) and discard >= 0.0):
        raise ViscosityInputError(f"discard_time = {discard_time!r}: must be >= 0")
    return analyse(discard)


def _warn_if_blocks_short(result, tau_name):
    if result.block_duration < MIN_BLOCK_RELAXATION_TIMES * result.relaxation_time:
        warnings.warn(f"blocks of {result.block_duration:.3g} time units are shorter than "
                      f"{MIN_BLOCK_RELAXATION_TIMES:g} {tau_name} = "
                      f"{MIN_BLOCK_RELAXATION_TIMES * result.relaxation_time:.3g}: block means are correlated "
                      "and the error is underestimated; use fewer blocks or a longer run",
                      ShortBlockWarning, stacklevel=3)


def _checked_blocks(n_blocks):
    n_blocks = int(n_blocks)
    if n_blocks < MIN_BLOCKS:
        raise ViscosityInputError(f"n_blocks = {n_blocks}: need at least {MIN_BLOCKS} for an error estimate")
    return n_blocks


def _analyse(time, interval_start, profile, edges, rho, g, discard_time, n_blocks, exclude_wall_bins):
    samples = _retained(interval_start, profile, discard_time, n_blocks)
    ly = edges[-1]
    lo, hi = edges[:-1], edges[1:]
    inner = slice(exclude_wall_bins, len(lo) - exclude_wall_bins)
    blocks = block_means(samples, n_blocks, drop="head")[:, inner]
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
    n_blocks = _checked_blocks(n_blocks)
    mass = _number(mass, "mass")
    time, profile, edges, n, g = _read_run(run, density, force, scene)
    if exclude_wall_bins < 0 or len(edges) - 1 - 2 * exclude_wall_bins < 4:
        raise ViscosityInputError(f"exclude_wall_bins = {exclude_wall_bins} leaves fewer than 4 of "
                                  f"{len(edges) - 1} bins")
    rho = n * mass
    interval_start = time - np.diff(time, prepend=0.0)

    def analyse(discard):
        return _analyse(time, interval_start, profile, edges, rho, g, discard, n_blocks, exclude_wall_bins)

    result = _with_discard(analyse, interval_start, discard_time)
    _warn_if_blocks_short(result, "tau_1")
    return result


# --- Kolmogorov flow ------------------------------------------------------------------------

# The laminar Kolmogorov flow is linearly stable for Re = u/(ν k) below √2 (Meshalkin & Sinai
# 1961); a measurement far below it is safe from the secondary flow.
KOLMOGOROV_CRITICAL_REYNOLDS = math.sqrt(2.0)


@dataclass(frozen=True)
class KolmogorovViscosity:
    """η from the steady profile of Kolmogorov flow, with its block-averaging error."""

    viscosity: float
    viscosity_error: float  # one standard error, from the block values of the amplitude
    velocity_amplitude: float  # u of the mid-step profile u sin(k y) (same sign as the force)
    velocity_amplitude_error: float
    sampled_amplitude: float  # the fitted sine amplitude of the sampled (post-kick) profile
    cosine_amplitude: float  # the fitted cos(k y) amplitude: zero for a flow in phase with the force
    cosine_amplitude_error: float
    drift: float  # the fitted constant: uniform flow of the whole fluid
    fit: SineFit  # fit to the mean sampled profile of the retained samples
    amplitude: float  # A of the force f_x = A sin(k y) per particle
    mode: int
    wavenumber: float  # k = 2π mode / Ly
    ly: float
    mass_density: float
    dt: float  # MPC step; the samples carry the step's kick A h sin(k y)
    discard_time: float
    n_samples: int
    n_blocks: int
    block_duration: float
    relaxation_time: float  # τ_k = ρ/(η k²) from the measured η
    mean_profile: np.ndarray  # the retained samples' mean v_x per bin (as sampled)
    profile_error: np.ndarray  # its standard error per bin (from the blocks)
    reduced_chi2: float  # of the fit against profile_error. Well below 1 is normal (0.01-0.5 seen):
    #                      profile_error holds the slow modes the fit absorbs; ≫ 1: not a sine
    bin_edges: np.ndarray

    @property
    def relative_error(self) -> float:
        return self.viscosity_error / self.viscosity

    @property
    def reynolds_number(self) -> float:
        """Re = u/(ν k), ν = η/ρ; the laminar flow is stable below √2."""
        return abs(self.velocity_amplitude) * self.mass_density / (self.viscosity * self.wavenumber)

    def summary(self) -> str:
        return (f"eta = {self.viscosity:.5g} ± {self.viscosity_error:.2g} "
                f"({100 * self.relative_error:.2f} %), u = {self.velocity_amplitude:.4g} "
                f"(cos part {self.cosine_amplitude:.2g} ± {self.cosine_amplitude_error:.2g}, "
                f"drift {self.drift:.2g}), k = {self.wavenumber:.4g} (Ly = {self.ly:g}, mode {self.mode}), "
                f"Re = {self.reynolds_number:.3g}, chi2/dof = {self.reduced_chi2:.2f}, {self.n_samples} samples "
                f"after t = {self.discard_time:.4g} in {self.n_blocks} blocks of {self.block_duration:.4g} "
                f"(tau_k = {self.relaxation_time:.3g})")


def _read_kolmogorov_run(run, amplitude, mode, density, dt, scene):
    """(time, v_x[time, bin], bin_edges, A, mode, number density, dt) of a Kolmogorov run."""
    if scene is not None:
        if scene.fluid.kolmogorov is None and (amplitude is None or mode is None):
            raise ViscosityInputError("scene has no fluid.kolmogorov forcing")
        if scene.fluid.kolmogorov is not None:
            amplitude = scene.fluid.kolmogorov.amplitude if amplitude is None else amplitude
            mode = scene.fluid.kolmogorov.mode if mode is None else mode
        density = scene.fluid.density if density is None else density
        dt = scene.fluid.dt if dt is None else dt
    time, profile, edges, attrs = _read_profiles(run)
    if attrs:
        if str(attrs.get("walls", "none")) != "none":
            raise ViscosityInputError(f"walls = {attrs['walls']!r}: Kolmogorov flow needs walls: none")
        amplitude = attrs.get("fluid_kolmogorov_amplitude") if amplitude is None else amplitude
        mode = attrs.get("fluid_kolmogorov_mode") if mode is None else mode
        density = attrs.get("fluid_density") if density is None else density
        dt = attrs.get("fluid_dt") if dt is None else dt
    for name, value in (("amplitude", amplitude), ("mode", mode), ("density", density), ("dt", dt)):
        if value is None:
            raise ViscosityInputError(f"{name} is needed (pass {name}=... or scene=..., or a run dataset)")
    amplitude = _number(amplitude, "amplitude", positive=False)
    if isinstance(mode, (bool, np.bool_)) or not float(mode).is_integer() or int(mode) < 1:
        raise ViscosityInputError(f"mode must be a positive integer, got {mode!r}")
    mode = int(mode)
    nbins = len(edges) - 1
    if 2 * mode >= nbins:
        raise ViscosityInputError(f"mode = {mode}: the {nbins} bins of the profile resolve modes < {nbins / 2:g}")
    try:
        dt = float(dt)
    except (TypeError, ValueError) as err:
        raise ViscosityInputError(f"dt must be a number, got {dt!r}") from err
    if not (math.isfinite(dt) and dt >= 0.0):
        raise ViscosityInputError(f"dt must be finite and >= 0 (0: a profile of mid-step velocities), got {dt!r}")
    return time, profile, edges, amplitude, mode, _number(density, "density"), dt


def _analyse_kolmogorov(time, interval_start, profile, edges, rho, amplitude, mode, dt, discard_time, n_blocks):
    samples = _retained(interval_start, profile, discard_time, n_blocks)
    ly = edges[-1]
    lo, hi = edges[:-1], edges[1:]
    k = 2.0 * math.pi * mode / ly
    blocks = block_means(samples, n_blocks, drop="head")
    per_block = samples.shape[0] // n_blocks
    mean = blocks.mean(axis=0)
    fit = fit_bin_averaged_sine(lo, hi, mean, k)
    kick = 0.5 * amplitude * dt  # the sampled velocities carry the step's kick A h sin(k y)
    u = fit.sine - kick
    if not u * amplitude > 0.0:
        raise ViscosityInputError(f"the fitted amplitude (u = {u:.3g}) does not follow the force "
                                  f"A = {amplitude:.3g}: no Kolmogorov flow (is the run long enough?)")
    block_fits = [fit_bin_averaged_sine(lo, hi, blocks[j], k) for j in range(n_blocks)]
    root_k = math.sqrt(n_blocks)
    u_error = np.std([f.sine for f in block_fits], ddof=1) / root_k
    eta = rho * amplitude / (k * k * u)
    block_sigma = blocks.std(axis=0, ddof=1) / root_k
    dt_sample = np.median(np.diff(time)) if time.size > 1 else time[0]
    return KolmogorovViscosity(
        viscosity=float(eta),
        viscosity_error=float(eta * u_error / abs(u)),
        velocity_amplitude=float(u),
        velocity_amplitude_error=float(u_error),
        sampled_amplitude=fit.sine,
        cosine_amplitude=fit.cosine,
        cosine_amplitude_error=float(np.std([f.cosine for f in block_fits], ddof=1) / root_k),
        drift=float(fit.coefficients[0]),
        fit=fit,
        amplitude=amplitude,
        mode=mode,
        wavenumber=k,
        ly=float(ly),
        mass_density=rho,
        dt=dt,
        discard_time=float(discard_time),
        n_samples=per_block * n_blocks,
        n_blocks=n_blocks,
        block_duration=float(per_block * dt_sample),
        relaxation_time=shear_mode_relaxation_time(rho, k, eta),
        mean_profile=mean,
        profile_error=block_sigma,
        reduced_chi2=_reduced_chi2_of(_bin_average_sine_basis(lo, hi, k), fit, mean, block_sigma),
        bin_edges=edges.copy(),
    )


def kolmogorov_viscosity(run, *, amplitude=None, mode=None, density=None, dt=None, scene=None, mass=1.0,
                         discard_time="auto", n_blocks=10) -> KolmogorovViscosity:
    """Measure η from the late-time profile of Kolmogorov flow in a box periodic in y.

    run: a run dataset (``engine.io.read_run(RUN.nc)``: every parameter comes from its
        attributes), ``Runner.sample_arrays()``, or an array of profiles (time, y[, component]).
        Bins are one cell wide from y = 0 to Ly; only v_x is used.
    amplitude, mode: the force f_x = amplitude sin(2π mode y/Ly) per particle (either sign of A).
    density: number density n; mass density ρ = n · mass.
    dt: the MPC step h. The engine samples after the step's kick, so the mid-step amplitude is
        the fitted one minus A h/2; dt = 0 for a profile that needs no such correction.
    scene: an engine Scene supplying amplitude, mode, density and dt that were not passed.
    discard_time: samples whose sampling interval began before this time are dropped; "auto":
        DISCARD_RELAXATION_TIMES τ_k, τ_k = ρ/(η k²) of the measured η (self-consistent).
    n_blocks: blocks for the error; each should last several τ_k (ShortBlockWarning below 2 τ_k).
    """
    n_blocks = _checked_blocks(n_blocks)
    mass = _number(mass, "mass")
    time, profile, edges, amplitude, mode, n, dt = _read_kolmogorov_run(run, amplitude, mode, density, dt, scene)
    rho = n * mass
    interval_start = time - np.diff(time, prepend=0.0)

    def analyse(discard):
        return _analyse_kolmogorov(time, interval_start, profile, edges, rho, amplitude, mode, dt, discard,
                                   n_blocks)

    result = _with_discard(analyse, interval_start, discard_time)
    _warn_if_blocks_short(result, "tau_k")
    return result
