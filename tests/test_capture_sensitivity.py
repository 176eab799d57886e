"""analysis.capture_sensitivity: the critical beta under other capture criteria, on synthetic
beta scans whose late surface distances are known."""

from pathlib import Path

import numpy as np
import pytest
import yaml

from analysis import aggregate, capture_sensitivity
from analysis.fixed_points import Criterion
from analysis.sweep import canonical_point
from analysis.theory import swim_speed
from test_aggregate import contract_run

BASE = {"aspect": 2, "bx": 2, "beta": 4, "B1": 0.05, "Ly": 5, "walls": "slit", "wall_potential": True,
        "L_factor": 6, "theta0_over_pi": 0.375, "dcm_over_bz": 3, "duration": 3}
# late-window surface distance in units of bx, per beta: parted, parted, loosely bound, tightly bound
LATE_GAP_OVER_BX = {0.0: 5.0, 2.0: 3.0, 3.0: 0.4, 4.0: 0.1}
SEEDS = 5


def scan_timeseries(late_gap_over_bx=LATE_GAP_OVER_BX, seeds=SEEDS):
    """The aggregate of a beta scan at BASE: every seed's pair approaches from a gap of 2 bx to
    its beta's late gap over the first half of the run and holds it (a seed-dependent wobble of
    +-2 %, so seeds differ) to the end."""
    runs = []
    for beta, gap_over_bx in late_gap_over_bx.items():
        p = canonical_point({**BASE, "beta": beta})
        bz, bx = p["aspect"] * p["bx"], p["bx"]
        times = np.linspace(0.0, p["duration"] * 2 * bz / swim_speed(bz, bx, p["B1"]), 61)
        for seed in range(seeds):
            late = gap_over_bx * bx * (1.0 + 0.02 * (seed - seeds // 2) / seeds)
            gap = np.where(times < times[-1] / 2, np.linspace(2.0 * bx, late, times.size), late)
            e = np.tile([0.0, 0.0, 1.0], (times.size, 1))
            c1 = np.tile([10.0, p["Ly"] / 2, 16.0], (times.size, 1))
            c2 = c1 + np.stack([2 * bx + gap, 0 * gap, 0 * gap], axis=1)
            u = 0.8 * swim_speed(bz, bx, p["B1"]) * e
            run = contract_run(p, seed, times, e, e, c1, c2, u, u)
            runs.append(aggregate.reduce_run(run, f"beta {beta} seed {seed}"))
    return aggregate.aggregate_timeseries(runs, samples_per_time_unit=20)


def test_each_seeds_late_distance_is_read_in_units_of_bx():
    distances = capture_sensitivity.seed_distances(scan_timeseries(), BASE, late_fraction=0.34)
    assert len(distances) == SEEDS * len(LATE_GAP_OVER_BX)
    for beta, gap in LATE_GAP_OVER_BX.items():
        rows = distances[distances["beta"] == beta]
        assert sorted(rows["seed"]) == list(range(SEEDS))
        np.testing.assert_allclose(rows["late_max_over_bx"], gap, rtol=0.02)
        assert (rows["late_mean_over_bx"] <= rows["late_max_over_bx"] + 1e-12).all()


def test_the_critical_beta_follows_the_capture_distance():
    table = capture_sensitivity.sensitivity_table(scan_timeseries(), BASE, Criterion(), late_fractions=(0.34,),
                                                  distances_over_bx=(0.25, 0.5, 2.0))
    by_distance = table.set_index("capture_distance_over_bx")
    # 0.25 bx captures beta = 4 only: the transition lies between 3 and 4; 0.5 and 2 bx capture
    # beta = 3 too: between 2 and 3; 2 bx is below the parted pairs' 3 bx, so nothing more
    assert by_distance.loc[0.25, "captures"] == "0:0/5 2:0/5 3:0/5 4:5/5"
    assert by_distance.loc[0.5, "captures"] == "0:0/5 2:0/5 3:5/5 4:5/5"
    assert 3.0 <= by_distance.loc[0.25, "critical_beta"] <= 4.0
    assert 2.0 <= by_distance.loc[0.5, "critical_beta"] <= 3.0
    assert by_distance.loc[2.0, "critical_beta"] == pytest.approx(by_distance.loc[0.5, "critical_beta"])
    assert (table["paper"] == 3.7).all()
    lines = capture_sensitivity.markdown(table, Criterion())
    assert any("0.34 (the config's) | 0.5 |" in line for line in lines)


def test_the_command_prints_the_table_and_draws_the_figure(tmp_path, capsys):
    config = yaml.safe_load((Path(__file__).parent.parent / "config/config.yaml").read_text())
    config["outputs"] = str(tmp_path / "sweep")
    config["base"] = BASE
    path = tmp_path / "config.yaml"
    path.write_text(yaml.safe_dump(config))
    with pytest.raises(SystemExit):  # no aggregate yet: refused, naming the file to make
        capture_sensitivity.main(["--configfile", str(path)])
    assert "aggregate/timeseries.nc: no aggregate" in capsys.readouterr().err
    (tmp_path / "sweep/aggregate").mkdir(parents=True)
    scan_timeseries().to_netcdf(tmp_path / "sweep/aggregate/timeseries.nc")
    with pytest.raises(SystemExit):
        capture_sensitivity.main(["--configfile", str(path), "--late", "1.5"])
    assert "--late 1.5: fixed-point criterion: late_fraction = 1.5 is out of range" in capsys.readouterr().err
    capture_sensitivity.main(["--configfile", str(path), "--distance", "0.25", "0.5", "--figure", str(tmp_path / "fig")])
    out = capsys.readouterr().out
    assert "| 0.34 (the config's) | 0.5 | 2 | 0:0/5 2:0/5 3:5/5 4:5/5 |" in out
    assert (tmp_path / "fig.png").stat().st_size > 0 and (tmp_path / "fig.pdf").stat().st_size > 0


def test_the_figure_draws_a_critical_beta_that_lies_outside_the_scan():
    """Two beta, every seed captured at both under the loosest distance and none under the
    tightest: the fit puts beta_c below or above the scan, and its bar stops at the estimate
    (an error bar cannot be negative), where the scan's edge lies beyond it."""
    from analysis import figures

    timeseries = scan_timeseries({3.0: 0.4, 3.5: 0.3})
    criterion = Criterion()
    table = capture_sensitivity.sensitivity_table(timeseries, BASE, criterion, late_fractions=(0.34,),
                                                  distances_over_bx=(0.25, 0.35, 2.0))
    by_distance = table.set_index("capture_distance_over_bx")
    assert by_distance.loc[2.0, "captures"] == "3:5/5 3.5:5/5" and by_distance.loc[2.0, "critical_beta"] < 3.0
    assert by_distance.loc[0.25, "captures"] == "3:0/5 3.5:0/5" and by_distance.loc[0.25, "critical_beta"] > 3.5
    distances = capture_sensitivity.seed_distances(timeseries, BASE, criterion.late_fraction)
    figure = figures.capture_sensitivity(distances, table, criterion)
    bars = figure.axes[1].containers[0]
    assert len(bars.lines[0].get_xdata()) == 3  # every distance drawn
    # each drawn bar spans its estimate; an estimate beyond the scan (3 to 3.5) ends its bar on
    # the estimate's side, the other side drawn at most to the scan's edge
    ends = {float(x): (y0, y1) for (x, y0), (_, y1) in bars.lines[2][0].get_segments()}
    assert sorted(ends) == pytest.approx([0.25, 0.35, 2.0])
    for distance, (y0, y1) in ends.items():
        assert y0 <= by_distance.loc[distance, "critical_beta"] <= y1
    below, above = by_distance.loc[2.0, "critical_beta"], by_distance.loc[0.25, "critical_beta"]
    assert ends[2.0][0] == pytest.approx(below) and ends[2.0][1] <= 3.5
    assert ends[0.25][1] == pytest.approx(above) and ends[0.25][0] >= 3.0
