"""analysis.progress: the fixed points of the runs a sweep has finished, on synthetic run files."""

import jsonschema
import numpy as np
import pytest
import yaml

from analysis import progress
from analysis.fixed_points import Criterion
from analysis.sweep import parse_run_path
from analysis.theory import swim_speed
from test_aggregate import contract_run


def fig7_config(tmp_path):
    """The default sweep cut to its Fig. 7 study: beta -4, 0, 4 at bz/bx = 2, 5 seeds, 15 runs."""
    config = yaml.safe_load((progress.REPO / "config/config.yaml").read_text())
    config["studies"] = {"squirmer_type": config["studies"]["squirmer_type"]}
    path = tmp_path / "fig7.yaml"
    path.write_text(yaml.safe_dump(config))
    return progress.load_config(path)


def write_run(root, run, captured):
    """A run file for `run` (a path of the sweep): its two swimmers side by side at a gap of 0.5
    (captured) or drifting apart to 20, swimming at 0.8 U0 along z."""
    p, seed_index = parse_run_path(run)
    bz, bx = p["aspect"] * p["bx"], p["bx"]
    U0 = swim_speed(bz, bx, p["B1"])
    times = np.linspace(0.0, p["duration"] * 2 * bz / U0, 61)  # to t U0 / sigma = duration, sigma = 2 bz
    gap = np.full(times.shape, 0.5) if captured else np.linspace(0.5, 20.0, times.size)
    e = np.tile([0.0, 0.0, 1.0], (times.size, 1))
    c1 = np.tile([10.0, p["Ly"] / 2, 16.0], (times.size, 1))
    c2 = c1 + np.stack([2 * bx + gap, 0 * gap, 0 * gap], axis=1)
    path = root / "results/runs" / run / "run.nc"
    path.parent.mkdir(parents=True)
    contract_run(p, seed_index, times, e, e, c1, c2, 0.8 * U0 * e, 0.8 * U0 * e).to_netcdf(path)


def test_the_finished_runs_give_the_verdicts_and_the_rest_are_missing(tmp_path):
    config = fig7_config(tmp_path)
    done, missing = progress.finished_runs(config, tmp_path)
    assert done == [] and len(missing) == 15
    assert "0 of 15 runs finished" in progress.report(config, tmp_path)
    pullers = [run for run in missing if "/beta~4/" in run]
    pushers = [run for run in missing if "/beta~-4/" in run]
    for run in pullers:
        write_run(tmp_path, run, captured=True)
    for run in pushers[:2]:
        write_run(tmp_path, run, captured=False)
    done, missing = progress.finished_runs(config, tmp_path)
    assert sorted(done) == sorted(pullers + pushers[:2]) and len(missing) == 8
    table, skipped = progress.progress_table(config, done, Criterion(**config["fixed_points"]), tmp_path)
    assert skipped == {}
    table = table.set_index("beta")
    assert list(table.index) == [-4.0, 4.0]
    assert table.loc[4.0, "seeds"] == 5 and table.loc[4.0, "captured"] == 5 and table.loc[4.0, "verdict"] == "yes"
    np.testing.assert_allclose(table.loc[4.0, "cos_theta"], 1.0)
    # two finished seeds of five: too few for a verdict, though neither was captured
    assert table.loc[-4.0, "seeds"] == 2 and table.loc[-4.0, "captured"] == 0
    assert table.loc[-4.0, "verdict"] == "undecided"
    text = progress.report(config, tmp_path)
    assert "7 of 15 runs finished" in text and "| 4.000 | 5 | 5 | yes |" in text
    assert "no scan of two or more beta >= 0 finished yet" in text
    # the neutral squirmers, none captured: a scan of beta >= 0 with its critical beta
    for run in [run for run in missing if "/beta~0/" in run]:
        write_run(tmp_path, run, captured=False)
    text = progress.report(config, tmp_path, figure=tmp_path / "so_far")
    assert "12 of 15 runs finished" in text and (tmp_path / "so_far.png").stat().st_size > 0
    line = next(line for line in text.splitlines() if line.startswith("  bz/bx = 2:"))
    estimate = float(line.split(":")[1].split()[0])
    assert 0.0 < estimate < 4.0 and line.endswith("; paper 3.7")


def test_a_run_file_it_cannot_read_is_named_and_the_rest_reported(tmp_path):
    config = fig7_config(tmp_path)
    _, runs = progress.finished_runs(config, tmp_path)
    pullers = [run for run in runs if "/beta~4/" in run]
    for run in pullers[1:]:
        write_run(tmp_path, run, captured=True)
    (tmp_path / "results/runs" / pullers[0]).mkdir(parents=True)
    (tmp_path / "results/runs" / pullers[0] / "run.nc").write_text("not a netCDF file")
    text = progress.report(config, tmp_path)
    assert "5 of 15 runs finished" in text and f"skipped {pullers[0]}:" in text
    assert "| 4.000 | 4 | 4 | undecided |" in text  # four readable seeds of the five min_seeds


def test_outside_the_sweeps_folder_it_says_so(tmp_path):
    config = progress.load_config(progress.REPO / "config/config.yaml")  # the whole default sweep
    text = progress.report(config, tmp_path)
    assert "0 of 70 runs finished" in text and "no results/runs/ in" in text and "no fixed points yet" in text


def test_the_config_is_read_as_the_workflow_reads_it():
    """Validated, with the schema's defaults (the keys a config leaves out) filled in."""
    from snakemake.utils import validate

    path = progress.REPO / "config/paper_local_beta_scan.yaml"
    expected = yaml.safe_load(path.read_text())
    validate(expected, str(progress.SCHEMA))
    assert progress.load_config(path) == expected
    assert "device" in progress.load_config(path)["engine"]  # a default the file omits


def test_a_bad_config_is_refused_in_one_line_naming_the_key(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text((progress.REPO / "config/config.yaml").read_text().replace("seeds: 5", "seeds: -5"))
    with pytest.raises(jsonschema.ValidationError, match="-5"):
        progress.load_config(bad)
    with pytest.raises(SystemExit) as stop:
        progress.main(["--configfile", str(bad)])
    assert stop.value.code == 2
    message = capsys.readouterr().err.strip().splitlines()[-1]
    assert f"invalid config ({bad}): seeds = -5:" in message
    with pytest.raises(SystemExit):
        progress.main(["--configfile", str(tmp_path / "missing.yaml")])
    assert "missing.yaml: No such file or directory" in capsys.readouterr().err
