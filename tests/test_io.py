"""Run output (netCDF) and provenance: contents, CF metadata, byte-reproducibility, atomicity."""

import hashlib
import json
import os
import re
import shutil
import subprocess
import time

import netCDF4
import numpy as np
import pytest
import xarray as xr

import engine
from engine import io, provenance
from engine.scene import scene_from_dict

SLIT_PAIR = scene_from_dict(
    {
        "box": [90, 7, 90],
        "walls": "slit",
        "run": {"steps": 1000, "sample_every": 100},
        "bodies": [
            {"bz": 6, "bx": 3, "B1": 0.05, "beta": 4, "position": [36, 3.5, 45], "orientation": [1, 0, 1]},
            {"bz": 6, "bx": 3, "B1": 0.05, "beta": 4, "position": [54, 3.5, 45], "orientation": [-1, 0, 1]},
        ],
    }
)
FLUID_ONLY = scene_from_dict({"box": [6, 5, 4], "run": {"steps": 30, "sample_every": 10}})


def fluid_samples(scene, n=10, seed=0):
    rng = np.random.default_rng(seed)
    ny = scene.box[1]
    return {
        "time": np.arange(n) * scene.run.sample_every * scene.fluid.dt,  # t = 0, then interval ends
        "temperature": np.r_[np.nan, 1 + 0.01 * rng.standard_normal(n - 1)],
        "momentum": 1e-12 * rng.standard_normal((n, 3)),
        "velocity_profile": np.r_[np.full((1, ny, 3), np.nan), rng.standard_normal((n - 1, ny, 3))],
    }


def body_samples(scene, n=10, seed=1):
    rng = np.random.default_rng(seed)
    nb = len(scene.bodies)
    q = rng.standard_normal((n, nb, 4))
    return {
        **fluid_samples(scene, n, seed),
        "position": rng.uniform(0, 7, (n, nb, 3)),
        "orientation": rng.standard_normal((n, nb, 3)),
        "velocity": rng.standard_normal((n, nb, 3)),
        "angular_velocity": rng.standard_normal((n, nb, 3)),
        "quaternion": q / np.linalg.norm(q, axis=-1, keepdims=True),
    }


def write(path, scene, samples, **kw):
    io.write_run(path, scene, samples, engine_version="0.1.0", git_revision="abc1234", **kw)


def sha256(path):
    return hashlib.sha256(open(path, "rb").read()).hexdigest()


# ------------------------------------------------------------------ contents


def test_round_trip_values_dims_and_coordinates(tmp_path):
    samples = body_samples(SLIT_PAIR)
    path = tmp_path / "run.nc"
    write(path, SLIT_PAIR, samples)
    ds = io.read_run(path)
    for name, array in samples.items():
        assert np.array_equal(ds[name].values, array, equal_nan=True), name
        assert ds[name].dims == io.VARIABLES[name].dims
    assert ds["time"].dtype == np.float64  # not decoded as a calendar time or a timedelta
    assert list(ds["component"].values) == ["x", "y", "z"]
    assert list(ds["quaternion_component"].values) == ["q0", "q1", "q2", "q3"]
    assert list(ds["body"].values) == [0, 1]
    assert np.array_equal(ds["y"].values, np.arange(7) + 0.5)  # bin centres 0.5 ... Ly - 0.5


def test_the_scenes_labels_are_attributes_of_the_run_file(tmp_path):
    labelled = scene_from_dict({"box": [6, 5, 4], "run": {"steps": 30, "sample_every": 10},
                                "labels": {"beta": -4.0, "Ly": 5, "walls": "slit", "wall_potential": False}})
    write(tmp_path / "run.nc", labelled, fluid_samples(labelled))
    assert io.labels_of_run(io.read_run(tmp_path / "run.nc")) == {"beta": -4.0, "Ly": 5, "walls": "slit",
                                                                  "wall_potential": 0}
    write(tmp_path / "plain.nc", FLUID_ONLY, fluid_samples(FLUID_ONLY))
    assert io.labels_of_run(io.read_run(tmp_path / "plain.nc")) == {}


def test_every_variable_and_coordinate_has_units_and_long_name(tmp_path):
    path = tmp_path / "run.nc"
    write(path, SLIT_PAIR, body_samples(SLIT_PAIR))
    with netCDF4.Dataset(path) as nc:  # the raw file, not xarray's view of it
        assert set(nc.variables) == {
            "time", "time_bounds", "component", "y", "body", "quaternion_component", "temperature", "momentum",
            "velocity_profile", "position", "orientation", "velocity", "angular_velocity", "quaternion",
            "bz", "bx", "B1", "beta",
        }
        for name, var in nc.variables.items():
            if name != "time_bounds":  # bounds inherit the attributes of their coordinate (CF 7.1)
                assert var.getncattr("units") == "1" and var.getncattr("long_name"), name  # MPC units
            # missing values only where the t = 0 sample has none
            assert ("_FillValue" in var.ncattrs()) == (name in ("temperature", "velocity_profile")), name
        assert "MPC time unit" in nc["time"].mpc_units and "a (MPC cell size)" == nc["position"].mpc_units
        assert nc["temperature"].long_name.startswith("fluid temperature, kT units")
        assert "MPC units" in nc.mpc_unit_system


def test_interval_means_have_time_bounds(tmp_path):
    """The velocity profile is a mean over each sampling interval, the other variables are
    values at the sample's time: cell_methods and the time coordinate's bounds say so."""
    path = tmp_path / "run.nc"
    write(path, SLIT_PAIR, body_samples(SLIT_PAIR))
    ds = io.read_run(path)
    assert ds["velocity_profile"].attrs["cell_methods"] == "time: mean"
    assert all("cell_methods" not in ds[name].attrs for name in ("temperature", "momentum", "position"))
    assert ds["time"].attrs["bounds"] == "time_bounds"
    interval = SLIT_PAIR.run.sample_every * SLIT_PAIR.fluid.dt
    assert np.allclose(ds["time_bounds"][:, 1], ds["time"]) and np.allclose(
        ds["time_bounds"][1:, 1] - ds["time_bounds"][1:, 0], interval)
    assert list(ds["time_bounds"][0].values) == [0.0, 0.0]  # the initial state ends no interval


def test_the_first_sample_is_the_initial_state(tmp_path):
    """Every run file starts at t = 0; what is undefined there (the interval mean before it,
    the temperature of a collision) is missing, as NaN and _FillValue, and nothing else is."""
    path = tmp_path / "run.nc"
    write(path, SLIT_PAIR, body_samples(SLIT_PAIR))
    ds = io.read_run(path)
    assert ds["time"].values[0] == 0.0
    assert np.isnan(ds["temperature"][0]) and np.isnan(ds["velocity_profile"][0]).all()
    assert all(np.isfinite(ds[name][0]).all() for name in ("momentum", "position", "orientation", "velocity"))
    assert np.isfinite(ds["temperature"][1:]).all() and np.isfinite(ds["velocity_profile"][1:]).all()
    assert ds["velocity_profile"].mean("time").notnull().all()  # xarray skips the missing t = 0


def test_global_attributes_provenance_and_scene(tmp_path):
    path = tmp_path / "run.nc"
    write(path, SLIT_PAIR, body_samples(SLIT_PAIR), extra_attrs={"threads": 2, "note": "test", "flag": True})
    ds = io.read_run(path)
    a = ds.attrs
    assert a["Conventions"] == "CF-1.10" and a["title"]
    assert a["source"] == "squirmer-mpc engine 0.1.0" and a["engine_version"] == "0.1.0"
    assert a["git_revision"] == "abc1234"
    for key, value in io.scene_attrs(SLIT_PAIR).items():
        assert np.array_equal(a[key], value), key
    assert (a["threads"], a["note"], a["flag"]) == (2, "test", 1)
    assert "python -m engine run" in a["history"] and not any("date" in k.lower() for k in a)
    assert io.scene_of_run(ds) == SLIT_PAIR
    assert io.scene_of_run(path) == SLIT_PAIR


def test_fluid_only_run_has_no_body_dimensions(tmp_path):
    path = tmp_path / "fluid.nc"
    write(path, FLUID_ONLY, fluid_samples(FLUID_ONLY, n=3))
    ds = io.read_run(path)
    assert set(ds.dims) == {"time", "component", "y", "nv"}  # nv: the two time bounds
    assert ds.attrs["n_bodies"] == 0 and ds["velocity_profile"].shape == (3, 5, 3)


def test_same_inputs_give_the_same_bytes(tmp_path):
    """No timestamps anywhere: two writes a second apart are byte-identical."""
    samples = body_samples(SLIT_PAIR)
    write(tmp_path / "a.nc", SLIT_PAIR, samples)
    time.sleep(1.1)
    write(tmp_path / "b.nc", SLIT_PAIR, samples)
    assert sha256(tmp_path / "a.nc") == sha256(tmp_path / "b.nc")
    # and the check can fail: one changed value changes the bytes
    samples["temperature"][3] += 1e-15
    write(tmp_path / "c.nc", SLIT_PAIR, samples)
    assert sha256(tmp_path / "a.nc") != sha256(tmp_path / "c.nc")


# ------------------------------------------------------------------ atomic write


def test_failed_write_leaves_no_file_and_keeps_the_old_one(tmp_path, monkeypatch):
    path = tmp_path / "run.nc"
    write(path, FLUID_ONLY, fluid_samples(FLUID_ONLY, n=3))
    before = sha256(path)
    real_to_netcdf = xr.Dataset.to_netcdf

    def crash_after_writing(self, target, *args, **kwargs):
        real_to_netcdf(self, target, *args, **kwargs)  # the temporary file is complete ...
        raise OSError("disk full")  # ... and then the process fails

    monkeypatch.setattr(xr.Dataset, "to_netcdf", crash_after_writing)
    with pytest.raises(OSError, match="disk full"):
        write(path, FLUID_ONLY, fluid_samples(FLUID_ONLY, n=3, seed=5))
    assert sha256(path) == before
    assert sorted(os.listdir(tmp_path)) == ["run.nc"]  # the .tmp is gone


def test_write_goes_through_the_temporary_name(tmp_path, monkeypatch):
    seen = []
    real_replace = os.replace

    def spy(src, dst):
        seen.append((os.fspath(src), os.fspath(dst), os.path.exists(dst)))
        real_replace(src, dst)

    monkeypatch.setattr(io.os, "replace", spy)
    path = tmp_path / "run.nc"
    write(path, FLUID_ONLY, fluid_samples(FLUID_ONLY, n=3))
    assert len(seen) == 1 and seen[0][1:] == (str(path), False)
    assert seen[0][0].startswith(str(path) + ".") and seen[0][0].endswith(".tmp")


# ------------------------------------------------------------------ bad samples


@pytest.mark.parametrize(
    "change, message",
    [
        (lambda s: s.pop("temperature"), r"lack the variables \['temperature'\] that the scene's run.record"),
        (lambda s: s.update(pressure=np.zeros(3)), r"unknown samples \['pressure'\]: declare them"),
        (lambda s: s.update(momentum=np.zeros((3, 2))), r"samples\['momentum'\] has shape \(3, 2\); expected \(time=3, component=3\)"),
        (lambda s: s.update(velocity_profile=np.zeros((3, 6, 3))), r"expected \(time=3, y=5, component=3\)"),
        (lambda s: s.update(temperature=np.zeros(4)), r"samples\['temperature'\] has shape \(4,\)"),
        (lambda s: s.update(time=np.array([0.0, 0.2, 0.2])), r"must increase strictly"),
        (lambda s: s.update(time=np.array([0.2, 0.4, 0.6])), r"the first sample must be the initial state at time 0"),
        (lambda s: s["temperature"].__setitem__(0, 1.0), r"samples\['temperature'\] at time 0 = 1.0: .* must be NaN"),
        (lambda s: s["velocity_profile"].__setitem__(0, 0.0), r"samples\['velocity_profile'\] at time 0"),
        (lambda s: s.update(position=np.zeros((3, 1, 3))), r"body variable but the scene has no bodies"),
        (lambda s: s.update(temperature=np.array(["a", "b", "c"])), r"expected a numeric array"),
    ],
)
def test_bad_samples_are_refused(tmp_path, change, message):
    samples = fluid_samples(FLUID_ONLY, n=3)
    change(samples)
    with pytest.raises(ValueError, match=message):
        write(tmp_path / "run.nc", FLUID_ONLY, samples)
    assert not os.listdir(tmp_path)


def test_body_arrays_must_match_the_number_of_bodies(tmp_path):
    samples = body_samples(SLIT_PAIR)
    samples["quaternion"] = samples["quaternion"][:, :1]
    with pytest.raises(ValueError, match=r"expected \(time=10, body=2, quaternion_component=4\)"):
        write(tmp_path / "run.nc", SLIT_PAIR, samples)


def test_extra_attrs_may_not_override_and_must_be_netcdf_safe(tmp_path):
    samples = fluid_samples(FLUID_ONLY, n=3)
    for key in ("fluid_density", "git_revision", "Conventions"):
        with pytest.raises(ValueError, match=f"extra_attrs\\['{key}'\\] would override"):
            write(tmp_path / "run.nc", FLUID_ONLY, samples, extra_attrs={key: 1})
    with pytest.raises(ValueError, match="netCDF attributes must be"):
        write(tmp_path / "run.nc", FLUID_ONLY, samples, extra_attrs={"nested": {"a": 1}})


# ------------------------------------------------------------------ the registry


def test_a_new_variable_is_one_register_line(tmp_path, monkeypatch):
    monkeypatch.setattr(io, "VARIABLES", dict(io.VARIABLES))
    io.register_variable("kinetic_energy", ("time",), io.ENERGY, "kinetic energy of the fluid")
    io.register_variable("wall_stress", ("time", "wall", "component"), "m per MPC time unit^2", "stress on each wall")
    samples = fluid_samples(FLUID_ONLY, n=3)
    samples["kinetic_energy"] = np.arange(3.0)
    samples["wall_stress"] = np.ones((3, 2, 3))
    write(tmp_path / "run.nc", FLUID_ONLY, samples)
    ds = io.read_run(tmp_path / "run.nc")
    assert ds["kinetic_energy"].attrs == {"units": "1", "mpc_units": io.ENERGY,
                                          "long_name": "kinetic energy of the fluid"}
    assert ds["wall_stress"].dims == ("time", "wall", "component") and ds.sizes["wall"] == 2


def test_register_refuses_conflicts_and_bad_dims(monkeypatch):
    monkeypatch.setattr(io, "VARIABLES", dict(io.VARIABLES))
    io.register_variable("time", ("time",), io.TIME, io.VARIABLES["time"].long_name)  # identical: fine
    with pytest.raises(ValueError, match="already registered"):
        io.register_variable("time", ("time",), "s", "seconds")
    with pytest.raises(ValueError, match="first dimension must be 'time'"):
        io.register_variable("profile", ("y",), io.VELOCITY, "a profile")
    with pytest.raises(ValueError, match="units and long_name"):
        io.register_variable("thing", ("time",), "", "a thing")


# ------------------------------------------------------------------ provenance


def test_engine_version_is_the_package_version():
    assert provenance.engine_version() == engine.__version__


def test_git_revision_in_the_repository():
    revision = provenance.git_revision()
    head = subprocess.run(
        ["git", "-C", str(provenance.ENGINE_DIR), "rev-parse", "--short", "HEAD"], capture_output=True, text=True
    ).stdout.strip()
    if not head:
        pytest.skip("the tests run outside a git checkout")
    assert re.fullmatch(r"[0-9a-f]{4,40}(-dirty)?", revision)
    assert revision.removesuffix("-dirty") == head


def test_git_revision_dirty_flag_sees_only_the_engine(tmp_path, monkeypatch):
    repo = tmp_path / "repo"
    (repo / "engine").mkdir(parents=True)
    (repo / "engine" / "a.py").write_text("x = 1\n")
    (repo / "README").write_text("hi\n")
    git = ["git", "-C", str(repo), "-c", "user.name=t", "-c", "user.email=t@t"]
    subprocess.run([*git, "init", "-q"], check=True)
    subprocess.run([*git, "add", "."], check=True)
    subprocess.run([*git, "commit", "-q", "-m", "init"], check=True)
    monkeypatch.setattr(provenance, "ENGINE_DIR", repo / "engine")
    clean = provenance.git_revision()
    assert re.fullmatch(r"[0-9a-f]{4,40}", clean)
    (repo / "README").write_text("changed outside the engine\n")
    assert provenance.git_revision() == clean
    (repo / "engine" / "a.py").write_text("x = 2\n")
    assert provenance.git_revision() == clean + "-dirty"


def test_git_revision_never_raises(tmp_path, monkeypatch):
    monkeypatch.setattr(provenance, "ENGINE_DIR", tmp_path)  # not a repository
    monkeypatch.setenv("GIT_CEILING_DIRECTORIES", str(tmp_path.parent))
    assert provenance.git_revision() == "unknown"
    monkeypatch.setattr(provenance, "ENGINE_DIR", provenance.Path(engine.__file__).parent)
    monkeypatch.setenv("PATH", str(tmp_path))  # no git executable at all
    assert provenance.git_revision() == "unknown"


def test_source_hash_follows_the_engine_sources_only(tmp_path, monkeypatch):
    copy = tmp_path / "engine"
    shutil.copytree(provenance.ENGINE_DIR, copy, ignore=shutil.ignore_patterns("__pycache__"))
    assert re.fullmatch(r"[0-9a-f]{64}", provenance.source_hash())
    monkeypatch.setattr(provenance, "ENGINE_DIR", copy)
    original = provenance.source_hash()
    assert provenance.source_hash() == original  # stable
    (copy / "notes.txt").write_text("not a source\n")
    (copy / "__pycache__").mkdir(exist_ok=True)
    (copy / "__pycache__" / "junk.py").write_text("cached\n")
    assert provenance.source_hash() == original
    schema = json.loads((copy / "scene.schema.json").read_text())
    schema["description"] = "reworded"
    (copy / "scene.schema.json").write_text(json.dumps(schema, indent=1))
    assert provenance.source_hash() == original  # the schema's prose and layout do not count
    schema["properties"]["fluid"]["properties"]["angle"]["default"] = 120.0
    (copy / "scene.schema.json").write_text(json.dumps(schema))
    changed_json = provenance.source_hash()
    assert changed_json != original  # a default does
    (copy / "io.py").write_text((copy / "io.py").read_text() + "x = 1\n")
    assert provenance.source_hash() not in (original, changed_json)


def _edited(copy, name, old, new):
    path = copy / name
    text = path.read_text()
    assert old in text, (name, old)
    path.write_text(text.replace(old, new, 1))


def test_source_hash_ignores_prose_and_follows_behaviour(tmp_path, monkeypatch):
    """Comments, docstrings and the wording of warnings, errors and logs leave finished runs
    and checkpoints valid; a change of a kernel, a constant or an option name does not."""
    copy = tmp_path / "engine"
    shutil.copytree(provenance.ENGINE_DIR, copy, ignore=shutil.ignore_patterns("__pycache__"))
    monkeypatch.setattr(provenance, "ENGINE_DIR", copy)
    original = provenance.source_hash()
    cache = copy / "__pycache__" / "behaviour-hashes.json"
    stored = json.loads(cache.read_text())
    stored["algorithm"] = "an older way of hashing"
    stored["files"] = {key: "0" * 64 for key in stored["files"]}  # digests of that older way
    cache.write_text(json.dumps(stored))
    assert provenance.source_hash() == original  # a cache of another algorithm is not trusted
    _edited(copy, "collision.py", "def block_rules(", "# a comment\ndef block_rules(")
    _edited(copy, "collision.py", '"""SRD: v_cm and R;', '"""Plain SRD: v_cm and R;')
    _edited(copy, "runner.py", '"%d steps in %.1f s: %.1f ns per particle-step with %d threads"',
            '"%d steps done in %.1f s: %.1f ns per particle-step, %d threads"')
    _edited(copy, "cli.py", "must be at least 1", "has to be 1 or more")
    assert provenance.source_hash() == original
    for name, old, new in [("collision.py", "inv = 1.0 / n", "inv = 0.5 / n"),  # a kernel
                           ("rng.py", "_M0 = uint64(0xD2511F53)", "_M0 = uint64(0xD2511F55)"),  # a constant
                           ("rng.py", "ROTATION_AXIS = 2", "ROTATION_AXIS = 9"),  # a random stream
                           ("simulation.py", '"srd+a"', '"srda"')]:  # an option name
        _edited(copy, name, old, new)
        changed = provenance.source_hash()
        assert changed != original, (name, old)
        original = changed


def test_two_writers_of_one_path_use_different_temporaries(tmp_path):
    """Concurrent writers of the same file never share (and break) one temporary."""
    from engine.atomic import atomic_path

    path = tmp_path / "run.nc"
    with atomic_path(path) as first, atomic_path(path) as second:
        assert first != second
        for name in (first, second):
            with open(name, "w") as f:
                f.write(name)
    assert path.read_text() == first  # the outer writer finished last
    assert sorted(os.listdir(tmp_path)) == ["run.nc"]


SLIT_PAIR_FLOW = scene_from_dict({**SLIT_PAIR.to_dict(), "run": {
    **SLIT_PAIR.to_dict()["run"], "flow_field": {"extent": 3, "spacing": 1, "body": 1, "block_samples": 4}}})


def flow_blocks(n_blocks=2, seed=2):
    """Block sums (blocks, 3, n_rho = 3, n_z = 6) of SLIT_PAIR_FLOW's run.flow_field."""
    return np.random.default_rng(seed).uniform(0, 5, (n_blocks, 3, 3, 6))


def test_the_flow_field_is_three_variables_on_its_grid_with_bounds(tmp_path):
    path = tmp_path / "run.nc"
    blocks = flow_blocks()
    write(path, SLIT_PAIR_FLOW, body_samples(SLIT_PAIR_FLOW), flow_field=blocks)
    ds = io.read_run(path)
    for k, name in enumerate(("flow_count", "flow_v_rho_sum", "flow_v_z_sum")):
        assert ds[name].dims == ("flow_block", "flow_rho", "flow_z") and np.array_equal(ds[name].values, blocks[:, k])
        assert "body 1, a snapshot every 10 steps" in ds[name].attrs["long_name"]
    assert list(ds["flow_rho"].values) == [0.5, 1.5, 2.5] and list(ds["flow_z"].values) == [-2.5, -1.5, -0.5, 0.5, 1.5, 2.5]
    assert ds["flow_z"].attrs["bounds"] == "flow_z_bounds" and list(ds["flow_z_bounds"].values[0]) == [-3.0, -2.0]
    write(tmp_path / "none.nc", SLIT_PAIR_FLOW, body_samples(SLIT_PAIR_FLOW), flow_field=flow_blocks(0))
    assert io.read_run(tmp_path / "none.nc")["flow_count"].shape == (0, 3, 6)  # no complete block yet
    write(tmp_path / "plain.nc", SLIT_PAIR, body_samples(SLIT_PAIR))
    assert "flow_count" not in io.read_run(tmp_path / "plain.nc")  # the scene did not ask for it


@pytest.mark.parametrize("scene, blocks, message", [
    (SLIT_PAIR_FLOW, None, "the scene records run.flow_field: write_run needs its blocks"),
    (SLIT_PAIR, flow_blocks(), "flow_field given but the scene's run.flow_field is not set"),
    (SLIT_PAIR_FLOW, np.zeros((2, 3, 6, 3)), "flow_field has shape (2, 3, 6, 3); expected (blocks, 3, 3, 6)"),
])
def test_a_flow_field_that_does_not_match_the_scene_is_refused(tmp_path, scene, blocks, message):
    with pytest.raises(ValueError, match=re.escape(message)):
        write(tmp_path / "run.nc", scene, body_samples(scene), flow_field=blocks)
    assert not (tmp_path / "run.nc").exists()


@pytest.mark.parametrize("scene", ["slit pair", "with a flow field"])
def test_a_cf_checker_accepts_the_run_file(tmp_path, scene):
    """The IOOS compliance checker (CF 1.10) finds nothing but one named exception: the time
    coordinate is in MPC time units, not a calendar time ("<unit> since <epoch>"), so it
    carries no standard_name "time" (which would demand calendar units)."""
    from compliance_checker.runner import CheckSuite, ComplianceChecker

    path = tmp_path / "run.nc"
    if scene == "slit pair":
        write(path, SLIT_PAIR, body_samples(SLIT_PAIR))
    else:
        write(path, SLIT_PAIR_FLOW, body_samples(SLIT_PAIR_FLOW), flow_field=flow_blocks())
    CheckSuite.load_all_available_checkers()
    report = tmp_path / "report.json"
    ComplianceChecker.run_checker(str(path), ["cf:1.10"], 0, "normal", output_filename=str(report),
                                  output_format="json")
    result = json.loads(report.read_text())["cf:1.10"]
    failed = [message for check in result["high_priorities"] + result["medium_priorities"]
              if check["value"][0] < check["value"][1] for message in check["msgs"]]
    assert all(m == "Coordinate variable 'time' should have standard_name='time', found: 'None'"
                          for m in failed), failed


def test_per_body_parameters_are_variables_on_body(tmp_path):
    path = tmp_path / "run.nc"
    write(path, SLIT_PAIR, body_samples(SLIT_PAIR))
    ds = io.read_run(path)
    for name, get in (("bz", lambda b: b.bz), ("bx", lambda b: b.bx), ("B1", lambda b: b.B1),
                      ("beta", lambda b: b.beta)):
        assert ds[name].dims == ("body",) and list(ds[name].values) == [get(b) for b in SLIT_PAIR.bodies], name
    assert ds["bz"].attrs["mpc_units"] == io.LENGTH
    write(tmp_path / "fluid.nc", FLUID_ONLY, fluid_samples(FLUID_ONLY, n=3))
    assert "bz" not in io.read_run(tmp_path / "fluid.nc")
