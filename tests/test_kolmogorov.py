"""Kolmogorov flow: the scene key, the force in streaming, and the viscosity from the profile.

Fast tests: the scene key and its errors; one streaming step against the flight formula; the
sine fit on synthetic profiles (exact bin averages, noise of known size, an exponential
transient); bad input; a short smoke run of the engine.

Slow tests (``python -m pytest -m slow tests/test_kolmogorov.py``): η of plain SRD and of
SRD+a at the paper's parameters (density 10, 130°, dt 0.02). Numbers: docs/records/validation_fluid.md.

Sizing a run (MPC units, m = a = kT = 1). The fit projects the profile onto sin(k y), so its
noise is the thermal fluctuation of that one shear mode: variance 2kT/(ρV) per sample,
correlation time τ_k = ρ/(η k²). P particle-steps of length h therefore measure the velocity
amplitude u, and η, to a relative error of about sqrt(4 kT τ_k/(P h u²)).
"""

import math

import numba
import numpy as np
import pytest
from scipy.signal import lfilter

from analysis.theory import srd_viscosity
from analysis.viscosity import (
    ShortBlockWarning,
    ViscosityInputError,
    fit_bin_averaged_sine,
    kolmogorov_viscosity,
    shear_mode_relaxation_time,
)
from engine.io import scene_attrs
from engine.runner import Runner
from engine.scene import SceneError, scene_from_dict
from engine.simulation import Simulation

KOLMOGOROV = {"box": [6, 12, 6], "walls": "none", "run": {"steps": 10, "sample_every": 10},
              "fluid": {"kolmogorov": {"amplitude": 0.01, "mode": 2}}}


def kolmogorov_scene(**changes):
    data = {**KOLMOGOROV, **{k: v for k, v in changes.items() if k != "fluid"}}
    data["fluid"] = {**KOLMOGOROV["fluid"], **changes.get("fluid", {})}
    return scene_from_dict(data)


# --- the scene key ----------------------------------------------------------------------------


class TestScene:
    def test_key_is_read_with_its_default_mode(self):
        s = kolmogorov_scene(fluid={"kolmogorov": {"amplitude": -0.02}})
        assert (s.fluid.kolmogorov.amplitude, s.fluid.kolmogorov.mode) == (-0.02, 1)
        assert s.fluid.kolmogorov.wavenumber(12.0) == pytest.approx(2.0 * math.pi / 12.0)

    def test_absent_or_empty_means_none_and_keeps_the_normalised_dict(self):
        plain = scene_from_dict({"box": [6, 12, 6], "run": {"steps": 10, "sample_every": 10}})
        empty = kolmogorov_scene(fluid={"kolmogorov": None})
        assert plain.fluid.kolmogorov is None and empty == plain
        # scenes without the key keep their normalised form, hence their fingerprints
        assert "kolmogorov" not in plain.to_dict()["fluid"]
        assert scene_attrs(plain)["fluid_kolmogorov_amplitude"] == 0.0 and scene_attrs(plain)["fluid_kolmogorov_mode"] == 0

    def test_round_trip_and_attributes(self):
        import yaml

        s = kolmogorov_scene()
        assert s.to_dict()["fluid"]["kolmogorov"] == {"amplitude": 0.01, "mode": 2}
        assert scene_from_dict(yaml.safe_load(s.to_yaml())) == s
        assert s.fingerprint() != kolmogorov_scene(fluid={"kolmogorov": {"amplitude": 0.01, "mode": 1}}).fingerprint()
        attrs = scene_attrs(s)
        assert attrs["fluid_kolmogorov_amplitude"] == 0.01 and attrs["fluid_kolmogorov_mode"] == 2

    def test_may_be_combined_with_a_constant_force(self):
        with pytest.warns(UserWarning, match="accelerates without bound"):  # the constant force's own warning
            s = kolmogorov_scene(fluid={"force": [0.001, 0.0, 0.0]})
        assert s.fluid.force[0] == 0.001 and s.fluid.kolmogorov.mode == 2

    @pytest.mark.parametrize("changes, message", [
        ({"walls": "slit"}, 'fluid.kolmogorov = {"amplitude": 0.01, "mode": 2} with walls: slit: '
                            "Kolmogorov forcing needs a periodic y direction"),
        ({"fluid": {"kolmogorov": {"amplitude": 0.01, "mode": 0}}}, "fluid.kolmogorov.mode = 0: must be >= 1"),
        ({"fluid": {"kolmogorov": {"amplitude": 0.01, "mode": 1.5}}}, "fluid.kolmogorov.mode = 1.5: must be an integer"),
        ({"fluid": {"kolmogorov": {"amplitude": float("nan")}}}, "fluid.kolmogorov.amplitude = nan: must be a finite"),
        ({"fluid": {"kolmogorov": {"amplitude": "0.1"}}}, "fluid.kolmogorov.amplitude = '0.1': must be a number"),
        ({"fluid": {"kolmogorov": {"mode": 1}}}, "missing required key 'fluid.kolmogorov.amplitude'"),
        ({"fluid": {"kolmogorov": {"amplitude": 0.01, "wavelength": 6}}}, "unknown key 'fluid.kolmogorov.wavelength'"),
        ({"fluid": {"kolmogorov": 0.01}}, "fluid.kolmogorov = 0.01: must be a mapping or empty"),
    ])
    def test_bad_key_names_itself(self, changes, message):
        with pytest.raises(SceneError) as err:
            kolmogorov_scene(**changes)
        assert message in str(err.value)

    def test_component_is_named(self):
        assert "kolmogorov force" in Simulation(kolmogorov_scene()).components
        plain = Simulation(scene_from_dict({"box": [6, 12, 6], "run": {"steps": 10, "sample_every": 10}}))
        assert "kolmogorov force" not in plain.components


# --- the force in the streaming step ---------------------------------------------------------------


def stream_once(sim):
    """The flight of one step without the collision or the sort that follow it: row i of the
    state stays particle i (a white-box call of the fluid pass)."""
    sim._run_pass(sim.grid_shift, collide=False, stream=True, sample=False)
    sim.binning.counts[:] = 0


@pytest.mark.filterwarnings("ignore:fluid.force = .* accelerates without bound")  # one step only
class TestStreaming:
    def test_one_flight_follows_the_formula(self):
        """r += v h + f h²/2, v += f h with f_x = g + A sin(k y) at the start-of-step y."""
        sim = Simulation(kolmogorov_scene(fluid={"force": [0.003, 0.0, -0.002], "dt": 0.1,
                                                 "kolmogorov": {"amplitude": 0.5, "mode": 2}}))
        x0, v0 = sim.x.copy(), sim.v.copy()
        h, ly = sim.dt, sim.box[1]
        stream_once(sim)
        fx = 0.003 + 0.5 * np.sin(2.0 * math.pi * 2 * x0[:, 1] / ly)
        f = np.column_stack([fx, np.zeros_like(fx), np.full_like(fx, -0.002)])
        np.testing.assert_allclose(sim.v, v0 + f * h, rtol=0, atol=1e-15)
        moved = sim.x - (x0 + v0 * h + 0.5 * f * h * h)
        moved -= sim.box * np.round(moved / sim.box)  # positions are kept periodic
        np.testing.assert_allclose(moved, 0.0, rtol=0, atol=1e-12)


# --- the fit on synthetic profiles --------------------------------------------------------------


def bin_averaged_sine(u, k, ly, drift=0.0):
    """Exact bin averages over [j, j+1] of drift + u sin(k y): u (cos kj − cos k(j+1))/k + drift."""
    lo = np.arange(ly, dtype=float)
    return u * (np.cos(k * lo) - np.cos(k * (lo + 1.0))) / k + drift


ETA, RHO, LY, MODE, DT = 4.0, 5.0, 16, 1, 0.1
K = 2.0 * math.pi * MODE / LY
AMPLITUDE = 0.01
U = RHO * AMPLITUDE / (ETA * K * K)  # 0.081


def synthetic_samples(rng, nsamples=400, noise=0.01, correlation=0.0, drift=0.0, dt=DT):
    """Sampled profiles: the exact bin averages of the mid-step flow plus the kick A h/2, and
    Gaussian noise of standard deviation `noise`, AR(1) in time with `correlation`, per bin."""
    mean = bin_averaged_sine(U + 0.5 * AMPLITUDE * dt, K, LY, drift)
    innovation = noise * math.sqrt(1.0 - correlation**2) * rng.standard_normal((nsamples, LY))
    innovation[0] /= math.sqrt(1.0 - correlation**2)  # start in the stationary state
    eps = lfilter([1.0], [1.0, -correlation], innovation, axis=0)
    return {"time": np.arange(1, nsamples + 1, dtype=float), "velocity_profile": mean + eps}


def measure(samples, **kwargs):
    parameters = dict(amplitude=AMPLITUDE, mode=MODE, density=RHO, dt=DT, discard_time=0.0)
    return kolmogorov_viscosity(samples, **{**parameters, **kwargs})


class TestFit:
    def test_bin_averaged_basis_is_exact(self):
        lo = np.arange(LY, dtype=float)
        k = 2.0 * math.pi * 3 / LY
        v = bin_averaged_sine(0.07, k, LY, drift=0.01) + 0.02 * (np.sin(k * (lo + 1)) - np.sin(k * lo)) / k
        fit = fit_bin_averaged_sine(lo, lo + 1.0, v, k)
        np.testing.assert_allclose(fit.coefficients, [0.01, 0.07, 0.02], rtol=1e-12, atol=1e-15)

    def test_centre_values_would_be_biased_by_the_sinc_factor(self):
        """The reason for the bin-average basis: a sine fitted to the bin centres comes out
        smaller by sin(k/2)/(k/2) (0.994 at Ly = 16, 0.974 at Ly = 8): η too large by as much."""
        v = bin_averaged_sine(0.05, K, LY)
        centre = np.arange(LY) + 0.5
        naive = 2.0 / LY * np.sum(v * np.sin(K * centre))
        assert naive / 0.05 == pytest.approx(math.sin(K / 2) / (K / 2), rel=1e-12)

    def test_noise_free_profiles_give_the_exact_viscosity(self):
        result = measure(synthetic_samples(np.random.default_rng(0), noise=0.0, drift=0.003))
        assert result.viscosity == pytest.approx(ETA, rel=1e-12)
        assert result.velocity_amplitude == pytest.approx(U, rel=1e-12)
        assert result.sampled_amplitude == pytest.approx(U + 0.5 * AMPLITUDE * DT, rel=1e-12)
        assert result.drift == pytest.approx(0.003, rel=1e-9)
        assert abs(result.cosine_amplitude) < 1e-14 and result.viscosity_error < 1e-12
        assert result.relaxation_time == pytest.approx(RHO / (ETA * K * K), rel=1e-12)

    def test_the_kick_correction_is_h_over_two_tau(self):
        """Ignoring the kick A h/2 in the sampled profile would read η low by h/(2 τ_k)."""
        samples = synthetic_samples(np.random.default_rng(0), noise=0.0)
        uncorrected = measure(samples, dt=0.0)
        tau = shear_mode_relaxation_time(RHO, K, ETA)
        assert uncorrected.viscosity / ETA == pytest.approx(1.0 / (1.0 + DT / (2.0 * tau)), rel=1e-12)

    def test_recovers_eta_within_its_quoted_error(self):
        noise, nsamples = 0.01, 400
        result = measure(synthetic_samples(np.random.default_rng(1), noise=noise, nsamples=nsamples))
        # white noise of known size: the sine amplitude of an orthogonal projection has
        # sigma_u = noise / sqrt(nsamples · Σ_j basis_j²) with basis_j = sinc(k/2) sin(k ȳ_j)
        damping = math.sin(K / 2) / (K / 2)
        exact_error = ETA * noise / math.sqrt(nsamples * damping**2 * LY / 2.0) / U
        assert 0.5 * exact_error < result.viscosity_error < 1.6 * exact_error  # 9 dof: ±24 % scatter
        assert abs(result.viscosity - ETA) < 3.0 * exact_error

    @pytest.mark.parametrize("correlation", [0.0, 0.8])
    def test_quoted_errors_cover_the_scatter(self, correlation):
        """(η − η_true)/σ_quoted over 300 noise realisations has the spread of Student's t with
        K − 1 = 9 degrees of freedom (std 1.13), also for noise correlated over ~9 samples."""
        rng = np.random.default_rng(2)
        pulls = []
        for _ in range(300):
            r = measure(synthetic_samples(rng, nsamples=2000, correlation=correlation))
            pulls.append((r.viscosity - ETA) / r.viscosity_error)
        assert 0.95 < np.std(pulls) < 1.35  # the std of 300 such pulls scatters by ±0.06
        assert abs(np.mean(pulls)) < 0.2  # standard error of the mean 0.065

    def test_transient_is_discarded_automatically(self):
        """From rest the mode grows like 1 − exp(−t/τ_k): with the automatic discard (8 τ_k of
        the measured η) the remnant is 3e-4; without it η reads high."""
        tau = shear_mode_relaxation_time(RHO, K, ETA)  # 8.1
        time = np.arange(1, 801, dtype=float) * 0.5
        steady = bin_averaged_sine(U + 0.5 * AMPLITUDE * DT, K, LY)
        profiles = steady * (1.0 - np.exp(-time / tau))[:, None]
        profiles += 1e-4 * np.random.default_rng(4).standard_normal(profiles.shape)
        samples = {"time": time, "velocity_profile": profiles}
        result = measure(samples, discard_time="auto")
        assert result.discard_time == pytest.approx(8.0 * tau, rel=0.05)
        assert result.viscosity == pytest.approx(ETA, rel=2e-3)
        assert measure(samples).viscosity > 1.015 * ETA  # tau_k/T = 2 % of the run still growing

    def test_short_blocks_warn(self):
        with pytest.warns(ShortBlockWarning, match="tau_k"):
            measure(synthetic_samples(np.random.default_rng(5), nsamples=100))  # blocks of 10 < 2 τ_k = 16

    def test_force_along_minus_x(self):
        samples = synthetic_samples(np.random.default_rng(6), noise=1e-4)
        flipped = {"time": samples["time"], "velocity_profile": -samples["velocity_profile"]}
        result = measure(flipped, amplitude=-AMPLITUDE)
        assert result.velocity_amplitude == pytest.approx(-U, rel=1e-3)
        assert result.viscosity == pytest.approx(ETA, rel=1e-3)


class TestBadInput:
    @pytest.fixture
    def samples(self):
        return synthetic_samples(np.random.default_rng(7), nsamples=200)

    @pytest.mark.parametrize("kwargs, match", [
        ({"amplitude": 0.0}, "amplitude must be finite and non-zero"),
        ({"amplitude": float("inf")}, "amplitude"),
        ({"mode": 0}, "mode must be a positive integer, got 0"),
        ({"mode": 1.5}, "mode must be a positive integer, got 1.5"),
        ({"mode": 8}, "mode = 8: the 16 bins of the profile resolve modes < 8"),
        ({"density": -5.0}, "density must be finite and > 0"),
        ({"dt": -0.1}, "dt must be finite and >= 0"),
        ({"dt": "short"}, "dt must be a number"),
        ({"amplitude": None}, "amplitude is needed"),
        ({"mode": None}, "mode is needed"),
        ({"density": None}, "density is needed"),
        ({"dt": None}, "dt is needed"),
        ({"n_blocks": 3}, "n_blocks = 3"),
        ({"discard_time": 250.0}, "discard_time = 250 leaves 0 samples"),
        ({"discard_time": "soon"}, "discard_time = 'soon'"),
        ({"mass": -1.0}, "mass"),
    ])
    def test_bad_parameters_name_themselves(self, samples, kwargs, match):
        with pytest.raises(ViscosityInputError, match=match):
            measure(samples, **kwargs)

    def test_a_profile_against_the_force(self, samples):
        with pytest.raises(ViscosityInputError, match="does not follow the force"):
            measure(samples, amplitude=-AMPLITUDE)

    def test_scene_without_the_key(self, samples):
        plain = scene_from_dict({"box": [6, 16, 6], "run": {"steps": 10, "sample_every": 10}})
        with pytest.raises(ViscosityInputError, match="scene has no fluid.kolmogorov"):
            kolmogorov_viscosity(samples, scene=plain)


# --- an engine run ------------------------------------------------------------------------------

# Smoke run: plain SRD, density 5, 130°, dt 0.1 (η = 3.96 by the formula) in an 8 × 8 × 8 box,
# mode 1, A = 0.049 for u ≈ 0.1 (Re = u/(ν k) ≈ 0.16, far below √2), 3000 steps. τ_k = 2.0, so
# the noise estimate of the module docstring gives 3.3 % on η (measured: 3.0-4.0 % in three
# seeds). 15 % is 4 σ; the wavelength is only 8 cells, where MPC's η(k) may sit a few per cent
# below η(0) (about −2 % seen: 3.85, 3.76, 3.99 for seeds 1-3).
SMOKE = {"box": [8, 8, 8], "walls": "none",
         "fluid": {"density": 5, "collision": "srd", "angle": 130, "dt": 0.1, "thermostat": "mbs",
                   "kolmogorov": {"amplitude": 0.049, "mode": 1}},
         "run": {"steps": 3000, "sample_every": 10, "seed": 3}}


@pytest.fixture(scope="module")
def smoke_run():
    threads = numba.get_num_threads()
    numba.set_num_threads(1)  # 2560 particles: one work chunk, a second thread only costs
    try:
        scene = scene_from_dict(SMOKE)
        runner = Runner(scene)
        runner.run(progress=False)
        return scene, runner
    finally:
        numba.set_num_threads(threads)


def test_smoke_kolmogorov(smoke_run, tmp_path):
    scene, runner = smoke_run
    result = kolmogorov_viscosity(runner.sample_arrays(), scene=scene)
    expected = srd_viscosity(5, 130, 0.1)
    print("smoke:", result.summary(), f"| SRD theory {expected:.4g}")
    assert result.velocity_amplitude > 0.0  # along the force
    assert abs(result.cosine_amplitude) < 4.0 * result.cosine_amplitude_error + 1e-3  # in phase
    assert result.relative_error < 0.07
    assert result.reynolds_number < 0.5
    assert result.viscosity == pytest.approx(expected, rel=0.15)

    from engine.io import read_run  # the same numbers from the run file

    path = tmp_path / "run.nc"
    runner.write(path)
    from_file = kolmogorov_viscosity(read_run(path))
    assert from_file.viscosity == pytest.approx(result.viscosity, rel=1e-12)
    assert from_file.viscosity_error == pytest.approx(result.viscosity_error, rel=1e-12)


# --- slow validations at the paper's parameters -------------------------------------------------

# Box 16 × 16 × 16 (40 960 particles), mode 1 (wavelength 16 cells), u ≈ 0.05, density 10, 130°,
# dt 0.02, MBS thermostat, seed 11 (the benchmark's runs use seed 1). Lengths from the estimate
# of the module docstring: SRD τ_k = 1.6, 0.6 % in 90 000 steps; SRD+a τ_k = 3.6, 0.8 % in
# 110 000 steps. studies/viscosity_kolmogorov.py has the longer runs and Ly = 32.
SLOW = {"srd": (0.031742, 90_000), "srd+a": (0.013879, 110_000)}
POISEUILLE_SRD_A = 18.49  # ± 0.09, this engine's slit runs (docs/records/validation_fluid.md)
INDEPENDENT_KOLMOGOROV = {"srd": 40.3, "srd+a": 17.59}  # docs/theory.md, reference values
_slow_runs = {}


def measured(collision):
    if collision not in _slow_runs:
        amplitude, steps = SLOW[collision]
        scene = scene_from_dict({
            "box": [16, 16, 16], "walls": "none",
            "fluid": {"density": 10, "collision": collision, "angle": 130, "dt": 0.02, "thermostat": "mbs",
                      "kolmogorov": {"amplitude": amplitude, "mode": 1}},
            "run": {"steps": steps, "sample_every": 50, "seed": 11},
        })
        runner = Runner(scene)
        runner.run(progress=False)
        _slow_runs[collision] = (scene, runner, kolmogorov_viscosity(runner.sample_arrays(), scene=scene))
        print(f"\n{collision}: {_slow_runs[collision][2].summary()}")
    return _slow_runs[collision]


@pytest.mark.slow
def test_srd_kolmogorov_viscosity_against_kikuchi_tuzel():
    """The formula is a molecular-chaos approximation; at the paper's short mean free path
    (0.02 a) the real fluid is about 2 % less viscous: an independent Kolmogorov simulation
    found 40.3 ± 0.2, and the benchmark's runs (seed 1) 40.35 ± 0.21 at Ly = 16. So: within
    3 % of the formula (as the Poiseuille test), and within 3 combined σ of 40.3."""
    _, _, result = measured("srd")
    expected = srd_viscosity(10, 130, 0.02)
    independent = INDEPENDENT_KOLMOGOROV["srd"]
    print(f"SRD: eta = {result.viscosity:.4g} ± {result.viscosity_error:.2g}, formula {expected:.4g} "
          f"({100 * (result.viscosity / expected - 1):+.2f} %), independent Kolmogorov {independent}")
    assert result.relative_error < 0.01
    assert abs(result.velocity_amplitude) < 0.06 and result.reynolds_number < 0.1
    assert result.viscosity == pytest.approx(expected, rel=0.03)
    assert abs(result.viscosity - independent) < 3.0 * math.hypot(result.viscosity_error, 0.2)


@pytest.mark.slow
def test_srd_a_kolmogorov_viscosity_is_the_poiseuille_one():
    """Without walls, SRD+a at the paper's parameters is as viscous as in the slit: within 3 % of
    this engine's Poiseuille value 18.49 ± 0.09, and clearly above the independent Kolmogorov
    value 17.59 ± 0.09 (more than 2 combined σ; the benchmark's runs: 18.29 ± 0.10 at Ly = 16),
    i.e. the +4-5 % against 17.59 is the collision rule's, not the walls'."""
    _, _, result = measured("srd+a")
    independent = INDEPENDENT_KOLMOGOROV["srd+a"]
    print(f"SRD+a: eta = {result.viscosity:.4g} ± {result.viscosity_error:.2g}: "
          f"{100 * (result.viscosity / POISEUILLE_SRD_A - 1):+.2f} % against Poiseuille {POISEUILLE_SRD_A}, "
          f"{100 * (result.viscosity / independent - 1):+.2f} % against the independent {independent}, "
          f"{100 * (result.viscosity / 17.8 - 1):+.2f} % against the paper's 17.8")
    assert result.relative_error < 0.01
    assert abs(result.velocity_amplitude) < 0.06 and result.reynolds_number < 0.1
    assert result.viscosity == pytest.approx(POISEUILLE_SRD_A, rel=0.03)
    assert result.viscosity - independent > 2.0 * math.hypot(result.viscosity_error, 0.09)
