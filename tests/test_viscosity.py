"""Viscosity of the MPC fluid from Poiseuille flow in a slit (analysis.viscosity).

Fast tests: the fit on synthetic parabolas with noise of known size (including
time-correlated noise, which is what block averaging is for), bad input, a short smoke
run of the engine, and the thermostat in a driven slit.

Slow tests (``python -m pytest -m slow tests/test_viscosity.py``): η of plain SRD at three
parameter sets against the Kikuchi/Tüzel formula, η of SRD+a against the paper's 17.8,
the no-slip condition, and the temperature. Numbers and run times: docs/records/validation_fluid.md.

Choosing a run (all in MPC units, m = a = kT = 1). The profile's noise is dominated by the
slowest shear mode of the slit, sin(π y/Ly): its amplitude has variance 2kT/(ρV) (V the box
volume) and relaxes in τ₁ = ρ Ly²/(π² η), so a run of length T measures v_max to a relative
error of about sqrt(2kT/(ρV) · 2τ₁/T) / v_max. The force is chosen for v_max ≈ 0.11
(Mach v_max/sqrt(5kT/3m) ≈ 0.085), the length for ≈ 1 % on η, and the first 8 τ₁ (the
transient from rest) are discarded.
"""

import math
import os

import numba
import numpy as np
import pytest
from scipy.signal import lfilter

from analysis.viscosity import (
    ShortBlockWarning,
    ViscosityInputError,
    fit_bin_averaged_parabola,
    poiseuille_viscosity,
    slowest_relaxation_time,
)
from engine.runner import Runner
from engine.scene import scene_from_dict

try:
    from analysis.theory import srd_viscosity
except ImportError:  # the plain-SRD formula of analysis/theory/fluid.py (docs/theory.md)
    def srd_viscosity(density, angle, dt, kT=1.0, mass=1.0, cell=1.0):
        alpha = math.radians(angle)
        n = density * cell**3
        f = n - 1.0 + math.exp(-n)
        kinetic = 0.5 * density * kT * dt * (5.0 * n / (f * (2.0 - math.cos(alpha) - math.cos(2.0 * alpha))) - 1.0)
        return kinetic + mass * (1.0 - math.cos(alpha)) * f / (18.0 * cell * dt)

SOUND_SPEED = math.sqrt(5.0 / 3.0)  # ideal gas, kT = m = 1
PAPER_SRD_A_VISCOSITY = 17.8  # Theers et al. 2016 at density 10, 130°, dt 0.02 (paper Sec. III)


# --- synthetic profiles --------------------------------------------------------------------


def bin_averaged_parabola(eta, rho, g, ly, slip=0.0):
    """Exact bin averages over [k, k+1] of v(y) = ρ g y (Ly − y)/(2η) + slip."""
    lo = np.arange(ly, dtype=float)
    hi = lo + 1.0
    k = rho * g / (2.0 * eta)
    # ∫ y(Ly − y) dy = Ly y²/2 − y³/3
    integral = k * ((ly * hi**2 / 2 - hi**3 / 3) - (ly * lo**2 / 2 - lo**3 / 3))
    return integral + slip


def synthetic_samples(rng, eta=4.0, rho=5.0, g=0.01, ly=10, nsamples=400, noise=0.01, correlation=0.0,
                      slip=0.0):
    """Profiles (time, y) = the exact bin averages + Gaussian noise of standard deviation `noise`,
    AR(1)-correlated in time with coefficient `correlation` (each bin independently)."""
    mean = bin_averaged_parabola(eta, rho, g, ly, slip)
    innovation = noise * math.sqrt(1.0 - correlation**2) * rng.standard_normal((nsamples, ly))
    innovation[0] *= 1.0 / math.sqrt(1.0 - correlation**2)  # start in the stationary state
    eps = lfilter([1.0], [1.0, -correlation], innovation, axis=0)  # eps_t = r eps_{t-1} + innovation_t
    return {"time": np.arange(1, nsamples + 1, dtype=float), "velocity_profile": mean + eps}


class TestFit:
    def test_bin_averaged_basis_is_exact_for_a_parabola(self):
        y_lo = np.arange(8.0)
        v = bin_averaged_parabola(eta=3.0, rho=2.0, g=0.1, ly=8, slip=0.01)
        fit = fit_bin_averaged_parabola(y_lo, y_lo + 1.0, v)
        a, b, c = fit.coefficients
        k = 2.0 * 0.1 / (2.0 * 3.0)
        np.testing.assert_allclose([a, b, c], [0.01, k * 8.0, -k], rtol=1e-12, atol=1e-14)
        assert fit.vertex == pytest.approx(4.0, rel=1e-12)
        assert fit.extremum == pytest.approx(0.01 + k * 16.0, rel=1e-12)

    def test_centre_values_would_be_biased(self):
        """The reason for the bin-average basis: a parabola fitted to centre values is off by c/12
        (the bin mean of y² exceeds the centre's square by 1/12)."""
        v = bin_averaged_parabola(eta=3.0, rho=2.0, g=0.1, ly=8)
        y = np.arange(8.0) + 0.5
        c, b, a = np.polyfit(y, v, 2)
        assert a == pytest.approx(c / 12.0, rel=1e-9)  # a spurious wall velocity c/12 at y = 0

    def test_noise_free_profiles_give_the_exact_viscosity(self):
        samples = synthetic_samples(np.random.default_rng(0), noise=0.0, nsamples=400)
        result = poiseuille_viscosity(samples, density=5.0, force=0.01, discard_time=0.0)
        assert result.viscosity == pytest.approx(4.0, rel=1e-12)
        assert result.viscosity_error == pytest.approx(0.0, abs=1e-12)
        assert result.wall_slip == pytest.approx(0.0, abs=1e-12)

    def test_recovers_eta_within_its_quoted_error(self):
        noise, nsamples, ly = 0.01, 400, 10
        result = poiseuille_viscosity(synthetic_samples(np.random.default_rng(1), noise=noise, nsamples=nsamples),
                                      density=5.0, force=0.01, discard_time=0.0)
        # the error least squares gives for white noise of known size (unit weights are right
        # here: every bin has the same noise): sigma_c = noise/sqrt(nsamples) sqrt((A^T A)^-1_cc)
        lo = np.arange(ly, dtype=float)
        basis = np.column_stack([np.ones(ly), lo + 0.5, (lo + 0.5) ** 2 + 1.0 / 12.0])
        sigma_c = noise / math.sqrt(nsamples) * math.sqrt(np.linalg.inv(basis.T @ basis)[2, 2])
        exact_error = 4.0 * sigma_c / abs(result.fit.coefficients[2])
        # the block estimate (K - 1 = 9 degrees of freedom) scatters by ~24 % about it
        assert 0.5 * exact_error < result.viscosity_error < 1.6 * exact_error
        assert abs(result.viscosity - 4.0) < 3.0 * exact_error

    @pytest.mark.parametrize("correlation", [0.0, 0.8])
    def test_quoted_errors_cover_the_scatter(self, correlation):
        """Over many noise realisations, (η − η_true)/σ_quoted has the spread of Student's t
        with K − 1 = 9 degrees of freedom (std sqrt(9/7) = 1.13), also for noise correlated
        over ~9 samples (blocks of 200 samples are then nearly independent; an error from
        the sample-to-sample scatter alone would be 3 times too small)."""
        rng = np.random.default_rng(2)
        pulls = []
        for _ in range(300):
            samples = synthetic_samples(rng, correlation=correlation, nsamples=2000)
            r = poiseuille_viscosity(samples, density=5.0, force=0.01, discard_time=0.0)
            pulls.append((r.viscosity - 4.0) / r.viscosity_error)
        pulls = np.array(pulls)
        # std of the sample std of 300 t_9 pulls ≈ 1.13 · 0.05: a window of about ±3 of it
        assert 0.95 < np.std(pulls) < 1.35
        assert abs(np.mean(pulls)) < 0.2  # standard error of the mean: 1.13/sqrt(300) = 0.065

    def test_wall_slip_of_a_slipping_profile(self):
        rho, g, eta, ly, slip = 5.0, 0.01, 4.0, 10, 0.005
        v_max = rho * g * ly**2 / (8.0 * eta) + slip
        samples = synthetic_samples(np.random.default_rng(3), slip=slip, noise=0.002)
        result = poiseuille_viscosity(samples, density=rho, force=g, discard_time=0.0)
        assert result.wall_slip == pytest.approx(slip / v_max, abs=4.0 * result.wall_slip_error)
        assert result.wall_slip_error < 0.002
        assert result.vertex == pytest.approx(5.0, abs=4.0 * result.vertex_error)
        # a slip changes a, not c: eta is unaffected
        assert result.viscosity == pytest.approx(eta, abs=3.0 * result.viscosity_error)
        # slip length b = v_wall / v'(wall), v'(0) = rho g Ly / (2 eta): 0.08 here
        b = slip / (rho * g * ly / (2.0 * eta))
        assert result.slip_length == pytest.approx(b, abs=4.0 * result.slip_length_error)
        assert 0.0 < result.slip_length_error < 0.02

    def test_force_along_minus_x(self):
        """The sign of the force is carried through: v_max < 0, eta and the slip as for +x."""
        samples = synthetic_samples(np.random.default_rng(7), g=-0.01, slip=-0.002, noise=2e-4)
        result = poiseuille_viscosity(samples, density=5.0, force=-0.01, discard_time=0.0)
        # noise 2e-4 per bin and sample: standard errors 0.006 % on eta, 0.3 % on the slip
        assert result.viscosity == pytest.approx(4.0, rel=1e-3)
        assert result.max_velocity == pytest.approx(-0.1583, rel=1e-3)
        assert result.wall_slip == pytest.approx(0.002 / 0.1583, rel=0.03)
        # b = v_wall / |v'(wall)| = 0.002 / (rho g Ly / 2 eta) = 0.002 / 0.0625
        assert result.slip_length == pytest.approx(0.032, rel=0.03)

    def test_transient_is_discarded_automatically(self):
        """A profile that relaxes from rest like exp(−t/τ₁) in its slowest mode: with the
        automatic discard (8 τ₁ of the measured η) the remnant of the transient is 3e-4."""
        rho, g, eta, ly = 5.0, 0.01, 4.0, 10
        tau = slowest_relaxation_time(rho, ly, eta)  # 12.7
        time = np.arange(1, 801, dtype=float) * 0.5  # 400 time units, sample interval 0.5
        steady = bin_averaged_parabola(eta, rho, g, ly)
        mode = np.sin(np.pi * (np.arange(ly) + 0.5) / ly)
        amplitude = steady @ mode / (mode @ mode)
        profiles = steady - amplitude * np.exp(-time / tau)[:, None] * mode
        profiles = profiles + 1e-4 * np.random.default_rng(4).standard_normal(profiles.shape)
        samples = {"time": time, "velocity_profile": profiles}
        result = poiseuille_viscosity(samples, density=rho, force=g)
        assert result.discard_time == pytest.approx(8.0 * tau, rel=0.05)
        assert result.viscosity == pytest.approx(eta, rel=2e-3)
        biased = poiseuille_viscosity(samples, density=rho, force=g, discard_time=0.0)
        # the part still accelerating looks more viscous: by about tau_1/T = 3 %
        assert biased.viscosity > 1.02 * eta

    def test_short_blocks_warn(self):
        samples = synthetic_samples(np.random.default_rng(5), nsamples=40)
        with pytest.warns(ShortBlockWarning, match="tau_1"):
            # tau_1 = 12.7 sampling intervals, blocks of 4 intervals
            poiseuille_viscosity(samples, density=5.0, force=0.01, discard_time=0.0)


class TestBadInput:
    @pytest.fixture
    def samples(self):
        return synthetic_samples(np.random.default_rng(6), nsamples=100)

    @pytest.mark.parametrize("kwargs, match", [
        ({"density": -1.0, "force": 0.01}, "density"),
        ({"density": 5.0, "force": 0.0}, "force must be finite and non-zero"),
        ({"density": 5.0, "force": float("nan")}, "force"),
        ({"density": 5.0}, "force is needed"),
        ({"force": 0.01}, "density is needed"),
        ({"density": 5.0, "force": 0.01, "n_blocks": 2}, "n_blocks = 2"),
        ({"density": 5.0, "force": 0.01, "discard_time": 99.5}, "discard_time = 99.5"),
        ({"density": 5.0, "force": 0.01, "discard_time": -1.0}, "discard_time"),
        ({"density": 5.0, "force": 0.01, "discard_time": "later"}, "discard_time = 'later'"),
        ({"density": 5.0, "force": 0.01, "exclude_wall_bins": 4}, "exclude_wall_bins = 4"),
        ({"density": 5.0, "force": 0.01, "mass": 0.0}, "mass"),
    ])
    def test_bad_parameters_name_themselves(self, samples, kwargs, match):
        with pytest.raises(ViscosityInputError, match=match):
            poiseuille_viscosity(samples, **kwargs)

    def test_bad_profiles(self, samples):
        with pytest.raises(ViscosityInputError, match="shape"):
            poiseuille_viscosity(np.zeros(10), density=5.0, force=0.01)
        with pytest.raises(ViscosityInputError, match="time must increase"):
            poiseuille_viscosity({"time": np.ones(100), "velocity_profile": samples["velocity_profile"]},
                                 density=5.0, force=0.01)
        with pytest.raises(ViscosityInputError, match="does not bulge along the force"):
            flipped = {"time": samples["time"], "velocity_profile": -samples["velocity_profile"]}
            poiseuille_viscosity(flipped, density=5.0, force=0.01, discard_time=0.0)

    def test_is_a_value_error(self):
        assert issubclass(ViscosityInputError, ValueError)


# --- engine runs ---------------------------------------------------------------------------


def slit_scene(box, collision, density, angle, dt, force, steps, sample_every, seed=11, record=("fluid",)):
    return scene_from_dict({
        "box": list(box), "walls": "slit",
        "fluid": {"density": density, "collision": collision, "angle": angle, "dt": dt,
                  "kT": 1.0, "thermostat": "mbs", "force": [force, 0.0, 0.0]},
        "run": {"steps": steps, "seed": seed, "sample_every": sample_every, "record": list(record)},
    })


def run_slit(scene):
    runner = Runner(scene)
    runner.run(progress=False)
    return runner


# Smoke run: plain SRD, density 5, 130°, dt 0.1 (η = 3.96) in an 8 × 6 × 8 slit, 5000 steps.
# τ₁ = 4.6, v_max = ρ g Ly²/(8η) = 0.091 (plus the wall slip); the noise estimate of the module
# docstring gives 5 % on η for the 460 time units after the transient (1.1/sqrt(T), V = 384;
# measured errors run up to 1.4 times the estimate): 30 % is 4-6 σ, with room for the wall and
# discretisation effects of a slit only 6 cells wide.
SMOKE = dict(box=(8, 6, 8), collision="srd", density=5, angle=130, dt=0.1, force=0.016, steps=5000,
             sample_every=10)


@pytest.fixture(scope="module")
def smoke_run():
    # 1920 particles are one work chunk: a second thread has nothing to do, and on a shared
    # machine waking it costs more than the whole step (5 times slower seen)
    threads = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        scene = slit_scene(**SMOKE)
        return scene, run_slit(scene)
    finally:
        numba.set_num_threads(threads)


def test_smoke_poiseuille(smoke_run, tmp_path):
    scene, runner = smoke_run
    result = poiseuille_viscosity(runner.sample_arrays(), scene=scene)
    expected = srd_viscosity(5, 130, 0.1)
    print("smoke:", result.summary(), f"| SRD theory {expected:.4g}")
    late = runner.sample_arrays()["velocity_profile"][len(runner.samples["time"]) // 2:, :, 0].mean(axis=0)
    assert np.all(late[2:4] > 0.5 * result.max_velocity)  # positive in the middle
    # symmetric: the fitted maximum lies at Ly/2 (the noise moves it by ~0.05 here)
    assert abs(result.vertex - 3.0) < 0.25
    assert result.max_velocity < 0.1 * SOUND_SPEED
    assert result.viscosity == pytest.approx(expected, rel=0.30)
    assert result.relative_error < 0.10

    # the same numbers from the run file
    from engine.io import read_run
    path = tmp_path / "run.nc"
    runner.write(path)
    from_file = poiseuille_viscosity(read_run(path))
    assert from_file.viscosity == pytest.approx(result.viscosity, rel=1e-12)
    assert from_file.viscosity_error == pytest.approx(result.viscosity_error, rel=1e-12)


def test_thermostat_holds_kT_in_driven_slit(smoke_run):
    """Viscous heating is removed cell by cell: the sampled temperature (500 samples, each
    from ~2000 particles: 1.9 % noise per sample, 0.09 % for the mean) stays at kT = 1."""
    _, runner = smoke_run
    temperature = runner.sample_arrays()["temperature"]
    assert len(temperature) == 500
    assert np.mean(temperature) == pytest.approx(1.0, abs=0.005)


# --- slow validations ------------------------------------------------------------------------

# name: (collision, density, angle, dt, force g, steps, sample_every); box 10 × 10 × 10, seed 11.
# Forces give v_max ≈ 0.11; run lengths give ≈ 1 % statistical error on η (module docstring),
# the paper's SRD parameters 0.75 % (the formula is expected ~2 % high there, see below).
CASES = {
    "srd_n10_a130_dt0.02": ("srd", 10, 130, 0.02, 0.036, 120000, 50),  # 0.75 %: formula vs 40.3
    "srd_n5_a130_dt0.1": ("srd", 5, 130, 0.1, 0.007, 90000, 10),
    "srd_n10_a120_dt0.1": ("srd", 10, 120, 0.1, 0.007, 45000, 10),
    "srda_n10_a130_dt0.02": ("srd+a", 10, 130, 0.02, 0.016, 100000, 50),
}
SRD_CASES = [name for name in CASES if CASES[name][0] == "srd"]

_runs = {}


def measured(name):
    """Run a case once per session: (scene, runner, PoiseuilleViscosity, kinetic temperatures).

    With the environment variable VISCOSITY_RUN_DIR set, each run is also written there as
    NAME.nc (for re-analysis: ``poiseuille_viscosity(engine.io.read_run(path))``).
    """
    if name not in _runs:
        collision, density, angle, dt, force, steps, every = CASES[name]
        # the kinetic temperature about the flow (run.record), independent of the thermostat's estimator
        scene = slit_scene((10, 10, 10), collision, density, angle, dt, force, steps, every,
                           record=("fluid", "kinetic_temperature"))
        runner = run_slit(scene)
        if os.environ.get("VISCOSITY_RUN_DIR"):
            runner.write(os.path.join(os.environ["VISCOSITY_RUN_DIR"], f"{name}.nc"))
        result = poiseuille_viscosity(runner.sample_arrays(), scene=scene)
        _runs[name] = (scene, runner, result, runner.sample_arrays()["kinetic_temperature"])
        print(f"\n{name}: {result.summary()}")
    return _runs[name]


@pytest.mark.slow
@pytest.mark.parametrize("name", SRD_CASES)
def test_srd_viscosity_matches_kikuchi_tuzel(name):
    """The formula is a molecular-chaos approximation: at dt = 0.02 an independent Kolmogorov
    measurement found 40.3 ± 0.2 against its 41.17 (2 % low), so 3 % is not generous there."""
    scene, _, result, _ = measured(name)
    fl = scene.fluid
    expected = srd_viscosity(fl.density, fl.angle, fl.dt)
    print(f"{name}: eta = {result.viscosity:.4g} ± {result.viscosity_error:.2g}, theory {expected:.4g}, "
          f"deviation {100 * (result.viscosity / expected - 1):+.2f} %")
    assert result.relative_error < 0.015  # the run resolves a 3 % deviation
    assert result.max_velocity < 0.1 * SOUND_SPEED
    assert result.viscosity == pytest.approx(expected, rel=0.03)


@pytest.mark.slow
@pytest.mark.xfail(strict=False, reason=(
    "the engine's SRD+a is 3.9 % more viscous than the paper's 17.8: 18.49 ± 0.09 from six runs "
    "(Ly = 10 and 20, two seeds, two engine revisions); single runs land at +2.9 ... +5.7 %. "
    "docs/records/validation_fluid.md"))
def test_srd_a_viscosity_matches_paper():
    """17.8 is the paper's number (an independent Kolmogorov measurement: 17.59 ± 0.09; a
    mean-field estimate: 18.5)."""
    _, _, result, _ = measured("srda_n10_a130_dt0.02")
    print(f"SRD+a: eta = {result.viscosity:.4g} ± {result.viscosity_error:.2g}, paper {PAPER_SRD_A_VISCOSITY}, "
          f"deviation {100 * (result.viscosity / PAPER_SRD_A_VISCOSITY - 1):+.2f} %")
    assert result.relative_error < 0.015
    assert result.max_velocity < 0.1 * SOUND_SPEED
    assert result.viscosity == pytest.approx(PAPER_SRD_A_VISCOSITY, rel=0.03)


# The walls slip: bounce-back plus zero-mean ghosts has a slip length b = v_wall / |v'(wall)| of a
# fraction of a cell (HOOMD-blue's slit shows the same). Measured by this engine for each case
# (seed 11, 2026-12-17, docs/records/validation_fluid.md): (b, its standard error), in cells.
SLIP_LENGTH = {
    "srd_n10_a130_dt0.02": (0.217, 0.010),
    "srd_n5_a130_dt0.1": (0.149, 0.015),
    "srd_n10_a120_dt0.1": (0.165, 0.014),
    "srda_n10_a130_dt0.02": (0.142, 0.011),
}


@pytest.mark.slow
@pytest.mark.parametrize("name", list(CASES))
def test_slip_length_is_the_documented_one(name):
    """The wall's slip length per parameter set: within four combined standard errors of its
    documented value, and between 0 and 0.3 cells (broken ghosts or bounce-back slip far more;
    a wall that sticks too hard would give b < 0). Poiseuille theory then holds with the
    effective width Ly + 2b: v_max = rho g (Ly + 2b)^2 / (8 eta) to first order in b."""
    _, _, result, _ = measured(name)
    b, error = result.slip_length, result.slip_length_error
    documented, documented_error = SLIP_LENGTH[name]
    print(f"{name}: slip length {b:.3f} ± {error:.3f} a (documented {documented} ± {documented_error})")
    assert 0.0 <= b <= 0.3
    assert abs(b - documented) < 4.0 * math.hypot(error, documented_error)
    rho, g = result.mass_density, abs(result.force)
    effective = rho * g * (result.ly + 2.0 * b) ** 2 / (8.0 * result.viscosity)
    assert abs(result.max_velocity) == pytest.approx(effective, rel=0.01)


@pytest.mark.slow
@pytest.mark.parametrize("name", list(CASES))
def test_wall_slip_is_symmetric_and_small(name):
    """Whatever the slip, both walls must show the same, and the slip length b = v_wall/|v'(wall)|
    must stay a fraction of a cell (a wall whose ghosts or bounce-back were broken would slip
    by far more)."""
    _, _, result, _ = measured(name)
    v0, v1 = result.wall_velocity
    spread = result.wall_slip_error * result.max_velocity
    print(f"{name}: wall velocities {v0:.4g}, {v1:.4g} (± {spread:.2g}), slip length {result.slip_length:.3f} a")
    assert abs(v0 - v1) < 4.0 * math.sqrt(2.0) * spread
    assert abs(result.slip_length) < 0.4


@pytest.mark.slow
@pytest.mark.parametrize("name", ["srd_n10_a130_dt0.02", "srda_n10_a130_dt0.02"])
def test_thermostat_holds_kT_in_poiseuille_run(name):
    _, runner, _, kinetic = measured(name)
    sampled = runner.sample_arrays()["temperature"]
    print(f"{name}: <T> sampled {np.mean(sampled):.5f} ± {np.std(sampled) / math.sqrt(len(sampled)):.1g}, "
          f"kinetic {np.mean(kinetic):.5f} ± {np.std(kinetic) / math.sqrt(len(kinetic)):.1g}")
    assert np.mean(sampled) == pytest.approx(1.0, abs=0.005)
    # 2000 samples or more of 10 000 particles: 0.8 % noise each, < 0.1 % for the mean
    assert np.mean(kinetic) == pytest.approx(1.0, abs=0.005)
