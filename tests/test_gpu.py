"""The GPU engine (engine/gpu.py) against the CPU engine and the conservation laws.

CI has no GPU: conftest.py sets NUMBA_ENABLE_CUDASIM=1 unless the environment says otherwise,
so these tests run the kernels in numba's CUDA simulator (every GPU thread a Python thread:
tiny scenes, a few steps). On a machine with a GPU, `NUMBA_ENABLE_CUDASIM=0 pytest
tests/test_gpu.py` runs them on the device (benchmarks/gpu_check.sh).

Tolerances: the GPU step is built from the CPU engine's own functions and draws the same
random numbers, so the two differ only by rounding (the CPU and the device contract a * b + c
into fused multiply-adds, not always the same ones; the simulator not at all): a few 1e-16
relative per operation, 1e-13 after a few steps. A wrong cell, rule or random number gives
differences of order 1.
"""

import hashlib

import numpy as np
import pytest
import yaml

from engine import cli
from engine.gpu import GpuSimulation, unsupported
from engine.simulation import Simulation

from conftest import make_scene

TINY = dict(box=(3, 4, 5), density=4)  # 240 particles, 60 cells: a third straddle a periodic face


@pytest.mark.parametrize("setting", [
    dict(collision="srd+a", thermostat="mbs"),
    dict(collision="srd", thermostat="none", force=[0.05, 0.0, -0.02]),
    dict(collision="srd+a", thermostat="none", kolmogorov={"amplitude": 0.02, "mode": 1}),
    dict(box=(3, 3, 5), walls="slit", collision="srd+a", thermostat="mbs", force=[0.05, 0.0, 0.0]),
], ids=["srd+a mbs", "srd force", "srd+a kolmogorov", "slit srd+a mbs force"])
def test_gpu_steps_agree_with_the_cpu_engine(setting):
    scene = make_scene(**{**TINY, **setting})
    cpu, gpu = Simulation(scene), GpuSimulation(scene)
    assert np.array_equal(cpu.state, gpu.state)  # the same set-up (the CPU's)
    for _ in range(3):
        cpu.do_step(sample=True)
        gpu.do_step(sample=True)
        assert np.array_equal(cpu.cell_start, gpu.cell_start)  # the same cells, in the same order
        assert np.abs(cpu.state - gpu.state).max() < 1e-12
        assert gpu.temperature() == pytest.approx(cpu.temperature(), rel=1e-12)
        assert np.abs(gpu.sampled_momentum() - cpu.sampled_momentum()).max() < 1e-12
    assert np.abs(gpu.take_velocity_profile() - cpu.take_velocity_profile()).max() < 1e-12
    assert gpu.step == cpu.step and np.array_equal(gpu.grid_shift, cpu.grid_shift)


@pytest.mark.filterwarnings("ignore::UserWarning")
def test_gpu_steps_with_two_squirmers_in_a_slit_agree_with_the_cpu_engine():
    from engine.bench import _scene, pair_bodies
    from engine.scene import scene_from_dict

    box = (8, 4, 7)  # 639 particles, 78 of the 288 cells touch a body
    scene = scene_from_dict(_scene(box, True, density=3, bodies=pair_bodies(*box, bz=1.5, bx=1.0, dcm=3.6),
                                   steric={"walls": True}))
    cpu, gpu = Simulation(scene), GpuSimulation(scene)
    for _ in range(2):
        cpu.do_step(sample=True)
        gpu.do_step(sample=True)
        assert np.array_equal(cpu.cell_start, gpu.cell_start)
        assert np.abs(cpu.state - gpu.state).max() < 1e-12
        on_cpu, on_gpu = cpu.bodies.state_arrays(), gpu.bodies.state_arrays()
        for name, value in on_cpu.items():  # positions, quaternions, momenta: ghosts and bounces agree
            assert np.abs(np.asarray(value, dtype=float) - on_gpu[name]).max() < 1e-12, name
        assert gpu.temperature() == pytest.approx(cpu.temperature(), rel=1e-12)
        assert np.abs(gpu.sampled_momentum() - cpu.sampled_momentum()).max() < 1e-12
    assert np.abs(gpu.bodies.momentum()).max() > 1e-3  # the fluid moved the bodies: the test compares transfers


def test_gpu_conserves_momentum_and_every_cells_angular_momentum():
    from test_collision import assert_collision_keeps_every_cells_momenta

    scene = make_scene(**TINY, collision="srd+a", thermostat="none")  # MBS rescales L on purpose
    gpu = GpuSimulation(scene)
    gpu.v = gpu.v + np.array([0.3, -0.2, 0.1])  # an edit on the host goes to the device
    p0 = gpu.momentum()
    gpu.do_step()
    assert np.linalg.norm(gpu.momentum() - p0) <= 1e-12 * np.linalg.norm(p0)
    assert_collision_keeps_every_cells_momenta(gpu)


def test_scenes_the_gpu_cannot_run_are_refused_before_work(tmp_path):
    bodies = [{"bz": 2.0, "bx": 1.0, "B1": 0.0, "beta": 0.0, "position": [x, 8.0, z], "orientation": [0, 0, 1]}
              for x in (4.0, 12.0) for z in (4.0, 12.0)]
    scene = make_scene(box=(16, 16, 16), bodies=bodies)  # 4 bodies at density 10: 576 ghost candidates
    assert "4 bodies" in unsupported(scene) and unsupported(make_scene(bodies=bodies[:2], box=(16, 16, 16))) is None
    with pytest.raises(ValueError, match="4 bodies"):
        GpuSimulation(scene)
    path = tmp_path / "body.yaml"
    path.write_text(yaml.safe_dump(scene.to_dict()))
    out = tmp_path / "out.nc"
    assert cli.main(["run", str(path), "--out", str(out), "--quiet", "--device", "gpu"]) == 2
    assert not out.exists() and not (tmp_path / "out.nc.lock").exists()


def test_a_gpu_simulation_restored_mid_interval_continues_to_the_same_bytes():
    scene = make_scene(**TINY, collision="srd+a", thermostat="mbs")
    whole = GpuSimulation(scene)
    for _ in range(2):
        whole.do_step()
    first = GpuSimulation(scene)
    first.do_step()
    arrays = {k: np.copy(v) for k, v in first.state_arrays().items()}  # a checkpoint between samples
    resumed = GpuSimulation(scene)
    resumed.restore(arrays)
    resumed.do_step()
    assert resumed.state.tobytes() == whole.state.tobytes()
    assert resumed.take_velocity_profile().tobytes() == whole.take_velocity_profile().tobytes()


def _sha(path):
    return hashlib.sha256(path.read_bytes()).hexdigest()


def test_a_gpu_run_extends_to_the_bytes_of_one_longer_gpu_run_and_not_on_the_cpu(tmp_path, capsys):
    import xarray as xr

    short = make_scene(**TINY, steps=2, sample_every=2, thermostat="mbs").to_dict()
    longer = make_scene(**TINY, steps=4, sample_every=2, thermostat="mbs").to_dict()
    (tmp_path / "short.yaml").write_text(yaml.safe_dump(short))
    (tmp_path / "long.yaml").write_text(yaml.safe_dump(longer))
    run = lambda scene, out, *extra: cli.main(  # noqa: E731
        ["run", str(tmp_path / scene), "--out", str(tmp_path / out), "--quiet", "--device", "gpu", *extra])
    assert run("short.yaml", "a.nc", "--keep-checkpoint") == 0
    assert cli.main(["run", str(tmp_path / "long.yaml"), "--out", str(tmp_path / "a.nc"), "--quiet",
                     "--resume"]) == 2  # a GPU checkpoint resumes on the GPU only
    assert "--device gpu" in capsys.readouterr().err
    assert run("long.yaml", "a.nc", "--resume") == 0
    assert run("long.yaml", "b.nc") == 0
    assert _sha(tmp_path / "a.nc") == _sha(tmp_path / "b.nc")  # and so two GPU runs give the same bytes
    with xr.open_dataset(tmp_path / "b.nc") as ds:
        assert ds.attrs["device"] == "gpu" and ds.sizes["time"] == 3
        assert np.isfinite(ds["temperature"].values[1:]).all()
