"""The kinetic-temperature sample (run.record: kinetic_temperature, engine.diagnostics):
against a plain numpy computation, the same bits for any thread count, in the run file."""

import warnings

import numba
import numpy as np
import pytest

from engine import io
from engine.runner import Runner
from engine.scene import scene_from_dict
from engine.simulation import Simulation


def _scene(walls, steps=20, record=("fluid", "kinetic_temperature")):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # no thermostat, and a force nothing balances: the test wants both
        return _scene_quietly(walls, steps, record)


def _scene_quietly(walls, steps, record):
    return scene_from_dict({
        "box": [8, 6, 5], "walls": walls,
        "fluid": {"thermostat": "none", "force": [0.05, 0.0, 0.0]},  # a flow to take out in the slit
        "run": {"steps": steps, "seed": 3, "sample_every": 5, "record": list(record)}})


def _numpy_kinetic_temperature(x, v, nbins):
    """Σ|v − u(bin)|² / (3 (N − nbins)), bins one cell wide across y (one bin: the mean)."""
    bins = np.clip(x[:, 1].astype(np.int64), 0, nbins - 1) if nbins > 1 else np.zeros(len(x), dtype=np.int64)
    count = np.bincount(bins, minlength=nbins)
    u = np.stack([np.bincount(bins, weights=v[:, k], minlength=nbins) for k in range(3)], axis=1) / count[:, None]
    return float(np.sum((v - u[bins]) ** 2) / (3.0 * (len(v) - nbins)))


@pytest.mark.parametrize("walls, nbins", [("slit", 6), ("none", 1)])
def test_it_is_the_spread_about_the_layer_means_in_a_slit_and_about_the_mean_in_a_box(walls, nbins):
    sim = Simulation(_scene(walls))
    for _ in range(30):  # the force builds a flow profile (in the slit) or a drift (periodic)
        sim.do_step()
    expected = _numpy_kinetic_temperature(sim.x, sim.v, nbins)
    assert sim.kinetic_temperature() == pytest.approx(expected, rel=1e-12)
    assert 0.9 < expected < 1.2  # kT = 1, warmed a little by the force (no thermostat)
    # the flow is not heat: about a single mean the slit's profile would count as temperature
    if walls == "slit":
        assert _numpy_kinetic_temperature(sim.x, sim.v, 1) > expected


def test_the_run_file_records_it_from_t_0_with_the_same_bits_for_any_thread_count(tmp_path):
    scene = _scene("slit")
    paths = []
    for threads in (1, 2):
        numba.set_num_threads(threads)
        runner = Runner(scene, threads=threads)
        runner.run(progress=False)
        paths.append(tmp_path / f"run{threads}.nc")
        runner.write(paths[-1])
    numba.set_num_threads(1)
    assert paths[0].read_bytes() == paths[1].read_bytes()
    run = io.read_run(paths[0])
    values = run["kinetic_temperature"].values
    assert values.shape == (5,) and np.all(np.isfinite(values)) and np.all(np.abs(values - 1.0) < 0.1)
    assert run["kinetic_temperature"].attrs["mpc_units"] == io.ENERGY


def test_it_is_recorded_only_when_asked_for(tmp_path):
    runner = Runner(_scene("none", steps=5, record=("fluid",)), threads=1)
    runner.run(progress=False)
    runner.write(tmp_path / "run.nc")
    assert "kinetic_temperature" not in io.read_run(tmp_path / "run.nc")
