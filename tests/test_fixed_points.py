"""The fixed-point criterion (analysis/fixed_points.py) on synthetic per-seed series."""

import numpy as np
import pandas as pd
import pytest

from analysis import fixed_points as fp
from analysis.sweep import GRID_PARAMETERS, canonical_point

CRITERION = fp.Criterion()
TAU = np.round(np.arange(0, 121) / 20, 10)  # 0 ... 6 in steps of 1/20
BX = 3.0


def series(rng, seeds, final_cos, final_ds, noise=0.02, collide=1.0, drift=0.0, diverge=()):
    """Per-seed (cos theta, d_s, speed): approach, collide at tau = `collide`, then settle at
    (final_cos, final_ds) with thermal noise; seeds in `diverge` separate after the collision;
    `drift` adds a late linear trend to cos theta."""
    cos = np.empty((seeds, TAU.size))
    ds = np.empty((seeds, TAU.size))
    for s in range(seeds):
        settle = np.clip(TAU / collide, 0, 1)
        cos[s] = 0.38 + (final_cos - 0.38) * settle + drift * np.clip(TAU - 3, 0, None)
        ds[s] = 6 * (1 - settle) + final_ds * settle
        if s in diverge:
            ds[s] += 1.5 * np.clip(TAU - collide, 0, None)
        cos[s] += rng.normal(0, noise, TAU.size)
        ds[s] += np.abs(rng.normal(0, noise, TAU.size))
    speed = 0.8 + rng.normal(0, 0.02, (seeds, TAU.size))
    return cos, ds, speed


def test_a_stable_cooperative_state_is_found_with_its_cos_theta():
    rng = np.random.default_rng(7)
    cos, ds, speed = series(rng, 8, final_cos=0.77, final_ds=0.4)
    result = fp.classify(TAU, cos, ds, speed, bx=BX, criterion=CRITERION)
    assert result.fixed_point and result.captured == 8 and result.seeds == 8
    assert result.late_start == pytest.approx(6 * (1 - CRITERION.late_fraction))
    assert result.cos_theta == pytest.approx(0.77, abs=0.01)
    assert result.cos_theta_low < result.cos_theta < result.cos_theta_high
    assert result.cos_theta_high - result.cos_theta_low < 0.02  # noise 0.02 per sample, many samples
    assert result.speed == pytest.approx(0.8, abs=0.01)


def test_diverging_swimmers_have_no_fixed_point():
    rng = np.random.default_rng(8)
    cos, ds, speed = series(rng, 5, final_cos=0.9, final_ds=0.4, diverge=range(5))
    result = fp.classify(TAU, cos, ds, speed, bx=BX, criterion=CRITERION)
    assert not result.fixed_point and result.captured == 0
    assert np.isnan(result.cos_theta) and np.isfinite(result.cos_theta_all_seeds)


def test_most_seeds_must_be_captured():
    rng = np.random.default_rng(9)
    cos, ds, speed = series(rng, 5, final_cos=0.77, final_ds=0.4, diverge=(0, 1, 2))
    assert not fp.classify(TAU, cos, ds, speed, bx=BX, criterion=CRITERION).fixed_point  # 2 of 5
    cos, ds, speed = series(rng, 5, final_cos=0.77, final_ds=0.4, diverge=(0, 1))
    result = fp.classify(TAU, cos, ds, speed, bx=BX, criterion=CRITERION)
    assert result.fixed_point and result.captured == 3  # 3 of 5: most


def test_a_drifting_alignment_is_not_stationary():
    rng = np.random.default_rng(10)
    cos, ds, speed = series(rng, 6, final_cos=0.6, final_ds=0.4, drift=0.1)  # 0.1 per sigma/U0
    result = fp.classify(TAU, cos, ds, speed, bx=BX, criterion=CRITERION)
    assert result.captured == 6 and not result.stationary_cos_theta and not result.fixed_point


def test_missing_seeds_and_a_single_seed():
    rng = np.random.default_rng(11)
    cos, ds, speed = series(rng, 4, final_cos=0.77, final_ds=0.4)
    cos[1:] = ds[1:] = np.nan  # three runs missing: one seed is no spread
    result = fp.classify(TAU, cos, ds, speed, bx=BX, criterion=CRITERION)
    assert result.seeds == 1 and not result.fixed_point
    empty = fp.classify(TAU, np.full((3, TAU.size), np.nan), np.full((3, TAU.size), np.nan), np.full((3, TAU.size), np.nan), BX, CRITERION)
    assert empty.seeds == 0 and not empty.fixed_point


def test_bootstrap_interval_covers_the_mean_at_its_confidence():
    rng = np.random.default_rng(12)
    covered = 0
    trials = 400
    for _ in range(trials):
        values = rng.normal(0.77, 0.05, 10)
        low, high = fp.bootstrap_interval(values, 1000, 0.9, rng)
        covered += low <= 0.77 <= high
    # the percentile bootstrap undercovers a little at n = 10 (about 0.86 for a nominal 0.9)
    assert 0.80 < covered / trials < 0.95


def test_criterion_rejects_out_of_range_settings():
    with pytest.raises(ValueError, match="late_fraction = 1.5"):
        fp.Criterion(late_fraction=1.5)


BASE = canonical_point(
    {"aspect": 2, "bx": 3, "beta": 4, "B1": 0.05, "Ly": 7, "walls": "slit", "wall_potential": True,
     "L_factor": 15, "theta0_over_pi": 0.375, "dcm_over_bz": 3, "duration": 6}
)  # fmt: skip


def table_of(rows):
    records = []
    for changes, has, cos in rows:
        records.append(
            {**BASE, **changes, "fixed_point": has, "cos_theta": cos, "cos_theta_low": cos - 0.02, "cos_theta_high": cos + 0.02,
             "seeds": 5, "captured": 5 if has else 0, "speed": 0.8, "speed_low": 0.78, "speed_high": 0.82, "cos_theta_all_seeds": cos}
        )  # fmt: skip
    table = pd.DataFrame(records)
    table["bz"] = table["aspect"] * table["bx"]
    return table


def test_critical_beta_brackets_the_onset():
    rows = [({"beta": b}, b >= 3.75, 0.77) for b in (-4, 0, 2, 3, 3.5, 3.75, 4, 5, 6)]
    rows += [({"beta": 3.25}, True, 0.7)]  # an isolated fixed point below the onset does not count
    table = table_of(rows)
    select = {k: v for k, v in BASE.items() if k != "beta"}
    assert fp.critical_beta(table, select) == (3.5, 3.75)
    none = table_of([({"beta": b}, False, 0.5) for b in (3, 4)])
    assert np.isnan(fp.critical_beta(none, select)[1])


def test_paper_comparison_reads_the_table_at_the_base_point():
    rows = [({"beta": b, "aspect": a}, b >= 4, {2: 0.77, 3: 0.9, 4: 0.88}[a]) for b in (3.5, 4) for a in (2, 3, 4)]
    rows += [({"beta": 4, "walls": "none"}, False, 0.5), ({"beta": 4, "aspect": 1}, True, 0.95)]
    rows += [({"beta": 0}, False, 0.3)]
    table = table_of(rows)
    comparison = {c.quantity: c for c in fp.paper_comparison(table, BASE)}
    assert comparison["fixed-point <cos theta>, beta = 4, bz/bx = 2"].agrees == "yes"
    assert comparison["fixed-point <cos theta>, beta = 4, bz/bx = 3"].agrees == "no"  # 0.9 +- 0.02 vs 0.84
    assert comparison["critical beta, bz/bx = 2"].reproduced == "in (3.5, 4]"
    assert comparison["critical beta, bz/bx = 2"].agrees == "yes"
    assert comparison["periodic y, wall potential kept, beta = 4"].agrees == "yes"
    assert comparison["spheres (bz = bx), beta = 4"].agrees == "no"
    assert comparison["neutral squirmers (beta = 0)"].agrees == "yes"
    assert comparison["pushers (beta = -4)"].reproduced == "not in this sweep"
    assert comparison["initial angles theta0 in (0, pi/2), beta = 4"].reproduced == "one theta0 only"


def test_fixed_point_table_and_dataset_from_an_aggregate(tmp_path):
    import xarray as xr

    from analysis import aggregate
    from analysis.sweep import run_path

    rng = np.random.default_rng(13)
    runs = []
    for beta, final_ds in ((4, 0.4), (0, None)):
        p = {**BASE, "beta": float(beta)}
        diverge = range(4) if final_ds is None else ()
        cos, ds, speed = series(rng, 4, final_cos=0.8, final_ds=0.4, diverge=diverge)
        for s in range(4):
            runs.append(
                xr.Dataset(
                    {"cos_theta": ("tau", cos[s]), "surface_distance": ("tau", ds[s]),
                     "swimming_speed": (("tau", "body"), np.stack([speed[s], speed[s]], axis=1))},
                    coords={"tau": TAU},
                    attrs={**{k: (int(v) if isinstance(v, bool) else v) for k, v in p.items()},
                           "run": run_path(p, s), "seed_index": s, "engine_version": "test"},
                )
            )  # fmt: skip
    timeseries = aggregate.aggregate_timeseries(runs, 20)
    table = fp.fixed_point_table(timeseries, CRITERION)
    assert len(table) == 2
    by_beta = table.set_index("beta")
    assert by_beta.loc[4.0, "fixed_point"] and not by_beta.loc[0.0, "fixed_point"]
    assert by_beta.loc[4.0, "cos_theta"] == pytest.approx(0.8, abs=0.01)
    dataset = fp.table_to_dataset(table, CRITERION)
    assert set(GRID_PARAMETERS) <= set(dataset.dims)
    aggregate.write_netcdf(dataset, tmp_path / "fixed_points.nc")
    back = xr.open_dataset(tmp_path / "fixed_points.nc")
    assert int(back["fixed_point"].sel(beta=4.0).squeeze()) == 1
    assert back.attrs["criterion_late_fraction"] == CRITERION.late_fraction


def test_the_drift_test_rejects_a_stationary_point_at_one_minus_its_confidence():
    rng = np.random.default_rng(14)
    trials = 4000
    first = rng.normal(0.77, 0.01, (trials, 5))
    second = rng.normal(0.77, 0.01, (trials, 5))
    rejected = sum(not fp.no_drift(a, b, 0.99) for a, b in zip(first, second))
    assert abs(rejected / trials - 0.01) < 4 * np.sqrt(0.01 * 0.99 / trials)  # 4 binomial sigma
    # a drift of five per-seed standard deviations is found
    assert not fp.no_drift(first[0], first[0] + 0.05 + rng.normal(0, 0.01, 5), 0.99)
