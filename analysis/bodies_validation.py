"""Validation of the engine's embedded spheroids against theory (paper Sec. V, Eqs. 29, 53–58).

Four measurements of the paper's Sec. V (Theers et al. 2016), each a function of the data an
engine run file records (`trace_of_run`, `BodyFrameFlowField.from_run`):

* equipartition of a passive spheroid, ⟨U_α²⟩ = kT/M and ⟨Ω_b,α²⟩ = kT/I_α (Eqs. 53-54):
  `equipartition`;
* its orientation correlation ⟨e(t)·e(0)⟩ = exp(−2 D_R⊥ t) (Eq. 55):
  `orientation_correlation_measured`, `fit_decay_rate`;
* the swimming speed ⟨e·U⟩ of a squirmer against Keller-Wu (Eq. 29): `swim_speed_measured`;
* the φ-averaged flow field around a squirmer in its own frame (Fig. 6) and the paper's
  median relative error Δv = |v_theo − v_sim| / ((|v_theo| + |v_sim|)/2):
  `BodyFrameFlowField`, `flow_field_comparison`.

Statistics. Successive samples are correlated (a body's velocity relaxes in M/ξ, its
orientation in 1/(2 D_R)), so every error bar comes from block averaging
(analysis.statistics.block_mean): the spread of the means of `n_blocks` contiguous blocks,
each much longer than the correlation time.

Momentum constraint. The engine conserves the total momentum of fluid and bodies (zero at
the start), so the body's velocity is not free: in the canonical ensemble with fixed total
momentum, ⟨U_α²⟩ = (kT/M)(1 − M/M_total). In a small box that is a percent; `equipartition`
divides it out. Angular momentum is not conserved in a periodic box: no such factor for Ω.
"""

from __future__ import annotations

import dataclasses
import math
import warnings

import numpy as np

from analysis.statistics import block_mean
from analysis.theory import flow_field, rotational_friction
from engine.flow_field import accumulate_in_body_frame
from engine.geometry import make_geometry, minimum_image
from engine.rigid_body import rotation_matrix

# SRD+a viscosity at the paper's parameters (density 10, 130°, h = 0.02): the paper quotes
# 17.8; an independent Kolmogorov-flow measurement gave 17.59 ± 0.09 (docs/theory.md).
PAPER_VISCOSITY = 17.8
PAPER_VISCOSITY_ERROR = 0.3
# This engine's own value there, 18.49 ± 0.09 (Poiseuille, six runs; docs/records/validation_fluid.md):
# the theory "with the viscosity the engine measures".
ENGINE_VISCOSITY = 18.49


class ValidationInputError(ValueError):
    """Input to a validation measurement is unusable; the message names it and its value."""


# ---------------------------------------------------------------------------
# Recording a run
# ---------------------------------------------------------------------------


@dataclasses.dataclass
class BodyTrace:
    """Samples of every body of a run: arrays (n_samples, n_bodies, 3) and constants.

    `position` is unwrapped (continuous across the periodic box); `omega_body` is the
    angular velocity in the body frame, Ω_b = D Ω_lab.
    """

    time: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    omega_body: np.ndarray
    axis: np.ndarray
    mass: np.ndarray
    inertia: np.ndarray
    fluid_mass: float
    kT: float

    @property
    def total_mass(self):
        return self.fluid_mass + float(self.mass.sum())

    def after(self, t0):
        """The part of the trace from time t0 on (drop the equilibration)."""
        keep = self.time >= t0
        if not np.any(keep):
            raise ValidationInputError(f"no samples after t0 = {t0} (trace ends at {self.time[-1]})")
        return dataclasses.replace(self, time=self.time[keep], position=self.position[keep],
                                   velocity=self.velocity[keep], omega_body=self.omega_body[keep],
                                   axis=self.axis[keep])

    def save(self, path):
        np.savez_compressed(path, **{f.name: getattr(self, f.name) for f in dataclasses.fields(self)})

    @classmethod
    def load(cls, path):
        with np.load(path) as data:
            return cls(**{f.name: (data[f.name] if data[f.name].ndim else float(data[f.name]))
                          for f in dataclasses.fields(cls)})


def body_frame_angular_velocity(sample):
    """Ω_b = D Ω_lab of every body from a `Bodies.sample()` dict, shape (nb, 3)."""
    frames = np.array([rotation_matrix(q) for q in sample["quaternion"]])
    return np.einsum("bij,bj->bi", frames, sample["angular_velocity"])


def trace_of_run(run) -> BodyTrace:
    """The BodyTrace of an engine run file (`python -m engine run`, an xarray Dataset): its
    samples after t = 0, the positions unwrapped from the initial state on. These are the
    arrays, bit for bit, that a Simulation of the run's scene stepped in-process gives for as
    many steps, every run.sample_every (tests/test_squirmer_validation.py)."""
    from engine.io import scene_of_run
    from engine.rigid_body import spheroid_mass_inertia

    scene = scene_of_run(run)
    if not scene.bodies:
        raise ValidationInputError("the run file has no bodies to trace")
    box = np.asarray(scene.box, dtype=np.float64)
    periodic = [True, not scene.has_walls, True]
    position, quaternion = run["position"].values, run["quaternion"].values
    omega_lab = run["angular_velocity"].values
    n = position.shape[0] - 1  # the first sample is the initial state
    unwrapped = position[0].copy()
    out = {"position": np.empty((n,) + unwrapped.shape), "omega_body": np.empty((n,) + unwrapped.shape)}
    for k in range(n):
        # the engine wraps C into the box along periodic axes: undo the jumps
        unwrapped += minimum_image(position[k + 1] - position[k], box, periodic)
        out["position"][k] = unwrapped
        out["omega_body"][k] = body_frame_angular_velocity({"quaternion": quaternion[k + 1],
                                                            "angular_velocity": omega_lab[k + 1]})
    mass_inertia = [spheroid_mass_inertia(b.bz, b.bx, scene.fluid.density) for b in scene.bodies]
    return BodyTrace(time=run["time"].values[1:].copy(), velocity=run["velocity"].values[1:].copy(),
                     axis=run["orientation"].values[1:].copy(),
                     mass=np.array([m for m, _ in mass_inertia]), inertia=np.array([i for _, i in mass_inertia]),
                     fluid_mass=float(run.attrs["fluid_particles"]), kT=float(scene.fluid.kT), **out)


# ---------------------------------------------------------------------------
# 1. Equipartition
# ---------------------------------------------------------------------------


@dataclasses.dataclass
class Equipartition:
    """⟨x²⟩/⟨x²⟩_theory per component (x, y, z in the body frame for Ω, lab for U), ± errors."""

    velocity: np.ndarray
    velocity_error: np.ndarray
    angular: np.ndarray
    angular_error: np.ndarray
    # pooled over equivalent components: (U_x, U_y, U_z), (Ω_b,x, Ω_b,y), Ω_b,z; each (ratio, error)
    pooled: dict = dataclasses.field(default_factory=dict)

    @classmethod
    def combined(cls, results, durations):
        """Independent runs of one body pooled, each weighted by its analysed time `durations`.

        Not by inverse variance: a block error of ⟨x²⟩ grows with the ratio itself, so weighting
        by it would pull the pooled ratio low.
        """
        results = list(results)
        w = np.asarray(durations, dtype=np.float64)
        if len(results) != w.size or w.size == 0 or np.any(~(w > 0)):
            raise ValidationInputError(f"one positive duration per result needed, got {list(w)} "
                                       f"for {len(results)} results")
        w = w / w.sum()

        def mean(values, errors):
            values, errors = np.asarray(values), np.asarray(errors)
            return np.tensordot(w, values, 1), np.sqrt(np.tensordot(w**2, errors**2, 1))

        u, ue = mean([r.velocity for r in results], [r.velocity_error for r in results])
        a, ae = mean([r.angular for r in results], [r.angular_error for r in results])
        pooled = {name: tuple(float(x) for x in mean([r.pooled[name][0] for r in results],
                                                     [r.pooled[name][1] for r in results]))
                  for name in results[0].pooled}
        return cls(u, ue, a, ae, pooled)

    def largest_deviation(self):
        """(name, relative deviation 1 − ratio, its error) of the worst component."""
        ratios = np.concatenate([self.velocity, self.angular])
        errors = np.concatenate([self.velocity_error, self.angular_error])
        names = ["U_x", "U_y", "U_z", "Omega_b,x", "Omega_b,y", "Omega_b,z"]
        i = int(np.argmax(np.abs(1.0 - ratios)))
        return names[i], float(1.0 - ratios[i]), float(errors[i])


def equipartition(trace, n_blocks=20, momentum_constraint=True):
    """Equipartition ratios ⟨U_α²⟩ M/kT' and ⟨Ω_b,α²⟩ I_α/kT of a trace, averaged over bodies.

    kT' = kT (1 − M/M_total) with `momentum_constraint` (see the module docstring).
    """
    M = trace.mass[None, :, None]
    expected_u = trace.kT / M
    if momentum_constraint:
        expected_u = expected_u * (1.0 - M / trace.total_mass)
    u = (trace.velocity**2 / expected_u).mean(axis=1)
    w = (trace.omega_body**2 * trace.inertia[None, :, :] / trace.kT).mean(axis=1)
    u_mean, u_err = block_mean(u, n_blocks)
    w_mean, w_err = block_mean(w, n_blocks)
    pooled = {name: tuple(float(x) for x in block_mean(series, n_blocks)) for name, series in
              (("U", u.mean(axis=1)), ("Omega_perp", w[:, :2].mean(axis=1)), ("Omega_axial", w[:, 2]))}
    return Equipartition(u_mean, u_err, w_mean, w_err, pooled)


# ---------------------------------------------------------------------------
# 2. Orientation correlation
# ---------------------------------------------------------------------------


def orientation_correlation_measured(axis, max_lag):
    """⟨e(t)·e(0)⟩ for lags 0..max_lag (in samples), averaged over time origins and bodies.

    axis: (n_samples, n_bodies, 3) unit vectors. Computed by FFT (Wiener-Khinchin) per body
    and component, normalised by the number of origins at each lag.
    """
    return _autocorrelation(axis, max_lag).sum(axis=2).mean(axis=1)


def _autocorrelation(series, max_lag):
    """⟨x(0) x(t)⟩ over all time origins for lags 0..max_lag, per body and component:
    series (n_samples, n_bodies, k) -> (max_lag + 1, n_bodies, k), by FFT (Wiener-Khinchin)."""
    series = np.asarray(series, dtype=np.float64)
    n = series.shape[0]
    max_lag = int(max_lag)
    if not 0 < max_lag < n:
        raise ValidationInputError(f"max_lag = {max_lag} must lie in (0, {n}) samples")
    size = 1 << int(math.ceil(math.log2(2 * n)))
    spectrum = np.fft.rfft(series, n=size, axis=0)
    products = np.fft.irfft(spectrum * np.conj(spectrum), n=size, axis=0)[: max_lag + 1]
    return products / (n - np.arange(max_lag + 1))[:, None, None]


def _log_slope_through_origin(t, c):
    return -float(np.sum(t * np.log(c)) / np.sum(t * t))


def fit_decay_rate(axis, dt_sample, max_lag, n_blocks=8):
    """Decay rate k of ⟨e(t)·e(0)⟩ ≈ exp(−k t) over lags 1..max_lag, with a block error.

    k comes from a least-squares fit of ln C(t) = −k t (through C(0) = 1) to the whole
    trace; its error from the spread of the same fit over `n_blocks` contiguous parts.
    Theory: k = 2 D_R⊥ = 2 kT/ξ⊥. Returns (k, error, lags t, C(t)).
    """
    correlation = orientation_correlation_measured(axis, max_lag)
    t = np.arange(max_lag + 1) * dt_sample
    if np.any(correlation[1:] <= 0):
        raise ValidationInputError(f"C(t) reaches zero before max_lag = {max_lag}: choose a shorter lag")
    rate = _log_slope_through_origin(t[1:], correlation[1:])
    length = axis.shape[0] // n_blocks
    if length <= 2 * max_lag:
        raise ValidationInputError(f"blocks of {length} samples are too short for max_lag = {max_lag}")
    rates = []
    for k in range(n_blocks):
        part = orientation_correlation_measured(axis[k * length:(k + 1) * length], max_lag)
        rates.append(_log_slope_through_origin(t[1:], np.clip(part[1:], 1e-12, None)))
    return rate, float(np.std(rates, ddof=1) / math.sqrt(n_blocks)), t, correlation


def running_rotational_diffusion(omega_body, dt_sample, max_lag):
    """Green-Kubo D⊥(t) = ∫0^t ⟨Ω⊥(0) Ω⊥(s)⟩ ds for lags 0..max_lag (in samples).

    omega_body: (n_samples, n_bodies, 3) body-frame angular velocities; ⊥ = the body x and y
    axes (averaged: the frame spins about its axis, which mixes them). The plateau of D⊥(t) is
    D_R⊥ of Eq. 55 and `fit_decay_rate` sees its running mean; where D⊥(t) still moves, so
    does a fitted rate. Autocorrelations by FFT over all time origins, trapezoidal integral.
    """
    acf = _autocorrelation(np.asarray(omega_body)[:, :, :2], max_lag).mean(axis=(1, 2))
    return np.concatenate([[0.0], np.cumsum(0.5 * (acf[1:] + acf[:-1])) * dt_sample])


def rotational_decay_rate_theory(bz, bx, eta, kT=1.0):
    """2 D_R⊥ = 2 kT/ξ⊥ (Eq. 55)."""
    return 2.0 * kT / float(rotational_friction(bz, bx, eta)[1])


# ---------------------------------------------------------------------------
# 3. Swimming speed
# ---------------------------------------------------------------------------


def swim_speed_measured(trace, n_blocks=20):
    """⟨e·U⟩ averaged over bodies and time, with its block error: (mean, error)."""
    along = np.einsum("tbk,tbk->tb", trace.axis, trace.velocity).mean(axis=1)
    mean, error = block_mean(along, n_blocks)
    return float(mean), float(error)


# ---------------------------------------------------------------------------
# 4. Flow field in the body frame
# ---------------------------------------------------------------------------


class BodyFrameFlowField:
    """Running φ-average of the fluid velocity around one body, on a (ρ, z) grid of its frame.

    ρ = distance from the body axis, z along it; bins of side `spacing` cover
    ρ ∈ [0, rho_max), z ∈ [−z_max, z_max). The velocity is the lab-frame fluid velocity
    with components taken along the body's axes at that instant: v_ρ (radial), v_z (axial).
    Sums are kept per block of `block_samples` samples, so that the error of the mean
    comes from the spread of block means.
    """

    def __init__(self, rho_max, z_max, spacing=0.5, block_samples=50):
        for name, value in (("rho_max", rho_max), ("z_max", z_max), ("spacing", spacing)):
            if not (np.isfinite(value) and value > 0):
                raise ValidationInputError(f"{name} must be a positive number, got {value!r}")
        self.spacing = float(spacing)
        self.n_rho = int(round(rho_max / spacing))
        self.n_z = int(round(2 * z_max / spacing))
        self.z_min = -0.5 * self.n_z * self.spacing
        self.block_samples = int(block_samples)
        self.rho_edges = np.arange(self.n_rho + 1) * self.spacing
        self.z_edges = self.z_min + np.arange(self.n_z + 1) * self.spacing
        self.blocks = []  # per block: sums (3, n_rho, n_z): count, v_rho, v_z
        self._current = np.zeros((3, self.n_rho, self.n_z))
        self._in_block = 0
        self.samples = 0

    @property
    def rho(self):
        return 0.5 * (self.rho_edges[1:] + self.rho_edges[:-1])

    @property
    def z(self):
        return 0.5 * (self.z_edges[1:] + self.z_edges[:-1])

    def add(self, x, v, centre, frame, box):
        """Accumulate one snapshot: fluid x, v (N, 3) in a periodic box (a side or three),
        body centre (3,), D (lab -> body); the engine's sampler (engine.flow_field) does the
        binning."""
        state = np.empty((6, len(x)))
        state[0:3], state[3:6] = np.asarray(x, dtype=np.float64).T, np.asarray(v, dtype=np.float64).T
        geom = make_geometry(np.broadcast_to(np.asarray(box, dtype=np.float64), (3,)), walls=False)
        accumulate_in_body_frame(state, np.asarray(centre, dtype=np.float64), np.asarray(frame, dtype=np.float64),
                                 geom, self.spacing, self.z_min, self._current)
        self.samples += 1
        self._in_block += 1
        if self._in_block == self.block_samples:
            self.blocks.append(self._current)
            self._current = np.zeros_like(self._current)
            self._in_block = 0

    @classmethod
    def from_run(cls, run):
        """The field a run recorded (its scene's run.flow_field): the run file's complete
        blocks (variables flow_count, flow_v_rho_sum, flow_v_z_sum)."""
        from engine.io import scene_of_run

        flow = scene_of_run(run).run.flow_field
        if flow is None:
            raise ValidationInputError("the run recorded no flow field (its scene has no run.flow_field)")
        field = cls(flow.extent, flow.extent, flow.spacing, flow.block_samples)
        sums = np.stack([run[name].values for name in ("flow_count", "flow_v_rho_sum", "flow_v_z_sum")], axis=1)
        field.blocks = list(sums)
        field.samples = len(field.blocks) * field.block_samples
        return field

    def mean(self):
        """(v_rho, v_z, their standard errors, particle counts), each (n_rho, n_z).

        Bins that no particle visited are NaN. Errors need at least two complete blocks.
        """
        if not self.blocks:
            raise ValidationInputError(f"no complete block of {self.block_samples} samples yet "
                                       f"({self.samples} samples)")
        blocks = np.array(self.blocks)
        total = blocks.sum(axis=0)
        with np.errstate(invalid="ignore", divide="ignore"):
            mean = total[1:] / total[0]
            per_block = blocks[:, 1:] / blocks[:, :1]
        nb = blocks.shape[0]
        error = np.full_like(mean, np.nan)
        if nb > 1:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)  # bins empty in some blocks
                error = np.nanstd(per_block, axis=0, ddof=1) / math.sqrt(nb)
        return mean[0], mean[1], error[0], error[1], total[0]

    @classmethod
    def combined(cls, fields):
        """One field holding the blocks of several runs on the same grid (an ensemble average)."""
        fields = list(fields)
        first = fields[0]
        for f in fields[1:]:
            if not (np.array_equal(f.rho_edges, first.rho_edges) and np.array_equal(f.z_edges, first.z_edges)):
                raise ValidationInputError("flow fields on different grids cannot be combined")
        out = cls(first.rho_edges[-1], -first.z_edges[0], first.spacing, first.block_samples)
        out.blocks = [b for f in fields for b in f.blocks]
        out.samples = sum(f.samples for f in fields)
        return out

    def coarsened(self, factor):
        """The same data on bins `factor` times larger (z trimmed symmetrically to fit)."""
        factor = int(factor)
        if factor < 1 or factor > min(self.n_rho, self.n_z):
            raise ValidationInputError(f"factor must lie in [1, {min(self.n_rho, self.n_z)}], got {factor}")
        n_rho, n_z = self.n_rho // factor, self.n_z // factor
        trim = (self.n_z - n_z * factor) // 2
        coarse = BodyFrameFlowField(n_rho * factor * self.spacing, 0.5 * n_z * factor * self.spacing,
                                    factor * self.spacing, self.block_samples)
        for block in self.blocks:
            part = block[:, :n_rho * factor, trim:trim + n_z * factor]
            coarse.blocks.append(part.reshape(3, n_rho, factor, n_z, factor).sum(axis=(2, 4)))
        coarse.samples = self.samples
        return coarse

    def save(self, path, **attrs):
        np.savez_compressed(path, blocks=np.array(self.blocks), rho_edges=self.rho_edges,
                            z_edges=self.z_edges, spacing=self.spacing, block_samples=self.block_samples,
                            **attrs)

    @classmethod
    def load(cls, path):
        with np.load(path) as data:
            edges_r, edges_z = data["rho_edges"], data["z_edges"]
            field = cls(edges_r[-1], -edges_z[0], float(data["spacing"]), int(data["block_samples"]))
            field.blocks = list(data["blocks"])
            field.samples = len(field.blocks) * field.block_samples
        return field


def relative_error(v_theory, v_simulation):
    """The paper's Δv = |v_theo − v_sim| / ((|v_theo| + |v_sim|)/2) (Fig. 6 caption)."""
    v_theory = np.asarray(v_theory, dtype=np.float64)
    v_simulation = np.asarray(v_simulation, dtype=np.float64)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.abs(v_theory - v_simulation) / (0.5 * (np.abs(v_theory) + np.abs(v_simulation)))


def theory_on_grid(field, bz, bx, B1, B2):
    """Lab-frame theory (v_rho, v_z) at the bin centres of a BodyFrameFlowField; NaN inside."""
    rho, z = np.meshgrid(field.rho, field.z, indexing="ij")
    points = np.stack([rho, np.zeros_like(rho), z], axis=-1)
    v = flow_field(points, bz, bx, B1, B2, frame="lab")
    return v[..., 0], v[..., 2]


def bins_outside(field, bz, bx, gap=0.0, window=None):
    """Mask of bins lying entirely outside the body grown by `gap` (all four corners out).

    `window = (rho_max, z_max)` keeps only bins inside |z| < z_max, ρ < rho_max.
    """
    r = field.rho_edges
    zz = field.z_edges
    outside = np.ones((field.n_rho, field.n_z), dtype=bool)
    for dr in (0, 1):
        for dz in (0, 1):
            rc = r[dr:dr + field.n_rho][:, None]
            zc = zz[dz:dz + field.n_z][None, :]
            outside &= (rc / (bx + gap)) ** 2 + (zc / (bz + gap)) ** 2 >= 1.0
    if window is not None:
        rho_max, z_max = window
        outside &= (r[1:][:, None] <= rho_max + 1e-12) & (np.abs(field.z)[None, :] + 0.5 * field.spacing
                                                          <= z_max + 1e-12)
    return outside


@dataclasses.dataclass
class FlowFieldComparison:
    """Median relative errors of a measured flow field against theory over chosen bins."""

    median_error_rho: float
    median_error_z: float
    median_error: float  # over both components of all bins
    median_statistical_error: float  # median of (standard error / |v_sim|)
    amplitude: float  # least-squares A in v_sim ≈ A v_theo over the bins (1 for a perfect field)
    amplitude_error: float  # its standard error, from the spread of A over blocks
    chi2_per_bin: float  # mean of ((v_sim − v_theo)/σ)² over bins and components; ≈ 1 if only noise
    n_bins: int
    gap: float
    window: tuple


def flow_field_comparison(field, bz, bx, B1, B2, gap=0.5, window=None):
    """Compare a BodyFrameFlowField with the lab-frame theory on bins outside the body.

    Bins: all four corners outside the spheroid grown by `gap` (cells), inside `window`
    (ρ_max, z_max; default 2 bz × 2 bz). Δv (the paper's measure) per component and bin;
    the medians over bins are returned, with the median statistical relative error.
    """
    window = window or (2.0 * bz, 2.0 * bz)
    v_rho, v_z, e_rho, e_z, _ = field.mean()
    t_rho, t_z = theory_on_grid(field, bz, bx, B1, B2)
    mask = bins_outside(field, bz, bx, gap, window) & np.isfinite(v_rho) & np.isfinite(t_rho)
    if not np.any(mask):
        raise ValidationInputError(f"no grid bins outside the body within window = {window}")
    d_rho = relative_error(t_rho[mask], v_rho[mask])
    d_z = relative_error(t_z[mask], v_z[mask])
    with np.errstate(invalid="ignore", divide="ignore"):
        stat = np.concatenate([e_rho[mask] / np.abs(v_rho[mask]), e_z[mask] / np.abs(v_z[mask])])
    theory = np.concatenate([t_rho[mask], t_z[mask]])

    def amplitude_of(v_r, v_z):
        measured = np.concatenate([v_r[mask], v_z[mask]])
        ok = np.isfinite(measured)
        return float(np.sum(measured[ok] * theory[ok]) / np.sum(theory[ok] ** 2))

    amplitude = amplitude_of(v_rho, v_z)
    with np.errstate(invalid="ignore", divide="ignore"):
        per_block = [amplitude_of(b[1] / b[0], b[2] / b[0]) for b in field.blocks]
        pulls = np.concatenate([(v_rho - t_rho)[mask] / e_rho[mask], (v_z - t_z)[mask] / e_z[mask]])
    amplitude_error = float(np.std(per_block, ddof=1) / math.sqrt(len(per_block))) if len(per_block) > 1 else math.nan
    return FlowFieldComparison(float(np.nanmedian(d_rho)), float(np.nanmedian(d_z)),
                               float(np.nanmedian(np.concatenate([d_rho, d_z]))),
                               float(np.nanmedian(stat)), amplitude, amplitude_error,
                               float(np.nanmean(pulls**2)), int(mask.sum()), float(gap), tuple(window))
