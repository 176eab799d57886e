"""Aggregation (analysis/aggregate.py) on synthetic run and observables files."""

import numpy as np
import pytest
import xarray as xr

from analysis import aggregate
from analysis.sweep import BOOLEAN_PARAMETERS, GRID_PARAMETERS, canonical_point, run_labels, run_path
from engine.io import LABEL_PREFIX
from analysis.theory import swim_speed

BASE = {
    "aspect": 2, "bx": 2, "beta": 4, "B1": 0.05, "Ly": 5, "walls": "slit", "wall_potential": True,
    "L_factor": 8, "theta0_over_pi": 0.375, "dcm_over_bz": 3, "duration": 3,
}  # fmt: skip


def point(**changes):
    return canonical_point({**BASE, **changes})


def observables(p, seed_index, tau, cos, ds, speed):
    """A run's observables in the layout of reduce_run."""
    tau = np.asarray(tau, float)
    speed = np.broadcast_to(np.asarray(speed, float), tau.shape)
    attrs = {k: (int(v) if k in BOOLEAN_PARAMETERS else v) for k, v in p.items()}
    attrs |= {"run": run_path(p, seed_index), "seed_index": seed_index, "engine_version": "test"}
    return xr.Dataset(
        {
            "cos_theta": ("tau", np.broadcast_to(cos, tau.shape).astype(float)),
            "surface_distance": ("tau", np.broadcast_to(ds, tau.shape).astype(float)),
            "swimming_speed": (("tau", "body"), np.stack([speed, speed], axis=1)),
        },
        coords={"tau": tau},
        attrs=attrs,
    )


def test_common_axis():
    tau = aggregate.common_axis(3.0, 20)
    assert tau[0] == 0 and tau[-1] == 3.0 and len(tau) == 61
    assert tau[7] == 0.35  # rounded: equal axes compare equal
    assert len(aggregate.common_axis(2.99, 20)) == 60


def test_seed_statistics_and_the_common_axis():
    rng = np.random.default_rng(1)
    runs, values = [], {}
    for beta in (-4, 0, 4):
        for seed in range(4):
            # each run sampled on its own grid; a linear function interpolates exactly
            tau = np.sort(np.concatenate([[0.0], rng.uniform(0, 3.02, 80), [3.02]]))
            slope, offset = rng.normal(0, 0.1), 0.5 + 0.1 * beta + rng.normal(0, 0.05)
            values[(beta, seed)] = (slope, offset)
            runs.append(observables(point(beta=beta), seed, tau, offset + slope * tau, 1 + beta**2 + 0 * tau, 0.8))
    out = aggregate.aggregate_timeseries(runs, samples_per_time_unit=20)
    assert out["cos_theta"].dims == (*GRID_PARAMETERS, "seed", "tau")
    assert out.sizes["beta"] == 3 and out.sizes["seed"] == 4 and out.sizes["aspect"] == 1
    tau = out["tau"].values
    for beta in (-4, 0, 4):
        expected = np.array([values[(beta, s)][1] + values[(beta, s)][0] * tau for s in range(4)])
        sel = out.sel(beta=beta).squeeze([d for d in GRID_PARAMETERS if d != "beta"])
        np.testing.assert_allclose(sel["cos_theta"].values, expected, atol=1e-12)
        np.testing.assert_allclose(sel["cos_theta_mean"], expected.mean(axis=0), atol=1e-12)
        np.testing.assert_allclose(sel["cos_theta_std"], expected.std(axis=0, ddof=1), atol=1e-12)
        assert (sel["cos_theta_count"] == 4).all()
        np.testing.assert_allclose(sel["surface_distance_mean"], 1 + beta**2)
        np.testing.assert_allclose(sel["swimming_speed_mean"], 0.8)


def test_a_sparse_sweep_leaves_unrun_combinations_empty():
    tau = np.linspace(0, 3, 31)
    runs = [observables(point(beta=b), s, tau, 0.5, 1.0, 0.8) for b in (0, 4) for s in range(2)]
    runs += [observables(point(theta0_over_pi=t), s, tau, 0.7, 1.0, 0.8) for t in (0.125, 0.25) for s in range(2)]
    out = aggregate.aggregate_timeseries(runs, 10)
    count = out["cos_theta_count"].isel(tau=5)
    assert int(count.sel(beta=4.0, theta0_over_pi=0.375).squeeze()) == 2
    assert int(count.sel(beta=0.0, theta0_over_pi=0.125).squeeze()) == 0  # no study asked for it
    assert np.isnan(out["cos_theta_mean"].sel(beta=0.0, theta0_over_pi=0.125)).all()
    assert int((count > 0).sum()) == 4  # (0, 3/8), (4, 3/8), (4, 1/8), (4, 1/4)


def test_a_single_seed_has_no_spread_and_a_short_run_ends_early():
    runs = [
        observables(point(), 0, np.linspace(0, 3, 61), 0.9, 1.0, 0.8),
        observables(point(), 1, np.linspace(0, 1.5, 31), 0.7, 1.0, 0.8),
    ]
    out = aggregate.aggregate_timeseries(runs, 20).squeeze(list(GRID_PARAMETERS))
    assert list(out["cos_theta_count"].sel(tau=[1.0, 2.0]).values) == [2, 1]
    assert float(out["cos_theta_mean"].sel(tau=2.0)) == pytest.approx(0.9)
    assert np.isnan(float(out["cos_theta_std"].sel(tau=2.0)))
    assert float(out["cos_theta_std"].sel(tau=1.0)) == pytest.approx(np.std([0.9, 0.7], ddof=1))


def test_the_same_run_twice_is_an_error():
    run = observables(point(), 0, np.linspace(0, 3, 11), 0.9, 1.0, 0.8)
    with pytest.raises(aggregate.AggregationError, match="same grid point and seed"):
        aggregate.aggregate_timeseries([run, run.copy()], 20)


def test_netcdf_round_trip(tmp_path):
    tau = np.linspace(0, 3, 31)
    runs = [observables(point(walls=w), s, tau, 0.5 + s, 1.0, 0.8) for w in ("slit", "none") for s in range(2)]
    out = aggregate.aggregate_timeseries(runs, 10)
    aggregate.write_netcdf(out, tmp_path / "timeseries.nc")
    back = aggregate.open_timeseries(tmp_path / "timeseries.nc")
    assert back["wall_potential"].dtype == bool and back["walls"].values.tolist() == ["none", "slit"]
    xr.testing.assert_allclose(back["cos_theta_mean"], out["cos_theta_mean"])
    assert not list(tmp_path.glob("*.tmp"))


# --- reduce_run: one engine run file (contract layout) -> observables ---------------------------------


def contract_run(p, seed_index, times, e1, e2, c1, c2, u1, u2, labelled_point=None):
    """A run file with the engine contract's layout (time, body, component), two bodies; the
    first of `times` is the initial state (0 in the engine's files). Its labels (the
    attributes label_<name>) name `labelled_point` (default: p) and seed_index, as the
    sweep's scenes do; labelled_point={} leaves them out."""
    labels = run_labels(p if labelled_point is None else labelled_point, seed_index) if labelled_point != {} else {}
    bz, bx = p["aspect"] * p["bx"], p["bx"]
    stack = lambda a, b: np.stack([np.asarray(a, float), np.asarray(b, float)], axis=1)  # noqa: E731
    n = len(times)
    return xr.Dataset(
        {
            "position": (("time", "body", "component"), stack(c1, c2)),
            "orientation": (("time", "body", "component"), stack(e1, e2)),
            "velocity": (("time", "body", "component"), stack(u1, u2)),
            "angular_velocity": (("time", "body", "component"), np.zeros((n, 2, 3))),
            "quaternion": (("time", "body", "quaternion_component"), np.tile([1.0, 0, 0, 0], (n, 2, 1))),
            "temperature": ("time", np.ones(n)),
            "bz": ("body", np.array([bz, bz])),
            "bx": ("body", np.array([bx, bx])),
            "B1": ("body", np.array([p["B1"]] * 2)),
            "beta": ("body", np.array([p["beta"]] * 2)),
        },
        coords={"time": np.asarray(times, float), "body": [0, 1], "component": ["x", "y", "z"]},
        attrs={
            "box": np.array([32, p["Ly"], 32]),
            "walls": p["walls"],
            "run_seed": 123,
            "engine_version": "test",
            "git_revision": "abc",
            **{f"{LABEL_PREFIX}{k}": int(v) if isinstance(v, bool) else v for k, v in labels.items()},
        },
    )


def test_reduce_run_puts_cos_theta_and_speed_on_the_reduced_time():
    pytest.importorskip("analysis.observables")
    p = point()
    times = np.arange(0, 11) * 10.0  # the initial state, then 10 samples
    angle = np.linspace(0.3, 1.2, 11)
    e1 = np.stack([np.cos(angle), 0 * angle, np.sin(angle)], axis=1)
    e2 = e1 * [-1, 1, 1]
    c1 = np.tile([10.0, 2.5, 16.0], (11, 1))
    c2 = np.tile([22.0, 2.5, 16.0], (11, 1))
    U0 = swim_speed(4.0, 2.0, 0.05)
    u1, u2 = 0.8 * U0 * e1, 0.6 * U0 * e2
    out = aggregate.reduce_run(contract_run(p, 2, times, e1, e2, c1, c2, u1, u2), run_path(p, 2))
    np.testing.assert_allclose(out["tau"].values, times * U0 / 8.0)
    assert out["tau"].values[0] == 0.0
    np.testing.assert_allclose(out["cos_theta"].values, -np.cos(2 * angle), atol=1e-12)
    np.testing.assert_allclose(out["swimming_speed"].values, np.tile([0.8, 0.6], (11, 1)), atol=1e-12)
    assert out.attrs["seed_index"] == 2 and out.attrs["beta"] == 4.0 and out.attrs["wall_potential"] == 1


def test_a_run_without_the_initial_sample_is_refused():
    """Files of an engine that wrote no t = 0 sample: a clear error, not a shifted axis."""
    pytest.importorskip("analysis.observables")
    p = point()
    e = np.tile([0.0, 0.0, 1.0], (2, 1))
    c = np.tile([10.0, 2.5, 16.0], (2, 1))
    run = contract_run(p, 0, [10.0, 20.0], e, e, c, c + [6, 0, 0], 0 * e, 0 * e)
    with pytest.raises(aggregate.AggregationError, match="first sample is at t = 10.0, not the initial state"):
        aggregate.reduce_run(run, run_path(p, 0))


def test_reduce_run_measures_the_gap_of_parallel_spheroids():
    pytest.importorskip("analysis.observables")
    p = point()
    e = np.tile([0.0, 0.0, 1.0], (3, 1))
    gaps = np.array([0.5, 1.0, 3.0])
    c1 = np.tile([10.0, 2.5, 16.0], (3, 1))
    c2 = c1 + np.stack([2 * 2.0 + gaps, 0 * gaps, 0 * gaps], axis=1)  # side by side, bx = 2
    run = contract_run(p, 0, [0.0, 20.0, 30.0], e, e, c1, c2, 0 * e, 0 * e)
    out = aggregate.reduce_run(run, run_path(p, 0))
    np.testing.assert_allclose(out["surface_distance"].values, gaps, atol=1e-6)
    np.testing.assert_allclose(out["cos_theta"].values, 1.0)


def test_a_run_file_whose_bodies_are_not_its_grid_point_is_refused():
    pytest.importorskip("analysis.observables")
    p = point()
    e = np.tile([0.0, 0.0, 1.0], (2, 1))
    c = np.tile([10.0, 2.5, 16.0], (2, 1))
    run = contract_run(p, 0, [0.0, 20.0], e, e, c, c + [6, 0, 0], 0 * e, 0 * e, labelled_point=point(beta=0))
    with pytest.raises(aggregate.AggregationError, match="beta = 4.0, its grid point says 0.0"):
        aggregate.reduce_run(run, run_path(point(beta=0), 0))


def test_a_run_file_without_the_sweeps_labels_is_refused_naming_them():
    pytest.importorskip("analysis.observables")
    p = point()
    e = np.tile([0.0, 0.0, 1.0], (2, 1))
    c = np.tile([10.0, 2.5, 16.0], (2, 1))
    run = contract_run(p, 0, [0.0, 20.0], e, e, c, c + [6, 0, 0], 0 * e, 0 * e, labelled_point={})
    with pytest.raises(aggregate.AggregationError, match=r"run x: the run file has no labels \['aspect', 'bx'"):
        aggregate.reduce_run(run, "x")


def test_the_engine_of_the_runs_is_named_from_their_cost_records():
    from analysis.aggregate import engines_of_runs

    old, new = {"engine_version": "0.1.0", "engine_source_hash": "a" * 64}, {"engine_version": "0.1.0", "engine_source_hash": "b" * 64}
    assert engines_of_runs([old, old]) == "0.1.0+" + "a" * 64
    assert engines_of_runs([new, old, new]) == f"0.1.0+{'b' * 64} (2 runs); 0.1.0+{'a' * 64} (1 run)"
    assert engines_of_runs([]) == "unknown"


def test_the_thread_counts_of_the_runs_are_read_from_their_cost_records():
    from analysis.aggregate import threads_of_runs

    one, two = {"threads": 1}, {"threads": 2}
    assert threads_of_runs([one, one]) == "1 thread each"
    assert threads_of_runs([two]) == "2 threads each"
    # a sweep's last run given both cores (--set-threads run_engine=2) is named, not hidden
    assert threads_of_runs([one, two, one, one]) == "3 with 1 thread, 1 with 2 threads"
    assert threads_of_runs([one, {}]) == "threads unknown"
    assert threads_of_runs([]) == "threads unknown"
