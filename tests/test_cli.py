"""The command line refuses bad input before any work and leaves no output."""

import os
import subprocess
import sys

import pytest
import yaml

from conftest import make_scene

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _run(tmp_path, scene_dict, *extra):
    path = tmp_path / "scene.yaml"
    path.write_text(yaml.safe_dump(scene_dict))
    out = tmp_path / "out.nc"
    r = subprocess.run([sys.executable, "-m", "engine", "run", str(path), "--out", str(out), "--quiet",
                        *map(str, extra)], cwd=REPO, capture_output=True, text=True)
    return r, out


def _good():
    return make_scene(box=(4, 4, 4), steps=4, sample_every=2).to_dict()


@pytest.mark.parametrize("mutate, words", [
    (lambda d: d["fluid"].update(angle=190), "fluid.angle"),
    (lambda d: d["fluid"].update(dt=0.0), "fluid.dt"),
    (lambda d: d["fluid"].update(densty=3), "densty"),
    (lambda d: d.update(box=[4, 1, 4]), "box"),
    (lambda d: d["fluid"].update(density=float("nan")), "fluid.density"),
])
def test_bad_scene_fails_naming_the_key_and_writes_nothing(tmp_path, mutate, words):
    d = _good()
    mutate(d)
    r, out = _run(tmp_path, d)
    assert r.returncode != 0
    assert words in r.stderr
    assert not out.exists() and not os.path.exists(str(out) + ".tmp")


def test_resume_without_checkpoint_fails_before_work(tmp_path):
    r, out = _run(tmp_path, _good(), "--resume")
    assert r.returncode != 0 and "ckpt" in r.stderr
    assert not out.exists()


def test_bad_thread_count_is_refused(tmp_path):
    r, out = _run(tmp_path, _good(), "--threads", 0)
    assert r.returncode != 0 and "--threads" in r.stderr and not out.exists()


def test_good_scene_writes_a_cf_file(tmp_path):
    import xarray as xr

    r, out = _run(tmp_path, _good())
    assert r.returncode == 0, r.stderr
    ds = xr.open_dataset(out)
    assert ds.sizes["time"] == 2 and ds.sizes["y"] == 4
    for name in ("temperature", "momentum", "velocity_profile"):
        assert "units" in ds[name].attrs and "long_name" in ds[name].attrs
    assert ds.attrs["fluid_angle"] == 130


def test_resume_refuses_a_checkpoint_of_another_engine(tmp_path):
    """A checkpoint continued by changed code would give bytes that no run of either engine
    makes: the resume is refused, naming the file, and nothing is written."""
    from engine import SOURCE_HASH
    from engine.checkpoint import load_checkpoint, save_checkpoint
    from engine.runner import Runner

    scene = make_scene(box=(4, 4, 4), steps=40, sample_every=2)
    runner = Runner(scene)
    for _ in range(10):
        runner.sim.do_step()
    ckpt = tmp_path / "out.ckpt.npz"  # the CLI's default checkpoint beside out.nc
    runner.save_checkpoint(ckpt)
    arrays, meta = load_checkpoint(ckpt)
    assert meta["engine_source_hash"] == SOURCE_HASH
    save_checkpoint(ckpt, arrays, {**meta, "engine_source_hash": "0" * 64})
    r, out = _run(tmp_path, scene.to_dict(), "--resume")
    assert r.returncode != 0 and "engine source 0000000000000000" in r.stderr and str(ckpt) in r.stderr
    assert not out.exists()


def test_run_file_names_the_engine_source_it_ran(tmp_path):
    import xarray as xr

    from engine import SOURCE_HASH
    from engine.provenance import source_hash

    r, out = _run(tmp_path, _good())
    assert r.returncode == 0, r.stderr
    with xr.open_dataset(out) as ds:
        assert ds.attrs["engine_source_hash"] == SOURCE_HASH == source_hash()
