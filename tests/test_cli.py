"""The command line refuses bad input before any work and leaves no output."""

import os
import subprocess
import sys

import pytest
import yaml

from conftest import make_scene

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _run(tmp_path, scene_dict, *extra):
    """Run the command line on `scene_dict`; `extra` may hold its own `--out PATH`."""
    path = tmp_path / "scene.yaml"
    path.write_text(yaml.safe_dump(scene_dict))
    extra = list(extra)
    out = tmp_path / "out.nc"
    if "--out" in extra:
        k = extra.index("--out")
        out = extra.pop(k + 1)
        extra.pop(k)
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
    assert ds.sizes["time"] == 3 and ds.sizes["y"] == 4  # t = 0 and two samples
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


# ------------------------------------------------------------ nothing lost, one writer


def _sha(path):
    import hashlib

    return hashlib.sha256(path.read_bytes()).hexdigest()


def test_the_cost_record_sits_beside_a_run_file_whose_bytes_it_leaves_alone(tmp_path):
    import json

    import xarray as xr

    from engine import SOURCE_HASH, io

    scene = make_scene(box=(6, 5, 4), steps=6, sample_every=2).to_dict()
    plain = tmp_path / "plain"
    plain.mkdir()
    r, out_plain = _run(plain, scene)
    assert r.returncode == 0, r.stderr
    r, out = _run(tmp_path, scene, "--cost", tmp_path / "run.cost.json")
    assert r.returncode == 0, r.stderr
    assert _sha(out) == _sha(out_plain)  # the cost is not in the run file
    cost = io.read_cost(tmp_path / "run.cost.json")
    assert cost["steps"] == 6 and cost["steps_timed"] == 5  # the first step (compile or load) apart
    assert cost["particles"] == 6 * 5 * 4 * 10 and cost["threads"] >= 1 and cost["resumed_at_step"] == 0
    assert cost["wall_s"] > 0 and cost["cpu_s"] > 0 and cost["first_step_s"] > 0
    assert cost["ns_per_particle_step"] == pytest.approx(1e9 * cost["wall_s"] / (5 * cost["particles"]))
    with xr.open_dataset(out) as ds:
        assert cost["scene_sha256"] == ds.attrs["scene_sha256"] and cost["engine_source_hash"] == SOURCE_HASH
    json.dumps(cost)  # plain JSON values


@pytest.mark.parametrize("where", ["out", "dir", "missing"])
def test_a_bad_cost_path_is_refused_before_work(tmp_path, where):
    out = tmp_path / "out.nc"
    cost = {"out": out, "dir": tmp_path, "missing": tmp_path / "nowhere" / "cost.json"}[where]
    r, _ = _run(tmp_path, _good(), "--cost", cost)
    assert r.returncode == 2 and f"--cost = {cost}" in r.stderr and not out.exists()


def test_out_that_is_a_directory_is_refused(tmp_path):
    path = tmp_path / "scene.yaml"
    path.write_text(yaml.safe_dump(_good()))
    r = subprocess.run([sys.executable, "-m", "engine", "run", str(path), "--out", str(tmp_path), "--quiet"],
                       cwd=REPO, capture_output=True, text=True)
    assert r.returncode == 2 and "is a directory" in r.stderr and "run.nc" in r.stderr
    assert "Traceback" not in r.stderr


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_read_only_output_folder_is_refused_before_work(tmp_path):
    folder = tmp_path / "ro"
    folder.mkdir()
    folder.chmod(0o500)
    try:
        r, _ = _run(tmp_path, _good(), "--out", folder / "run.nc")
    finally:
        folder.chmod(0o700)
    assert r.returncode == 2 and "cannot write in" in r.stderr and not list(folder.iterdir())


def test_output_folder_probe_refuses_an_unwritable_folder(tmp_path, monkeypatch):
    """The probe itself (root can write anywhere, so the folder's failure is simulated)."""
    import tempfile

    from engine import resources

    def refuse(**kw):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(tempfile, "mkstemp", refuse)
    with pytest.raises(ValueError, match="cannot write in .*Permission denied"):
        resources.check_writable(str(tmp_path), "--out = x")


def test_too_little_disk_or_memory_is_refused_naming_the_figures(tmp_path, monkeypatch):
    import collections
    import shutil

    from engine import resources
    from engine.scene import scene_from_dict

    usage = collections.namedtuple("usage", "total used free")
    monkeypatch.setattr(shutil, "disk_usage", lambda d: usage(10**6, 10**6 - 1000, 1000))
    with pytest.raises(ValueError, match=r"writes up to 1\.0 MB .* 0\.0 MB free"):
        resources.check_disk(str(tmp_path), resources.output_bytes(make_scene(box=(4, 4, 4))), "--out = x")
    huge = scene_from_dict({**_good(), "box": [2000, 2000, 2000]})
    with pytest.raises(ValueError, match=r"needs about [0-9.]+ GiB of memory .*2000 x 2000 x 2000"):
        resources.check_memory(huge)
    resources.check_memory(make_scene(box=(4, 4, 4)))  # a small scene passes


def test_a_box_too_large_for_the_machine_is_refused_by_the_command(tmp_path):
    d = _good()
    d["box"] = [2000, 2000, 2000]
    r, out = _run(tmp_path, d)
    assert r.returncode == 2 and "GiB of memory" in r.stderr and "Traceback" not in r.stderr
    assert not out.exists()


def test_rerun_without_resume_keeps_an_existing_checkpoint(tmp_path):
    ckpt = tmp_path / "out.ckpt.npz"
    ckpt.write_bytes(b"a more advanced run's state")
    r, out = _run(tmp_path, _good())
    assert r.returncode == 2 and str(ckpt) in r.stderr and "--resume" in r.stderr
    assert ckpt.read_bytes() == b"a more advanced run's state" and not out.exists()


def test_a_second_writer_of_the_same_out_is_refused(tmp_path):
    from filelock import FileLock

    out = tmp_path / "out.nc"
    with FileLock(str(out) + ".lock"):
        r, _ = _run(tmp_path, _good())
    assert r.returncode == 2 and "another run is writing" in r.stderr and not out.exists()


def test_failed_final_write_keeps_the_state_and_says_how_to_finish(tmp_path, monkeypatch, capsys):
    from engine import cli, runner

    path = tmp_path / "scene.yaml"
    path.write_text(yaml.safe_dump(_good()))
    out = tmp_path / "out.nc"

    def disk_full(self, target):
        raise RuntimeError("NetCDF: HDF error")

    monkeypatch.setattr(runner.Runner, "write", disk_full)
    assert cli.main(["run", str(path), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    ckpt = tmp_path / "out.ckpt.npz"
    assert "NetCDF: HDF error" in err and str(ckpt) in err and "--resume" in err and ckpt.exists()
    monkeypatch.undo()
    assert cli.main(["run", str(path), "--out", str(out), "--quiet", "--resume"]) == 0
    reference = tmp_path / "ref.nc"
    assert cli.main(["run", str(path), "--out", str(reference), "--quiet"]) == 0
    assert _sha(out) == _sha(reference) and not ckpt.exists()


def test_a_run_is_extended_to_the_bytes_of_one_longer_run(tmp_path):
    short, longer = _good(), _good()
    short["run"]["steps"], longer["run"]["steps"] = 6, 12
    r, out = _run(tmp_path, short, "--keep-checkpoint")
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "out.ckpt.npz").exists()
    r, out = _run(tmp_path, longer, "--resume")
    assert r.returncode == 0, r.stderr
    extended = _sha(out)
    r, reference = _run(tmp_path, longer, "--out", tmp_path / "ref.nc")
    assert r.returncode == 0, r.stderr
    assert extended == _sha(reference)
    other = _good()
    other["run"]["steps"], other["fluid"]["dt"] = 12, 0.05
    r, _ = _run(tmp_path, short, "--keep-checkpoint", "--out", tmp_path / "b.nc")
    r, _ = _run(tmp_path, other, "--resume", "--out", tmp_path / "b.nc")
    assert r.returncode == 2 and "another scene" in r.stderr  # only run.steps may differ


def test_compile_warms_every_component(capsys):
    """`python -m engine compile` runs scenes that together use every choice the schema offers
    for collision, thermostat and walls, plus both forcings, squirmers and steric forces."""
    from engine import cli
    from engine.scene import scene_from_dict, scene_schema
    from engine.warmup import SCENES

    with pytest.warns(UserWarning):  # tiny boxes and plain SRD with bodies are warned about
        scenes = [scene_from_dict(d) for d in SCENES.values()]
    fluid = scene_schema()["properties"]["fluid"]["properties"]
    for key, enum in (("collision", fluid["collision"]["enum"]), ("thermostat", fluid["thermostat"]["enum"])):
        assert {getattr(s.fluid, key) for s in scenes} == set(enum), key
    assert {s.walls for s in scenes} == set(scene_schema()["properties"]["walls"]["enum"])
    assert any(s.fluid.kolmogorov for s in scenes) and any(any(s.fluid.force) for s in scenes)
    assert any(len(s.bodies) >= 2 and s.steric is not None for s in scenes)
    assert cli.main(["compile", "--threads", "1"]) == 0
    said = capsys.readouterr().out
    assert all(name in said for name in SCENES) and "done in" in said


def test_an_empty_kernel_cache_is_announced_before_compiling(tmp_path, monkeypatch, caplog):
    import logging

    from numba.core import config as numba_config

    from engine import cli

    empty = tmp_path / "engine-new"
    monkeypatch.setattr(numba_config, "CACHE_DIR", str(empty))
    with caplog.at_level(logging.INFO, logger="engine"):
        cli._say_if_compiling()
    assert "compiling the engine's kernels" in caplog.text and str(empty) in caplog.text
    caplog.clear()
    empty.mkdir()
    (empty / "kernel.nbi").write_bytes(b"index")
    with caplog.at_level(logging.INFO, logger="engine"):
        cli._say_if_compiling()
    assert caplog.text == ""


def test_the_speed_line_leaves_out_only_the_first_step(caplog):
    """The run's closing line (which the sweep's reports read) counts every step but the first,
    whose time is mostly compilation."""
    import logging

    from engine.runner import Runner

    runner = Runner(make_scene(box=(4, 4, 4), steps=6, sample_every=2))
    with caplog.at_level(logging.INFO, logger="engine"):
        runner.run(progress=True)
    assert "5 steps in" in caplog.text and "ns per particle-step" in caplog.text
