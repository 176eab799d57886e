"""The initial shear wave (fluid.shear_wave) and the samples that follow it and the particles
(run.record: shear_wave, displacement), which the time-step study measures η and D from."""

import math

import numba
import numpy as np
import pytest

from engine import io
from engine.checkpoint import load_checkpoint
from engine.runner import Runner
from engine.scene import SceneError, scene_from_dict
from engine.simulation import Simulation

L, DT, AMPLITUDE = 8, 0.1, 0.5


def _scene(steps=30, walls="none", record=("shear_wave", "displacement"), shear_wave=True, thermostat="mbs"):
    fluid = {"collision": "srd", "dt": DT, "thermostat": thermostat}
    if shear_wave:
        fluid["shear_wave"] = {"amplitude": AMPLITUDE}
    return scene_from_dict({"box": [L, L, L], "walls": walls, "fluid": fluid,
                            "run": {"steps": steps, "seed": 4, "sample_every": 1, "record": list(record)}})


def test_the_wave_is_added_to_the_drawn_velocities_and_recorded_as_its_amplitude():
    with_wave, without = Simulation(_scene()), Simulation(_scene(record=("fluid",), shear_wave=False))
    k = 2.0 * math.pi / L
    np.testing.assert_array_equal(with_wave.x, without.x)  # the same particles, the same draw
    np.testing.assert_array_equal(with_wave.v[:, 0], without.v[:, 0] + AMPLITUDE * np.sin(k * without.x[:, 1]))
    np.testing.assert_array_equal(with_wave.v[:, 1:], without.v[:, 1:])
    # the projection finds the wave on top of the thermal noise (rms sqrt(2 kT / N) = 0.008 here)
    assert with_wave.shear_wave_amplitude() == pytest.approx(AMPLITUDE, abs=0.03)


def test_the_recorded_amplitude_decays_and_the_displacement_is_the_sum_of_the_flights():
    """Without walls, bodies or forces a particle moves by h v each step (v as the state holds it
    after the step): the tracker's minimum-image sums must equal those flights, to rounding."""
    numba.set_num_threads(1)
    scene = _scene()
    runner = Runner(scene, threads=1)
    runner.run(progress=False)
    recorded = runner.run_arrays()
    reference = Simulation(scene, track_particles=True)
    flights = np.zeros((reference.n_particles, 3))
    msd = [np.zeros(3)]
    for _ in range(scene.run.steps):
        reference.do_step()
        flights[reference.tags] += DT * reference.v
        msd.append(np.mean(flights**2, axis=0))
    np.testing.assert_allclose(recorded["mean_square_displacement"], np.array(msd), rtol=1e-10, atol=1e-14)
    amplitude = recorded["shear_wave_amplitude"]
    assert amplitude[0] == pytest.approx(AMPLITUDE, abs=0.03) and amplitude[-1] < 0.9 * amplitude[0]
    # ballistic at first: the first step's displacement is h² ⟨v_a²⟩ = h² kT per component (± 3 %)
    np.testing.assert_allclose(recorded["mean_square_displacement"][1, 1:], DT**2, rtol=0.03)


def test_a_run_continued_from_a_checkpoint_writes_the_same_bytes(tmp_path):
    scene = _scene(steps=24)
    runner = Runner(scene, threads=1)
    runner.run(progress=False, checkpoint_every=10, checkpoint_path=tmp_path / "run.ckpt.npz")
    runner.write(tmp_path / "run.nc")
    resumed = Runner(scene, threads=1)  # from step 20
    resumed.restore(*load_checkpoint(tmp_path / "run.ckpt.npz"))
    resumed.run(progress=False)
    resumed.write(tmp_path / "resumed.nc")
    assert (tmp_path / "resumed.nc").read_bytes() == (tmp_path / "run.nc").read_bytes()
    run = io.read_run(tmp_path / "run.nc")
    assert run["mean_square_displacement"].dims == ("time", "component") and run["shear_wave_amplitude"].shape == (25,)


def test_displacements_across_the_walls_are_not_wrapped_and_along_x_are_unwrapped():
    """In a slit y never wraps, so the summed steps telescope to y(t) − y(0); along x, periodic,
    the sum differs from x(t) − x(0) by whole box lengths, and some particles crossed."""
    runner = Runner(_scene(steps=60, walls="slit", record=("displacement",), shear_wave=False), threads=1)
    start = runner.displacements.previous.copy()  # every particle's position at t = 0, by number
    runner.run(progress=False)
    tracker = runner.displacements
    np.testing.assert_allclose(tracker.displacement[1], tracker.previous[1] - start[1], rtol=0, atol=1e-12)
    boxes = (tracker.displacement[0] - (tracker.previous[0] - start[0])) / L
    np.testing.assert_allclose(boxes, np.round(boxes), rtol=0, atol=1e-9)
    assert np.count_nonzero(np.round(boxes)) > 0


@pytest.mark.parametrize("change, message", [
    ({"walls": "slit"}, "fluid.shear_wave = {\"amplitude\": 0.5, \"mode\": 1} with walls: slit: a shear wave needs a periodic y"),
    ({"shear_wave": False}, "'shear_wave' records the amplitude of the scene's fluid.shear_wave, which it has not"),
])
def test_a_shear_wave_the_scene_cannot_have_is_refused(change, message):
    with pytest.raises(SceneError, match=message.replace("(", r"\(").replace("{", r"\{")):
        _scene(**change)


def test_the_shear_wave_round_trips_and_is_written_only_when_present():
    scene = _scene()
    assert scene.to_dict()["fluid"]["shear_wave"] == {"amplitude": AMPLITUDE, "mode": 1}
    assert scene_from_dict(scene.to_dict()) == scene
    plain = _scene(record=("fluid",), shear_wave=False)
    assert "shear_wave" not in plain.to_dict()["fluid"]


def test_following_the_particles_is_counted_in_the_memory_the_run_asks_for():
    from engine import resources

    following, plain = _scene(), _scene(record=("shear_wave",))
    extra = resources.memory_bytes(following) - resources.memory_bytes(plain)
    assert extra == resources.TRACKING_BYTES_PER_PARTICLE * resources.particles_upper_bound(plain)
    # a sample of the displacement is three numbers more in the file
    assert resources.output_bytes(following) - resources.output_bytes(plain) == 30 * 8 * 3
