"""Rigid bodies in the fluid: conservation, coverage of the ghost cells, output, reproducibility."""

import os
import subprocess
import sys
import warnings

import numba
import numpy as np
import pytest
import xarray as xr
import yaml

from engine import coupling, geometry
from engine.scene import load_scene
from engine.simulation import Simulation

from conftest import make_scene

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _pair_scene(**kw):
    # two squirmers side by side, 0.1 apart beyond their steric shells: the steric force acts
    # once they touch; one is a pusher, one a puller, so every coupling term is exercised
    bodies = [
        {"bz": 3, "bx": 2, "B1": 0.05, "beta": -2, "position": [5.5, 6.5, 8.0], "orientation": [0.3, 0.1, 1]},
        {"bz": 3, "bx": 2, "B1": 0.05, "beta": 3, "position": [10.2, 6.5, 8.0], "orientation": [-0.3, 0, 1]},
    ]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return make_scene(box=(16, 13, 16), bodies=bodies, **kw)


@pytest.mark.parametrize("thermostat", ["none", "mbs"])
def test_total_momentum_of_fluid_and_bodies_is_conserved(thermostat):
    sim = Simulation(_pair_scene(thermostat=thermostat))
    sim.v += np.array([0.05, -0.02, 0.03])
    p0 = sim.momentum()
    for _ in range(30):
        sim.do_step()
        assert np.linalg.norm(sim.momentum() - p0) <= 1e-12 * np.linalg.norm(p0)
    # the bodies did take part: they gained momentum from the fluid
    assert np.linalg.norm(sim.bodies.U) > 1e-3


def test_listed_cells_cover_every_point_of_every_body():
    sim = Simulation(_pair_scene())
    b = sim.bodies
    shift = np.array([0.37, 0.81, 0.05])
    g = sim.geometry
    flags = np.zeros(g.ncells, dtype=np.uint8)
    listed = np.empty(g.ncells, dtype=np.int64)
    pack = np.zeros((b.n, coupling.NPACK))
    b.fill_pack(pack)
    n = coupling.mark_body_cells(pack, *shift, g, flags, listed)
    rng = np.random.default_rng(4)
    pts = rng.uniform(0, 1, (200_000, 3)) * sim.box
    inside = pts[b.inside(pts)]
    assert len(inside) > 1000
    cell_of = np.array([geometry.cell_of_box_position(p[0], p[1], p[2], *shift, g) for p in inside])
    assert np.all(flags[cell_of] == 1)
    assert np.all(np.diff(listed[:n]) > 0)  # ascending: a fixed reduction order


def test_no_fluid_starts_inside_a_body():
    sim = Simulation(_pair_scene())
    assert not np.any(sim.bodies.inside(sim.x))
    # and the fluid fills the rest at the mean density
    volume = np.prod(sim.box) - sum(4 / 3 * np.pi * bz * bx**2 for bz, bx in zip(sim.bodies.bz, sim.bodies.bx))
    assert sim.n_particles == pytest.approx(10 * volume, rel=3 / np.sqrt(10 * volume))


def test_bounce_back_keeps_the_fluid_out_of_the_bodies():
    sim = Simulation(_pair_scene(thermostat="mbs"))
    for _ in range(20):
        sim.do_step()
    # a particle bounced at t + h/2 may graze the body again by at most |v| h/2 of penetration
    frac_inside = sim.bodies.inside(sim.x).mean()
    assert frac_inside < 2e-3


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="needs 2 threads")
def test_bodies_are_bit_identical_for_any_thread_count():
    scene = _pair_scene(thermostat="mbs")
    out = []
    for threads in (1, 2):
        numba.set_num_threads(threads)
        sim = Simulation(scene)
        for _ in range(12):
            sim.do_step()
        out.append((sim.x.copy(), sim.v.copy(), sim.bodies.C.copy(), sim.bodies.L.copy()))
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    for a, b in zip(*out):
        assert np.array_equal(a, b)


def test_run_file_holds_the_body_trajectories(tmp_path):
    d = _pair_scene(steps=20, sample_every=5, thermostat="mbs").to_dict()
    scene = tmp_path / "pair.yaml"
    scene.write_text(yaml.safe_dump(d))
    out = tmp_path / "pair.nc"
    r = subprocess.run([sys.executable, "-m", "engine", "run", str(scene), "--out", str(out), "--quiet"],
                       cwd=REPO, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    ds = xr.open_dataset(out)
    for name in ("position", "orientation", "velocity", "angular_velocity"):
        # the initial state, then one sample per 5 steps
        assert ds[name].dims == ("time", "body", "component") and ds[name].shape == (5, 2, 3)
        assert "units" in ds[name].attrs
    assert ds["quaternion"].shape == (5, 2, 4)
    # the first sample is the scene's initial state: bodies where the scene put them, at rest
    initial = ds.isel(time=0)
    loaded = load_scene(scene)
    assert float(initial["time"]) == 0.0 and np.isnan(initial["temperature"])
    assert np.isnan(initial["velocity_profile"]).all() and np.isfinite(ds["temperature"][1:]).all()
    assert np.array_equal(initial["position"].values, [b.position for b in loaded.bodies])
    assert np.allclose(initial["orientation"].values, [b.orientation for b in loaded.bodies], atol=1e-15)
    assert not initial["velocity"].values.any() and not initial["angular_velocity"].values.any()
    assert not np.array_equal(ds["position"][1].values, initial["position"].values)  # and then they move
    e = ds["orientation"].values
    assert np.allclose(np.linalg.norm(e, axis=-1), 1.0, atol=1e-12)
    q = ds["quaternion"].values
    assert np.allclose(np.linalg.norm(q, axis=-1), 1.0, atol=1e-12)


def test_temperature_sample_counts_only_cells_with_fluid():
    """Cells that hold only ghost particles (inside a body, or a body beside a wall) have no
    fluid temperature: the sample must leave them out on the body-cell path as elsewhere."""
    sim = Simulation(_pair_scene(thermostat="mbs"))
    for _ in range(3):
        sim.do_step()
    for name, operation in sim.phases():
        operation(True)
        if name.startswith("collide body cells"):
            break
    now = sim._body_cells_now
    listed = now.cells[:now.n]
    empty = sim.cell_start[listed + 1] == sim.cell_start[listed]
    assert empty.sum() > 10  # the bodies' interiors hold no fluid
    assert np.all(now.heat[:now.n][empty] == 0.0)
    fluid_cells = now.heat[:now.n][~empty]
    assert np.all(fluid_cells[:, 1] >= 0.0) and np.mean(fluid_cells[:, 1] > 0.0) > 0.9
