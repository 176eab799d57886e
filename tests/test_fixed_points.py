"""The fixed-point criterion (analysis/fixed_points.py) on synthetic per-seed series."""

import numpy as np
import pandas as pd
import pytest

from analysis import fixed_points as fp
from analysis.sweep import GRID_PARAMETERS, canonical_point

CRITERION = fp.Criterion()
TAU = np.round(np.arange(0, 121) / 20, 10)  # 0 ... 6 in steps of 1/20
BX = 3.0


def series(rng, seeds, final_cos, final_ds, noise=0.02, collide=1.0, drift=0.0, diverge=(), separate_at=None,
           seed_spread=0.01):
    """Per-seed (cos theta, d_s, speed): approach, collide at tau = `collide`, then settle at
    (final_cos, final_ds) with thermal noise and a per-seed offset (`seed_spread`); seeds in
    `diverge` separate after the collision, or from tau = `separate_at` if given; `drift` adds
    a late linear trend (per sigma/U0, from tau = 3) to cos theta."""
    cos = np.empty((seeds, TAU.size))
    ds = np.empty((seeds, TAU.size))
    for s in range(seeds):
        settle = np.clip(TAU / collide, 0, 1)
        offset = rng.normal(0, seed_spread)
        cos[s] = 0.38 + (final_cos + offset - 0.38) * settle + drift * np.clip(TAU - 3, 0, None)
        ds[s] = 6 * (1 - settle) + final_ds * settle
        if s in diverge:
            ds[s] += 1.5 * np.clip(TAU - (collide if separate_at is None else separate_at), 0, None)
        cos[s] += rng.normal(0, noise, TAU.size)
        ds[s] += np.abs(rng.normal(0, noise, TAU.size))
    speed = 0.8 + rng.normal(0, 0.02, (seeds, TAU.size))
    return cos, ds, speed


def verdict_of(rng, seeds, **kw):
    return fp.classify(TAU, *series(rng, seeds, **kw), bx=BX, criterion=CRITERION)


def test_a_stationary_aligned_pair_is_a_fixed_point_with_its_cos_theta():
    result = verdict_of(np.random.default_rng(7), 10, final_cos=0.77, final_ds=0.4)
    assert result.verdict == "yes" and result.fixed_point and result.captured == 10 and result.seeds == 10
    assert result.capture == result.stationary_cos_theta == result.stationary_surface_distance == "yes"
    assert result.late_start == pytest.approx(6 * (1 - CRITERION.late_fraction))
    assert result.cos_theta == pytest.approx(0.77, abs=0.01)
    assert result.cos_theta_low < result.cos_theta < result.cos_theta_high
    assert result.cos_theta_high - result.cos_theta_low < 0.03  # 10 seeds spread by 0.01
    assert result.speed == pytest.approx(0.8, abs=0.01)


def test_two_seeds_are_undecided_where_ten_decide():
    """Lack of data is not evidence: the same stationary pair with 2 seeds is undecided (the
    Wilson interval of 2/2 reaches below one half, and 2 < min_seeds)."""
    rng = np.random.default_rng(8)
    few = verdict_of(rng, 2, final_cos=0.77, final_ds=0.4)
    assert few.captured == 2 and few.verdict == "undecided" and few.capture == "undecided" and not few.fixed_point
    assert few.captured_fraction_low < CRITERION.min_captured_fraction < few.captured_fraction_high
    assert np.isfinite(few.cos_theta)  # still reported, to show how close it came
    assert verdict_of(rng, 10, final_cos=0.77, final_ds=0.4).verdict == "yes"
    # and separating pairs: 2 seeds undecided, 10 seeds a clear no
    assert verdict_of(rng, 2, final_cos=0.9, final_ds=0.4, diverge=range(2)).verdict == "undecided"
    apart = verdict_of(rng, 10, final_cos=0.9, final_ds=0.4, diverge=range(10))
    assert apart.verdict == "no" and apart.capture == "no" and apart.captured == 0
    assert np.isnan(apart.cos_theta) and np.isfinite(apart.cos_theta_all_seeds)


def test_a_slowly_drifting_pair_is_not_stationary():
    rng = np.random.default_rng(10)
    result = verdict_of(rng, 8, final_cos=0.6, final_ds=0.4, drift=0.1)  # 0.1 per sigma/U0
    # the halves of the late window (tau 3.96-6) are about 1 sigma/U0 apart: drift ~ 0.1
    assert result.captured == 8 and result.stationary_cos_theta == "no" and result.verdict == "no"
    assert result.cos_theta_drift == pytest.approx(0.1, abs=0.02)
    # a drift of the size of the margin can be neither shown absent nor present
    result = verdict_of(rng, 8, final_cos=0.6, final_ds=0.4, drift=CRITERION.drift_margin_cos_theta)
    assert result.stationary_cos_theta == "undecided" and result.verdict == "undecided"


def test_a_pair_that_separates_late_is_not_captured():
    rng = np.random.default_rng(11)
    result = verdict_of(rng, 10, final_cos=0.8, final_ds=0.4, diverge=range(10), separate_at=5.0)
    assert result.captured == 0 and result.verdict == "no"
    # 3 of 10 captured: the Wilson interval [0.11, 0.60] is not wholly below one half
    mostly = verdict_of(rng, 10, final_cos=0.8, final_ds=0.4, diverge=range(7), separate_at=5.0)
    assert mostly.captured == 3 and mostly.capture == "undecided" and mostly.verdict == "undecided"
    assert mostly.captured_fraction_low == pytest.approx(0.1078, abs=1e-3)


def test_missing_seeds_and_a_single_seed():
    rng = np.random.default_rng(12)
    cos, ds, speed = series(rng, 4, final_cos=0.77, final_ds=0.4)
    cos[1:] = ds[1:] = np.nan  # three runs missing: one seed is no spread
    result = fp.classify(TAU, cos, ds, speed, bx=BX, criterion=CRITERION)
    assert result.seeds == 1 and result.verdict == "undecided" and np.isnan(result.cos_theta_low)
    empty = fp.classify(TAU, np.full((3, TAU.size), np.nan), np.full((3, TAU.size), np.nan), np.full((3, TAU.size), np.nan), BX, CRITERION)
    assert empty.seeds == 0 and empty.verdict == "undecided" and not empty.fixed_point


def test_capture_verdict_needs_the_wilson_interval_clear_of_the_threshold():
    assert fp.capture_verdict(5, 5, 0.5, 0.95)[0] == "yes"  # Wilson [0.57, 1]
    assert fp.capture_verdict(2, 2, 0.5, 0.95)[0] == "undecided"  # [0.34, 1]
    assert fp.capture_verdict(0, 5, 0.5, 0.95)[0] == "no"
    assert fp.capture_verdict(3, 5, 0.5, 0.95)[0] == "undecided"
    verdict, low, high = fp.capture_verdict(7, 10, 0.5, 0.95)
    assert verdict == "undecided" and low == pytest.approx(0.3968, abs=1e-3) and high == pytest.approx(0.8922, abs=1e-3)


def test_t_interval_covers_the_mean_at_its_confidence_and_stays_in_bounds():
    rng = np.random.default_rng(13)
    trials, covered = 4000, 0
    for _ in range(trials):
        low, high = fp.t_interval(rng.normal(0.77, 0.05, 5), 0.9)
        covered += low <= 0.77 <= high
    assert abs(covered / trials - 0.9) < 4 * np.sqrt(0.9 * 0.1 / trials)  # exact for normal data
    low, high = fp.t_interval([0.99, 0.2, 0.98], 0.95, bounds=(-1.0, 1.0))
    assert -1.0 <= low and high == 1.0
    assert np.isnan(fp.t_interval([0.5], 0.95)).all()


def test_the_equivalence_test_claims_stationarity_falsely_at_most_at_its_level():
    """TOST at 1 - confidence: with a true drift exactly at the margin, "yes" (stationary)
    comes in at most 5 % of trials; with no drift and 10 seeds it comes nearly always."""
    rng = np.random.default_rng(14)
    trials, margin = 4000, 0.05
    first = rng.normal(0.77, 0.02, (trials, 10))
    at_margin = first + margin + rng.normal(0, 0.02, (trials, 10))
    false_yes = sum(fp.drift_verdict(a, b, margin, 0.95)[0] == "yes" for a, b in zip(first, at_margin))
    assert false_yes / trials <= 0.05 + 4 * np.sqrt(0.05 * 0.95 / trials)
    flat = first + rng.normal(0, 0.02, (trials, 10))
    yes = sum(fp.drift_verdict(a, b, margin, 0.95)[0] == "yes" for a, b in zip(first[:400], flat[:400]))
    assert yes / 400 > 0.95
    # and a drift of twice the margin is found
    assert fp.drift_verdict(first[0], first[0] + 2 * margin + rng.normal(0, 0.01, 10), margin, 0.95)[0] == "no"


def test_criterion_rejects_out_of_range_settings():
    with pytest.raises(ValueError, match="late_fraction = 1.5"):
        fp.Criterion(late_fraction=1.5)
    with pytest.raises(ValueError, match="min_seeds = 1"):
        fp.Criterion(min_seeds=1)


BASE = canonical_point(
    {"aspect": 2, "bx": 3, "beta": 4, "B1": 0.05, "Ly": 7, "walls": "slit", "wall_potential": True,
     "L_factor": 15, "theta0_over_pi": 0.375, "dcm_over_bz": 3, "duration": 6}
)  # fmt: skip


def table_of(rows):
    records = []
    for changes, has, cos in rows:
        verdict = {True: "yes", False: "no"}.get(has, has)  # or "undecided"
        records.append(
            {**BASE, **changes, "verdict": verdict, "fixed_point": verdict == "yes", "cos_theta": cos, "cos_theta_low": cos - 0.02, "cos_theta_high": cos + 0.02,
             "seeds": 5, "captured": 5 if has is True else 0, "speed": 0.8, "speed_low": 0.78, "speed_high": 0.82, "cos_theta_all_seeds": cos}
        )  # fmt: skip
    table = pd.DataFrame(records)
    table["bz"] = table["aspect"] * table["bx"]
    return table


def test_critical_beta_of_a_scan_with_seeds_that_separate_cleanly():
    """None captured up to beta = 3.5, all from 3.75: beta_c lies in the gap, and the
    interval is the gap (0 of 5 at 3.5 excludes a capture probability of 1/2 there)."""
    rows = [({"beta": b}, b >= 3.75, 0.77) for b in (-4, 0, 2, 3, 3.5, 3.75, 4, 5, 6)]
    table = table_of(rows)
    select = {k: v for k, v in BASE.items() if k != "beta"}
    fit = fp.critical_beta(table, select)
    assert fit.estimate == pytest.approx(3.625, abs=0.01) and fit.betas == 8  # beta = -4 left out
    assert fit.low == pytest.approx(3.5, abs=0.01) and fit.high == pytest.approx(3.75, abs=0.01)
    assert fit.contains(3.7) and not fit.contains(3.4)
    none = fp.critical_beta(table_of([({"beta": b}, False, 0.5) for b in (3, 4)]), select)
    assert np.isposinf(none.high)  # no capture up to beta = 4: not bounded above
    assert np.isnan(fp.critical_beta(table_of([({"beta": 4}, True, 0.77)]), select).estimate)  # one beta: no scan
    assert set(fp.critical_betas(table, BASE, "aspect")) == {2.0}


def test_critical_beta_interval_covers_the_truth_at_its_confidence():
    """Scans drawn from a known logistic capture curve (beta_c = 3.6, width 0.3, 10 seeds at
    beta = 2 ... 5): the 95 % profile-likelihood interval covers 3.6 in 95 +- 4 % of 150 scans
    (measured 95.5 % over 400 scans), and its estimate is unbiased to 0.05."""
    from analysis.critical_beta import fit_critical_beta

    rng = np.random.default_rng(15)
    beta = np.arange(2.0, 5.01, 0.25)
    p = 1.0 / (1.0 + np.exp(-(beta - 3.6) / 0.3))
    fits = [fit_critical_beta(beta, rng.binomial(10, p), np.full(beta.size, 10), grid_points=201) for _ in range(150)]
    coverage = np.mean([f.contains(3.6) for f in fits])
    assert 0.95 - 4 * np.sqrt(0.05 * 0.95 / 150) < coverage
    assert np.mean([f.estimate for f in fits]) == pytest.approx(3.6, abs=0.05)
    with pytest.raises(ValueError, match="level = 1.5"):
        fit_critical_beta(beta, np.zeros(beta.size), np.full(beta.size, 10), level=1.5)
    with pytest.raises(ValueError, match="need 0 <= captured <= seeds"):
        fit_critical_beta([1, 2], [3, 0], [2, 2])


def test_paper_comparison_reads_the_table_at_the_base_point():
    rows = [({"beta": b, "aspect": a}, b >= 4, {2: 0.77, 3: 0.9, 4: 0.88}[a]) for b in (3.5, 4) for a in (2, 3, 4)]
    rows += [({"beta": 4, "walls": "none"}, False, 0.5), ({"beta": 4, "aspect": 1}, True, 0.95)]
    rows += [({"beta": 0}, False, 0.3)]
    table = table_of(rows)
    comparison = {c.quantity: c for c in fp.paper_comparison(table, BASE)}
    assert comparison["fixed-point <cos theta>, beta = 4, bz/bx = 2"].agrees == "yes"
    assert comparison["fixed-point <cos theta>, beta = 4, bz/bx = 3"].agrees == "no"  # 0.9 +- 0.02 vs 0.84
    assert comparison["critical beta, bz/bx = 2"].reproduced.startswith("3.75 [3.50, 4.00] (logistic fit")
    assert comparison["critical beta, bz/bx = 2"].agrees == "yes"
    assert comparison["periodic y, wall potential kept, beta = 4"].agrees == "yes"
    assert comparison["spheres (bz = bx), beta = 4"].agrees == "no"
    assert comparison["neutral squirmers (beta = 0)"].agrees == "yes"
    assert comparison["pushers (beta = -4)"].reproduced == "not in this sweep"
    assert comparison["initial angles theta0 in (0, pi/2), beta = 4"].reproduced == "one theta0 only"
    # a sphere (bz = 3) in the slit of 7 is the spheres' control, not a slit of Ly >= 2 bz
    assert comparison["Ly >= 2 bz, beta = 4"].reproduced == "not in this sweep"
    wide = table_of(rows + [({"beta": 4, "Ly": 12}, False, 0.5), ({"beta": 4, "Ly": 12, "walls": "none"}, True, 0.5)])
    comparison = {c.quantity: c for c in fp.paper_comparison(wide, BASE)}
    assert comparison["Ly >= 2 bz, beta = 4"].reproduced == "bz/bx = 2, Ly = 12: none"  # the walled slit only
    assert comparison["Ly >= 2 bz, beta = 4"].agrees == "yes"
    # an undecided point agrees with nothing and disagrees with nothing
    rows = [({"beta": 4}, "undecided", 0.77), ({"beta": 0}, "undecided", 0.3)]
    comparison = {c.quantity: c for c in fp.paper_comparison(table_of(rows), BASE)}
    for quantity in ("fixed-point <cos theta>, beta = 4, bz/bx = 2", "neutral squirmers (beta = 0)",
                     "pullers (beta = 4) at the base point", "cooperative speed / U0, pullers (beta = 4)"):
        assert comparison[quantity].agrees == "", quantity
    assert "undecided" in comparison["neutral squirmers (beta = 0)"].reproduced


def test_paper_comparison_takes_the_cooperative_speed_at_bz_bx_2_whatever_the_base_aspect():
    """The paper's 0.8 U0 is the speed of its base point's pullers (bz/bx = 2): a sweep based at
    bz/bx = 3 compares its bz/bx = 2 row, or says it has none."""
    base = {**BASE, "aspect": 3.0}
    table = table_of([({"aspect": 3.0}, True, 0.85)])
    table.loc[0, ["speed", "speed_low", "speed_high"]] = (0.95, 0.93, 0.97)  # too fast for the paper's 0.8
    speed = {c.quantity: c for c in fp.paper_comparison(table, base)}["cooperative speed / U0, pullers (beta = 4)"]
    assert (speed.reproduced, speed.agrees) == ("not in this sweep (the paper's is at bz/bx = 2)", "")
    with_base = pd.concat([table, table_of([({}, True, 0.78)])], ignore_index=True)  # bz/bx = 2 at 0.8 U0
    speed = {c.quantity: c for c in fp.paper_comparison(with_base, base)}["cooperative speed / U0, pullers (beta = 4)"]
    assert speed.reproduced == "0.800 [0.780, 0.820]" and speed.agrees == "yes"


@pytest.mark.parametrize(
    "captured_at, agrees",
    [({0.125: False, 0.25: True, 0.4375: True}, "yes"),  # the paper's: none at pi/8 only
     ({0.125: True, 0.25: True, 0.4375: True}, "no"),  # pi/8 captured, where the paper's repel
     ({0.125: False, 0.25: False, 0.4375: True}, "no"),  # none at pi/4 as well
     ({0.125: False, 0.25: "undecided", 0.4375: True}, ""),  # an undecided angle decides nothing
     ({0.25: True, 0.4375: True}, "yes")],  # without pi/8: a fixed point everywhere
)
def test_paper_comparison_of_the_initial_angles(captured_at, agrees):
    """Fig. 9: a fixed point from every theta0 but pi/8, each angle beside the base point."""
    rows = [({"theta0_over_pi": t}, has, 0.77) for t, has in captured_at.items()] + [({}, True, 0.77)]
    comparison = {c.quantity: c for c in fp.paper_comparison(table_of(rows), BASE)}
    row = comparison["initial angles theta0 in (0, pi/2), beta = 4"]
    assert row.agrees == agrees
    named = dict(part.split(": ") for part in row.reproduced.split("; "))
    expected = {fp.angle_text(t): {True: "fixed point", False: "none"}.get(has, has) for t, has in captured_at.items()}
    assert {a: v.split(" (")[0] for a, v in named.items()} == {**expected, "3pi/8": "fixed point"}
    assert list(named) == [fp.angle_text(t) for t in sorted([*captured_at, BASE["theta0_over_pi"]])]


def test_angle_text_reduces_the_fraction_of_pi():
    assert [fp.angle_text(t) for t in (0.125, 0.25, 0.375, 0.4375, 0.5, 1.0, 0.3)] == [
        "pi/8", "pi/4", "3pi/8", "7pi/16", "pi/2", "pi", "3pi/10"]
    assert fp.angle_text(0.123456789) == "0.123457pi"


def test_fixed_point_table_and_dataset_from_an_aggregate(tmp_path):
    import xarray as xr

    from analysis import aggregate
    from analysis.sweep import run_path

    rng = np.random.default_rng(13)
    runs = []
    for beta, final_ds in ((4, 0.4), (0, None)):
        p = {**BASE, "beta": float(beta)}
        diverge = range(6) if final_ds is None else ()
        cos, ds, speed = series(rng, 6, final_cos=0.8, final_ds=0.4, diverge=diverge)
        for s in range(6):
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
    assert int(back["verdict"].sel(beta=4.0).squeeze()) == 1 and int(back["verdict"].sel(beta=0.0).squeeze()) == 0
    assert back["verdict"].attrs["flag_meanings"] == "undecided no yes"
    assert back.attrs["criterion_late_fraction"] == CRITERION.late_fraction


# --- every seed -----------------------------------------------------------------------------------


def test_contact_episodes_count_partings_with_hysteresis():
    tau = np.arange(12.0)
    # approach, contact at 2, noise across the capture distance (1) below the parting one (2),
    # parting at 6, a second contact at 8 that lasts to the end; a missing sample is skipped
    d = np.array([5, 3, 0.5, 1.2, 0.8, 1.5, 2.5, 3, 0.4, np.nan, 0.3, 0.2])
    assert fp.contact_episodes(tau, d, capture=1.0, parting=2.0) == [(2.0, 6.0, True), (8.0, 11.0, False)]
    assert fp.contact_episodes(tau, np.full(12, 4.0), 1.0, 2.0) == []
    # without the hysteresis the noise at 3 and 5 would count as two partings
    assert fp.contact_episodes(tau, d, capture=1.0, parting=1.0) == [(2.0, 3.0, True), (4.0, 5.0, True), (8.0, 11.0, False)]


def test_seed_histories_agree_with_the_verdict_and_tell_the_seeds_apart():
    rng = np.random.default_rng(21)
    # 6 seeds settle in contact after the collision at tau = 1; seeds 1 and 4 separate from tau = 2
    arrays = series(rng, 6, final_cos=0.8, final_ds=0.4, diverge=(1, 4), separate_at=2.0)
    arrays[0][5] = arrays[1][5] = np.nan  # seed 5's run is missing
    point = fp.classify(TAU, *arrays, bx=BX, criterion=CRITERION)
    histories = fp.seed_histories(TAU, *arrays, bx=BX, criterion=CRITERION)
    assert sorted(histories) == [0, 1, 2, 3, 4]  # the missing run has no row
    assert sum(h.captured for h in histories.values()) == point.captured == 3
    for seed, h in histories.items():
        parted = seed in (1, 4)
        assert h.captured is not parted and h.contacts == 1 and h.partings == int(parted)
        # d_s = 6 (1 - tau) + 0.4 + noise: below 0.5 bx = 1.5 from tau ~ 0.82
        assert h.first_contact == pytest.approx(0.85, abs=0.05)
        # the separating seeds gain 1.5 per sigma/U0 and part (d_s > 1 bx = 3) at tau ~ 3.7
        assert h.longest_contact == pytest.approx(3.7 - 0.85 if parted else 6.0 - 0.85, abs=0.1)
        assert (h.late_max_surface_distance_over_bx > 1.0) is parted
        assert h.cos_theta == pytest.approx(0.8, abs=0.05) and h.speed == pytest.approx(0.8, abs=0.01)
    seeds = pd.DataFrame([{**BASE, "seed": s, **vars(h)} for s, h in histories.items()])
    lines = fp.seed_markdown(seeds)
    assert len(lines) == 2 + 5 and lines[0].startswith("| seed | captured |")
    assert lines[3].startswith("| 1 | no | ") and lines[2].startswith("| 0 | yes | ")
