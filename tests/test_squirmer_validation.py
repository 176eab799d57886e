"""Validation of the engine's spheroids against theory (analysis.bodies_validation).

Fast tests check each measurement on synthetic data with a known answer, and run the
engine briefly (a small body in a small box) as a smoke test of every measurement.
The `slow` tests are the physics validations (minutes each; docs/records/validation_bodies.md):

    python -m pytest tests/test_squirmer_validation.py -q -m slow
"""

import functools
import math
import warnings

import numpy as np
import pytest

from analysis import bodies_validation as bv
from analysis.theory import flow_field, swim_speed

# ---------------------------------------------------------------------------
# helpers
# ---------------------------------------------------------------------------


def _scene(box, bz, bx, steps, seed=1, B1=0.0, beta=0.0, orientation=(0.0, 0.0, 1.0), sample_every=None,
           flow_field=None):
    """One body at the centre of a periodic box; with `sample_every`, a run that records the
    body only (run.record), and with `flow_field` (the run.flow_field keys) its flow field."""
    from engine.scene import scene_from_dict

    L = box
    run = {"steps": steps, "seed": seed, "sample_every": steps}
    if sample_every is not None:
        run |= {"sample_every": sample_every, "record": ["bodies"]}
    if flow_field is not None:
        run["flow_field"] = flow_field
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # bodies with bx < 3 warn: resolution is what we test
        return scene_from_dict({
            "box": [L, L, L], "walls": "none",
            "fluid": {"density": 10, "collision": "srd+a", "angle": 130, "dt": 0.02, "thermostat": "mbs"},
            "run": run,
            "bodies": [{"bz": bz, "bx": bx, "B1": B1, "beta": beta, "position": [L / 2] * 3,
                        "orientation": list(orientation)}]})


def _run_file(scene):
    """The run file of `scene`, made as `python -m engine run` makes it (the engine's Runner,
    one thread: on a loaded 2-core machine one thread is the faster), read back."""
    import tempfile

    import numba

    from engine import io
    from engine.runner import Runner

    numba.set_num_threads(1)
    runner = Runner(scene, threads=1)
    runner.run(progress=False)
    with tempfile.TemporaryDirectory() as folder:
        runner.write(f"{folder}/run.nc")
        return io.read_run(f"{folder}/run.nc")


def _trace(*args, sample_every=1, **kwargs):
    """The body's trace of a run of `_scene(*args, **kwargs)` recorded every `sample_every` steps."""
    return bv.trace_of_run(_run_file(_scene(*args, sample_every=sample_every, **kwargs)))


def _ar1(rng, n, components, correlation):
    """Unit-variance AR(1) series (n, components) with lag-1 correlation `correlation`."""
    from scipy.signal import lfilter

    noise = rng.standard_normal((n, components)) * math.sqrt(1 - correlation**2)
    noise[0] /= math.sqrt(1 - correlation**2)  # start in the stationary state
    return lfilter([1.0], [1.0, -correlation], noise, axis=0)


def _synthetic_trace(rng, n, mass, inertia, kT=1.0, correlation=0.9):
    velocity = _ar1(rng, n, 3, correlation) * np.sqrt(kT / mass)
    omega = _ar1(rng, n, 3, correlation) * np.sqrt(kT / np.asarray(inertia))
    axis = np.tile([0.0, 0.0, 1.0], (n, 1))
    return bv.BodyTrace(time=np.arange(n) * 0.02, position=np.zeros((n, 1, 3)), velocity=velocity[:, None],
                        omega_body=omega[:, None], axis=axis[:, None], mass=np.array([mass]),
                        inertia=np.array([inertia], dtype=float), fluid_mass=1e12, kT=kT)


def _diffusing_axes(rng, n, bodies, rate, dt):
    """Axes under rotational diffusion with ⟨e(t)·e(0)⟩ = exp(−rate t) (rate = 2 D_R)."""
    d_rot = rate / 2.0
    e = np.tile([0.0, 0.0, 1.0], (bodies, 1))
    out = np.empty((n, bodies, 3))
    for i in range(n):
        out[i] = e
        kick = rng.standard_normal((bodies, 3)) * math.sqrt(2 * d_rot * dt)
        e = e + np.cross(kick, e)
        e /= np.linalg.norm(e, axis=1, keepdims=True)
    return out


# ---------------------------------------------------------------------------
# equipartition, orientation correlation, swim speed on synthetic data
# ---------------------------------------------------------------------------


def test_equipartition_of_maxwellian_samples_is_one_within_its_error():
    rng = np.random.default_rng(3)
    trace = _synthetic_trace(rng, 40_000, mass=670.0, inertia=(2680.0, 2680.0, 1072.0), kT=1.3)
    eq = bv.equipartition(trace, n_blocks=20)
    for ratio, error in ((eq.velocity, eq.velocity_error), (eq.angular, eq.angular_error)):
        assert np.all(error > 0) and np.all(error < 0.05)
        assert np.all(np.abs(ratio - 1) < 4 * error)


def test_equipartition_divides_out_the_momentum_constraint():
    rng = np.random.default_rng(4)
    trace = _synthetic_trace(rng, 20_000, mass=100.0, inertia=(1.0, 1.0, 1.0))
    trace.fluid_mass = 100.0  # M/M_total = 1/2: the constrained variance is half kT/M
    trace.velocity *= math.sqrt(0.5)
    assert np.allclose(bv.equipartition(trace).velocity, 1.0, atol=0.1)
    assert np.allclose(bv.equipartition(trace, momentum_constraint=False).velocity, 0.5, atol=0.05)


def test_equipartition_of_runs_combined_by_their_analysed_time():
    def run(ratio, error):
        return bv.Equipartition(np.full(3, ratio), np.full(3, error), np.full(3, ratio), np.full(3, error),
                                {"U": (ratio, error), "Omega_perp": (ratio, error), "Omega_axial": (ratio, error)})

    both = bv.Equipartition.combined([run(1.06, 0.02), run(1.00, 0.01)], durations=[1000.0, 3000.0])
    assert np.allclose(both.velocity, 1.015) and np.allclose(both.angular, 1.015)
    assert np.allclose(both.angular_error, math.hypot(0.25 * 0.02, 0.75 * 0.01))
    assert both.pooled["Omega_axial"] == pytest.approx((1.015, math.hypot(0.005, 0.0075)))
    with pytest.raises(bv.ValidationInputError, match="positive duration"):
        bv.Equipartition.combined([run(1.0, 0.01)], durations=[0.0])
    with pytest.raises(bv.ValidationInputError, match="one positive duration per result"):
        bv.Equipartition.combined([run(1.0, 0.01), run(1.0, 0.01)], durations=[1.0])


def test_largest_deviation_names_the_worst_component():
    eq = bv.Equipartition(np.array([1.0, 0.99, 1.01]), np.full(3, 0.01),
                          np.array([0.98, 1.0, 0.9]), np.full(3, 0.02))
    name, deviation, error = eq.largest_deviation()
    assert name == "Omega_b,z" and deviation == pytest.approx(0.1) and error == 0.02


def test_orientation_correlation_of_rotational_diffusion_decays_at_its_rate():
    rng = np.random.default_rng(11)
    rate, dt = 0.05, 0.5
    axes = _diffusing_axes(rng, 8000, 4, rate, dt)
    c = bv.orientation_correlation_measured(axes, 10)
    assert c[0] == pytest.approx(1.0)
    fitted, error, t, _ = bv.fit_decay_rate(axes, dt, max_lag=40, n_blocks=8)
    assert 0 < error < 0.1 * rate
    assert abs(fitted - rate) < 4 * error + 0.02 * rate  # 2 %: the discrete kicks' bias


def test_running_rotational_diffusion_reaches_the_integral_of_the_autocorrelation():
    rng = np.random.default_rng(17)
    rho, dt, inertia = 0.9, 0.1, 50.0
    trace = _synthetic_trace(rng, 200_000, mass=100.0, inertia=(inertia, inertia, 2 * inertia), correlation=rho)
    d = bv.running_rotational_diffusion(trace.omega_body, dt, 200)
    # AR(1) of variance kT/I: the trapezoidal integral of rho^k is dt (1 + rho) / (2 (1 - rho))
    expected = (1.0 / inertia) * dt * (1 + rho) / (2 * (1 - rho))
    assert d[0] == 0.0 and d[1] == pytest.approx(0.5 * dt * (1 + rho) / inertia, rel=0.05)
    assert d[-1] == pytest.approx(expected, rel=0.05)
    with pytest.raises(bv.ValidationInputError, match="max_lag"):
        bv.running_rotational_diffusion(trace.omega_body, dt, 200_000)


def test_orientation_correlation_rejects_bad_lags():
    axes = np.tile([0.0, 0.0, 1.0], (100, 1, 1))
    with pytest.raises(bv.ValidationInputError, match="max_lag = 100"):
        bv.orientation_correlation_measured(axes, 100)
    with pytest.raises(bv.ValidationInputError, match="too short"):
        bv.fit_decay_rate(axes, 1.0, max_lag=20, n_blocks=8)


def test_rotational_decay_rate_theory_is_twice_kT_over_transverse_friction():
    # a sphere: ξ⊥ = 8πηR³
    assert bv.rotational_decay_rate_theory(3.0, 3.0, 17.8) == pytest.approx(2 / (8 * math.pi * 17.8 * 27))


def test_swim_speed_measured_projects_the_velocity_on_the_axis():
    rng = np.random.default_rng(5)
    n = 4000
    axes = _diffusing_axes(rng, n, 2, 0.01, 1.0)
    velocity = 0.04 * axes + 0.01 * rng.standard_normal((n, 2, 3))
    trace = bv.BodyTrace(time=np.arange(n), position=np.zeros((n, 2, 3)), velocity=velocity,
                         omega_body=np.zeros((n, 2, 3)), axis=axes, mass=np.ones(2), inertia=np.ones((2, 3)),
                         fluid_mass=1.0, kT=1.0)
    mean, error = bv.swim_speed_measured(trace)
    assert abs(mean - 0.04) < 4 * error and error < 1e-3


# ---------------------------------------------------------------------------
# flow field on synthetic fluids
# ---------------------------------------------------------------------------


def _random_frame(rng):
    q, _ = np.linalg.qr(rng.standard_normal((3, 3)))
    return q if np.linalg.det(q) > 0 else -q


def _fluid_carrying_theory(rng, n, box, centre, frame, bz, bx, B1, B2, noise=0.0):
    """Particles uniform in the box outside the body, moving with the lab-frame theory."""
    x = rng.uniform(0, box, (n, 3))
    d = x - centre
    d -= box * np.round(d / box)
    p = d @ frame.T  # body-frame positions
    outside = (p[:, 0] ** 2 + p[:, 1] ** 2) / bx**2 + p[:, 2] ** 2 / bz**2 >= 1
    x, p = x[outside], p[outside]
    v_body = flow_field(p, bz, bx, B1, B2, frame="lab")
    v = v_body @ frame + noise * rng.standard_normal(v_body.shape)  # back to lab axes
    return x, v


def test_flow_field_of_a_fluid_carrying_the_theory_matches_it_in_any_orientation():
    rng = np.random.default_rng(8)
    bz, bx, B1, B2, box = 4.0, 2.0, 0.05, 0.15, 20.0
    field = bv.BodyFrameFlowField(rho_max=8, z_max=8, spacing=0.5, block_samples=2)
    for _ in range(4):  # the body turns and moves between snapshots
        frame = _random_frame(rng)
        centre = rng.uniform(0, box, 3)
        field.add(*_fluid_carrying_theory(rng, 150_000, box, centre, frame, bz, bx, B1, B2), centre, frame, box)
    cmp = bv.flow_field_comparison(field, bz, bx, B1, B2, gap=0.5)
    # only the variation of the field across a bin remains (bins of half a cell)
    assert cmp.median_error < 0.05 and cmp.n_bins > 100


def test_flow_field_bins_every_particle_as_a_plain_numpy_computation_does():
    rng = np.random.default_rng(81)
    box = np.array([12.0, 9.0, 15.0])
    x, v = rng.uniform(0, 1, (20_000, 3)) * box, rng.standard_normal((20_000, 3))
    centre, frame = np.array([11.5, 0.3, 7.0]), _random_frame(rng)  # near faces: minimum image matters
    field = bv.BodyFrameFlowField(rho_max=4, z_max=4, spacing=0.5, block_samples=1)
    field.add(x, v, centre, frame, box)
    d = x - centre
    d -= box * np.round(d / box)
    p, u = d @ frame.T, v @ frame.T
    rho = np.hypot(p[:, 0], p[:, 1])
    ir, iz = np.floor(rho / 0.5).astype(int), np.floor((p[:, 2] + 4) / 0.5).astype(int)
    inside = (ir < 8) & (iz >= 0) & (iz < 16)
    expected = np.zeros((3, 8, 16))
    np.add.at(expected[0], (ir[inside], iz[inside]), 1.0)
    np.add.at(expected[1], (ir[inside], iz[inside]), ((p[:, 0] * u[:, 0] + p[:, 1] * u[:, 1]) / rho)[inside])
    np.add.at(expected[2], (ir[inside], iz[inside]), u[inside, 2])
    assert expected[0].sum() > 1000
    np.testing.assert_allclose(field.blocks[0], expected, rtol=1e-12, atol=1e-12)


def test_flow_field_error_detects_a_wrong_field_and_reports_noise():
    rng = np.random.default_rng(9)
    bz, bx, B1, box = 4.0, 2.0, 0.05, 20.0
    field = bv.BodyFrameFlowField(rho_max=8, z_max=8, spacing=1.0, block_samples=1)
    frame = np.eye(3)
    centre = np.full(3, box / 2)
    for _ in range(3):  # a puller's fluid compared with a neutral squirmer's theory
        field.add(*_fluid_carrying_theory(rng, 50_000, box, centre, frame, bz, bx, B1, 5 * B1, noise=0.01),
                  centre, frame, box)
    wrong = bv.flow_field_comparison(field, bz, bx, B1, 0.0)
    right = bv.flow_field_comparison(field, bz, bx, B1, 5 * B1)
    assert wrong.median_error > 0.3 > right.median_error
    assert 0 < right.median_statistical_error < 1


def test_flow_field_round_trips_through_a_file(tmp_path):
    rng = np.random.default_rng(10)
    field = bv.BodyFrameFlowField(rho_max=4, z_max=4, spacing=1.0, block_samples=1)
    for _ in range(3):
        field.add(rng.uniform(0, 10, (5000, 3)), rng.standard_normal((5000, 3)), np.full(3, 5.0), np.eye(3), 10.0)
    field.save(tmp_path / "f.npz")
    again = bv.BodyFrameFlowField.load(tmp_path / "f.npz")
    for a, b in zip(field.mean(), again.mean()):
        assert np.array_equal(a, b, equal_nan=True)


def test_coarsened_and_combined_fields_keep_every_particle():
    rng = np.random.default_rng(12)
    fields = []
    for _ in range(2):
        f = bv.BodyFrameFlowField(rho_max=4, z_max=4, spacing=0.5, block_samples=1)
        for _ in range(2):
            f.add(rng.uniform(0, 10, (4000, 3)), np.ones((4000, 3)), np.full(3, 5.0), np.eye(3), 10.0)
        fields.append(f)
    both = bv.BodyFrameFlowField.combined(fields)
    assert len(both.blocks) == 4 and both.samples == 4
    coarse = both.coarsened(2)
    assert coarse.spacing == 1.0 and coarse.n_rho == 4 and coarse.n_z == 8
    assert coarse.mean()[4].sum() == both.mean()[4].sum()  # same particle count
    assert np.allclose(coarse.mean()[1][np.isfinite(coarse.mean()[1])], 1.0)  # v_z = 1 everywhere
    with pytest.raises(bv.ValidationInputError, match="different grids"):
        bv.BodyFrameFlowField.combined([fields[0], coarse])


def test_bins_outside_excludes_every_bin_that_touches_the_body():
    field = bv.BodyFrameFlowField(rho_max=6, z_max=6, spacing=0.5)
    mask = bv.bins_outside(field, 4.0, 2.0, gap=0.0)
    rho, z = np.meshgrid(field.rho, field.z, indexing="ij")
    assert not np.any(mask & ((rho / 2.0) ** 2 + (z / 4.0) ** 2 < 1))  # no centre inside
    assert mask[-1].all() and not mask[0, field.n_z // 2]
    windowed = bv.bins_outside(field, 4.0, 2.0, window=(3.0, 5.0))
    assert windowed.sum() < mask.sum() and not np.any(windowed & (rho > 3.0))


def test_relative_error_is_the_papers_measure():
    assert bv.relative_error(1.0, 0.5) == pytest.approx(0.5 / 0.75)
    assert bv.relative_error(-1.0, 1.0) == pytest.approx(2.0)  # opposite sign: the largest value
    assert bv.relative_error(0.2, 0.2) == 0.0


def test_flow_field_rejects_bad_grid_and_empty_use():
    with pytest.raises(bv.ValidationInputError, match="spacing"):
        bv.BodyFrameFlowField(4, 4, spacing=0.0)
    with pytest.raises(bv.ValidationInputError, match="no complete block"):
        bv.BodyFrameFlowField(4, 4).mean()


# ---------------------------------------------------------------------------
# engine smoke tests (seconds): every measurement on a short real run
# ---------------------------------------------------------------------------


def test_smoke_passive_body_trace_equipartition_and_orientation():
    trace = _trace(box=10, bz=2.0, bx=1.0, steps=600, seed=5)
    assert trace.velocity.shape == (600, 1, 3) and np.allclose(np.linalg.norm(trace.axis, axis=2), 1)
    eq = bv.equipartition(trace.after(2.0), n_blocks=10)
    # 500 samples with correlation times of a few steps: ±20 %; a factor 2 would be a bug
    assert np.all((eq.velocity > 0.5) & (eq.velocity < 1.6)), eq
    assert np.all((eq.angular > 0.5) & (eq.angular < 1.6)), eq
    # ⟨e(t)·e(0)⟩ starts at one and decays; over 12 time units by a few per cent (theory:
    # 2 D_R⊥ ≈ 1.3e-3 for bz = 2, bx = 1)
    c = bv.orientation_correlation_measured(trace.axis, 300)
    assert c[0] == pytest.approx(1.0) and 0.7 < c[-1] < 1.0


def test_smoke_squirmer_swims_forward_and_carries_its_fluid():
    # a fast squirmer (B1 = 0.5, Re ≈ 0.5) so that its swimming beats the thermal noise in 800 steps
    bz, bx, B1 = 2.0, 1.0, 0.5
    # 800 steps: at 400 the amplitude's error (±0.18) let one realisation fall to 0.4
    run = _run_file(_scene(box=10, bz=bz, bx=bx, steps=800, seed=6, B1=B1, orientation=(1.0, 0.0, 1.0),
                           sample_every=2, flow_field={"extent": 4.5, "spacing": 0.5, "every": 5,
                                                       "block_samples": 10}))
    trace, field = bv.trace_of_run(run), bv.BodyFrameFlowField.from_run(run)
    speed, error = bv.swim_speed_measured(trace.after(2.0), n_blocks=5)
    u0 = float(swim_speed(bz, bx, B1))
    assert 0.5 * u0 < speed < 1.5 * u0, (speed, error, u0)
    # 160 snapshots are far too few for the paper's error measure; the field's projection on
    # the theory (least-squares amplitude, 1 if it agrees) is positive and of order one: the
    # fluid follows the theory's pattern. Its error is ±0.15-0.3 here (with 400 steps, seeds
    # 6-12 on two engine versions gave 0.3 … 1.1), hence the wide bounds.
    cmp = bv.flow_field_comparison(field, bz, bx, B1, 0.0, gap=0.5)
    assert cmp.n_bins > 50 and 0.2 < cmp.amplitude < 1.8, cmp


@pytest.mark.parametrize("sample_every, record", [(5, ("fluid", "bodies")), (1, ("bodies",))])
def test_a_run_file_gives_the_trace_an_in_process_simulation_gives(tmp_path, sample_every, record):
    """The road (scene -> engine Runner -> run file -> trace_of_run) and a Simulation stepped
    in this process (the path the studies took before) give the same trace, bit for bit, whether the run records the fluid too or only
    the bodies (run.record, as the speed-accuracy study's body runs do, every step); the
    squirmer starts 0.3 cells from the face x = 0 and swims across it, so the unwrapping is
    exercised."""
    import dataclasses

    import xarray as xr

    from engine.runner import Runner

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a small body in a small box: resolution is not tested here
        scene = _scene(box=10, bz=2.0, bx=1.0, steps=60, seed=3, B1=0.5, orientation=(-1.0, 0.0, 0.2))
    scene = dataclasses.replace(scene, run=dataclasses.replace(scene.run, sample_every=sample_every, record=record),
                                bodies=(dataclasses.replace(scene.bodies[0], position=(0.3, 5.0, 5.0)),))
    recorded = _in_process_trace(_simulation_of(scene), 60, sample_every)
    runner = Runner(scene, threads=1)
    runner.run(progress=False)
    runner.write(tmp_path / "run.nc")
    with xr.open_dataset(tmp_path / "run.nc") as run:
        assert ("temperature" in run) == ("fluid" in record) and ("velocity_profile" in run) == ("fluid" in record)
        from_file = bv.trace_of_run(run.load())
    for field in dataclasses.fields(bv.BodyTrace):
        a, b = getattr(recorded, field.name), getattr(from_file, field.name)
        assert np.array_equal(a, b), field.name
    assert recorded.position[-1, 0, 0] < 0.0 < recorded.position[0, 0, 0]  # it crossed x = 0


def test_a_run_files_flow_field_is_the_field_of_its_snapshots_and_survives_a_checkpoint(tmp_path):
    """The engine's sampler (run.flow_field) against the same binning fed, in this process,
    the snapshots of a Simulation of the same scene (the path validate_bodies took before):
    the same complete blocks, bit for bit; the incomplete last block is left out; a run
    continued from a checkpoint taken inside a block writes the same field."""
    from engine import io
    from engine.checkpoint import load_checkpoint
    from engine.runner import Runner

    flow = {"extent": 4.5, "spacing": 0.5, "every": 5, "after": 0.1, "block_samples": 3}
    scene = _scene(box=10, bz=2.0, bx=1.0, steps=70, seed=6, B1=0.5, orientation=(1.0, 0.0, 1.0),
                   sample_every=2, flow_field=flow)
    runner = Runner(scene, threads=1)
    runner.run(progress=False, checkpoint_every=50, checkpoint_path=tmp_path / "run.ckpt.npz")
    runner.write(tmp_path / "run.nc")
    field = bv.BodyFrameFlowField.from_run(io.read_run(tmp_path / "run.nc"))

    sim = _simulation_of(scene)
    expected = bv.BodyFrameFlowField(4.5, 4.5, 0.5, 3)
    for _ in range(70):
        sim.do_step()
        if sim.step % 5 == 0 and sim.time >= 0.1:  # steps 5, 10, ..., 70: 14 snapshots
            expected.add(sim.x, sim.v, sim.bodies.C[0], sim.bodies.frames()[0], sim.box)
    assert len(field.blocks) == len(expected.blocks) == 4 and field.samples == 12
    for a, b in zip(field.blocks, expected.blocks):
        assert np.array_equal(a, b)
    assert field.blocks[0][0].sum() > 1000  # particles were binned

    resumed = Runner(scene, threads=1)  # from step 50: 10 snapshots, one in the open block
    resumed.restore(*load_checkpoint(tmp_path / "run.ckpt.npz"))
    resumed.run(progress=False)
    resumed.write(tmp_path / "resumed.nc")
    assert (tmp_path / "resumed.nc").read_bytes() == (tmp_path / "run.nc").read_bytes()


def _in_process_trace(sim, steps, sample_every):
    """The bodies of `sim` every `sample_every` of `steps` steps, as a BodyTrace: the
    reference the run file's trace is checked against."""
    b, box = sim.bodies, np.asarray(sim.box)
    last = b.sample()["position"]
    unwrapped = last.copy()
    samples, positions = [], []
    for step in range(1, steps + 1):
        sim.do_step()
        if step % sample_every:
            continue
        state = b.sample()  # at the end of the step's collision
        jump = state["position"] - last  # the engine wraps C into the box: undo the jumps
        jump -= box * np.round(jump / box)
        unwrapped = unwrapped + jump
        last = state["position"]
        samples.append(state)
        positions.append(unwrapped)
    stack = lambda name: np.array([state[name] for state in samples])  # noqa: E731
    return bv.BodyTrace(time=np.arange(1, len(samples) + 1) * sample_every * sim.dt, position=np.array(positions),
                        velocity=stack("velocity"), axis=stack("orientation"),
                        omega_body=np.array([bv.body_frame_angular_velocity(state) for state in samples]),
                        mass=b.mass.copy(), inertia=b.inertia.copy(), fluid_mass=float(sim.n_particles),
                        kT=float(sim.kT))


def _simulation_of(scene):
    import numba

    from engine.simulation import Simulation

    numba.set_num_threads(1)
    return Simulation(scene)


# ---------------------------------------------------------------------------
# slow physics validations (minutes each on the loaded 2-core machine, one thread)
#
# Each runs the same scene and seed as a longer run of studies/validate_bodies.py, for
# fewer steps; the engine is deterministic, so with an unchanged engine a test sees exactly
# the first part of the quoted run. Engine changes that redraw random numbers give another
# realisation: the tolerances are statistical (three standard errors) plus the paper's or
# the documented resolution error, never a match of digits.
# ---------------------------------------------------------------------------

VISCOSITY = bv.PAPER_VISCOSITY


@pytest.mark.slow
@pytest.mark.parametrize("bx, box, steps, paper_error, max_error", [
    (2.0, 24, 8000, 0.095, 0.10),  # box = 3·(2bz)
    # box legal minimum + 2 (equilibrium statics do not need more); 8000 steps: at 6000 a new
    # realisation of the random streams put the block error of U_z at 0.152 (> max_error)
    (3.0, 26, 8000, 0.053, 0.15),
])
def test_equipartition_of_a_passive_spheroid(bx, box, steps, paper_error, max_error):
    # aspect ratio bz/bx = 2; the first 10 time units (≥ 6 velocity relaxation times) dropped
    eq = bv.equipartition(_trace(box=box, bz=2 * bx, bx=bx, steps=steps, seed=1).after(10.0), n_blocks=20)
    # the paper's largest error at this bx, plus three standard errors
    for ratio, error in ((eq.velocity, eq.velocity_error), (eq.angular, eq.angular_error)):
        assert np.all(np.abs(ratio - 1) < paper_error + 3 * error), eq
        assert np.all(error < max_error), eq  # the run is long enough to mean something


@functools.lru_cache(maxsize=None)  # the β = 0 sphere serves two tests: run it once
def _swim_speed_ratio(bz, bx, box, steps, beta=0.0, seed=1, B1=0.05):
    trace = _trace(box=box, bz=bz, bx=bx, steps=steps, seed=seed, B1=B1, beta=beta,
                   orientation=(1.0, 0.0, 1.0)).after(20.0)  # one viscous time ρ bz²/η ≈ 5 dropped
    speed, error = bv.swim_speed_measured(trace, n_blocks=20)
    u0 = float(swim_speed(bz, bx, B1))
    return speed / u0, error / u0


@pytest.mark.slow
def test_spherical_squirmer_swims_at_two_thirds_B1():
    # R = 3 in an 18³ box, B1 = 0.05 (Re ≈ 0.06); 12000 steps. The benchmark's 20000 steps
    # give 0.966 ± 0.040: allow three standard errors plus 5 % for the resolution.
    ratio, error = _swim_speed_ratio(3.0, 3.0, 18, 12000)
    assert error < 0.08
    assert abs(ratio - 1) < 0.05 + 3 * error, (ratio, error)


@pytest.mark.slow
def test_force_dipole_leaves_the_swimming_speed_unchanged():
    # β = 3 (puller) against β = 0, same sphere, box and seed: U0 does not depend on B2.
    ratio0, error0 = _swim_speed_ratio(3.0, 3.0, 18, 12000)
    ratio3, error3 = _swim_speed_ratio(3.0, 3.0, 18, 12000, beta=3.0)
    assert abs(ratio3 - ratio0) < 3 * math.hypot(error0, error3) + 0.05, (ratio0, ratio3)


@pytest.mark.slow
def test_orientation_correlation_of_a_small_passive_spheroid():
    # bz = 2, bx = 1 in a 10³ box, 50000 steps (1000 time units, 1.5 decay times of Eq. 55).
    trace = _trace(box=10, bz=2.0, bx=1.0, steps=50_000, seed=1, sample_every=5).after(2.0)
    dt = float(trace.time[1] - trace.time[0])
    theory = bv.rotational_decay_rate_theory(2.0, 1.0, VISCOSITY)
    rate5, error5, _, _ = bv.fit_decay_rate(trace.axis, dt, max_lag=int(5 / dt))
    rate10, _, _, _ = bv.fit_decay_rate(trace.axis, dt, max_lag=int(10 / dt))
    # This body's bx is one cell: it turns faster than Eq. 55 (the paper sees the same trend,
    # weaker, for bz = 6, bx = 3). Measured: 1.24 ± 0.05 times 2 D_R⊥ (benchmark, 100000 steps,
    # engine before b361db3) and 1.37 ± 0.07 (this test, 50000 steps, engine b361db3). Pinned
    # here as a bound on that resolution effect, not as agreement: 0.9 … 1.6 times Eq. 55,
    # and a single exponential (two lag windows agree).
    assert error5 < 0.15 * theory
    assert 0.9 < rate5 / theory < 1.6, (rate5 / theory, error5 / theory)
    assert abs(rate10 - rate5) < 0.1 * rate5, (rate5 / theory, rate10 / theory)


@pytest.mark.slow
def test_flow_field_around_a_neutral_squirmer_in_its_frame():
    # bz = 6, bx = 3, B1 = 0.05, β = 0 in a 30³ box (5 bz); 3000 steps, a snapshot every second
    # step after the first 20 time units (the first 3000 steps of the benchmark's seed-2 run).
    # The paper's median Δv (10 %) needs ~10³ times more data than a test can take, so the
    # assertions are the noise-aware measures on 1-cell bins within 1.5 bz: the amplitude A of
    # the measured field on the theory and χ²/bin. Snapshots two steps apart share the slow
    # fluctuations, so A is known only to ±0.25 here (±0.1 from 10000 steps in the benchmark).
    bz, bx, B1 = 6.0, 3.0, 0.05
    run = _run_file(_scene(box=30, bz=bz, bx=bx, steps=3000, seed=2, B1=B1, orientation=(1.0, 0.0, 1.0),
                           sample_every=1, flow_field={"extent": 14.5, "spacing": 0.5, "every": 2,
                                                       "after": 20.0, "block_samples": 50}))
    trace, field = bv.trace_of_run(run), bv.BodyFrameFlowField.from_run(run)
    speed, _ = bv.swim_speed_measured(trace.after(20.0), n_blocks=10)
    assert speed > 0.5 * float(swim_speed(bz, bx, B1))
    cmp = bv.flow_field_comparison(field.coarsened(2), bz, bx, B1, 0.0, gap=0.5, window=(1.5 * bz, 1.5 * bz))
    assert cmp.n_bins > 80 and cmp.amplitude_error < 0.4, cmp
    assert cmp.amplitude > 0.3, cmp  # the theory's field, not its reverse nor nothing
    assert abs(cmp.amplitude - 1) < 0.2 + 3 * cmp.amplitude_error, cmp
    assert cmp.chi2_per_bin < 2.0, cmp  # no bin far off the theory beyond its noise
