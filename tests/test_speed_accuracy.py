"""The speed-accuracy study: its pure functions on synthetic tables, and the workflow target's dry run."""

import math
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from analysis import speed_accuracy as sa
from analysis.theory import srd_viscosity, swim_speed, translational_friction

REPO = Path(__file__).resolve().parents[1]
CONFIG = yaml.safe_load((REPO / "config/speed_accuracy.yaml").read_text())


# --- cost accounting ------------------------------------------------------------------------------


def test_core_seconds_per_time_unit_counts_every_thread():
    # 2 threads for 10 s over 1000 steps of 0.02 (20 time units): 1 core-second per time unit
    assert sa.core_seconds_per_time_unit(2, 10.0, 1000, 0.02) == pytest.approx(1.0)
    assert sa.core_seconds_per_time_unit(1, 10.0, 1000, 0.02) == pytest.approx(0.5)
    assert sa.ns_per_particle_step(1, 1.0, 100, 1e5) == pytest.approx(100.0)


@pytest.mark.parametrize("name, args", [("threads", (0, 1.0, 10, 0.1)), ("wall_seconds", (1, -1.0, 10, 0.1)),
                                        ("steps", (1, 1.0, 0, 0.1)), ("dt", (1, 1.0, 10, float("nan")))])
def test_cost_rejects_bad_input_by_name(name, args):
    with pytest.raises(sa.SpeedAccuracyInputError, match=name):
        sa.core_seconds_per_time_unit(*args)
    assert issubclass(sa.SpeedAccuracyInputError, ValueError)


# --- errors ---------------------------------------------------------------------------------------


def test_relative_error_and_its_uncertainty():
    error, spread = sa.relative_error(10.5, 0.2, 10.0)
    assert error == pytest.approx(0.05) and spread == pytest.approx(0.02)
    error, spread = sa.relative_error(12.0, 0.3, 10.0, 0.4)  # independent errors add in quadrature
    assert error == pytest.approx(0.2) and spread == pytest.approx(1.2 * math.hypot(0.3 / 12, 0.04))
    with pytest.raises(sa.SpeedAccuracyInputError, match="reference"):
        sa.relative_error(1.0, 0.1, 0.0)


def synthetic_viscosity_table():
    rows = []
    for density in (5, 10, 20):
        for dt in (0.02, 0.1):
            rows.append({"job": f"n{density}_dt{dt}", "kind": "poiseuille", "collision": "srd+a", "observable": "viscosity_srda",
                         "density": float(density), "dt": dt, "threads": 1, "value": density / dt, "value_error": 0.01 * density / dt})
    return pd.DataFrame(rows)


def test_errors_against_finest_take_the_densest_smallest_dt_setting():
    rows = sa.errors_against_finest(synthetic_viscosity_table(), "viscosity_srda")
    finest = rows.set_index("job").loc["n20_dt0.02"]
    assert finest["reference_value"] == pytest.approx(1000.0) and finest["error"] == 0.0
    assert finest["error_uncertainty"] == pytest.approx(0.01)
    other = rows.set_index("job").loc["n5_dt0.1"]  # 50 against 1000
    assert other["error"] == pytest.approx(-0.95) and other["error_uncertainty"] == pytest.approx(0.05 * math.sqrt(2) * 0.01)
    assert rows["reference"].str.contains("no theory").all()
    with pytest.raises(sa.SpeedAccuracyInputError, match="viscosity_srd"):
        sa.errors_against_finest(synthetic_viscosity_table(), "viscosity_srd")


# --- Pareto front -------------------------------------------------------------------------------


def test_pareto_front_of_a_known_set():
    cost = [1, 2, 3, 4, 2.5, 1]
    error = [0.5, 0.2, 0.1, 0.1, 0.3, 0.6]
    # (1, .5), (2, .2), (3, .1) form the front; (4, .1) is beaten by (3, .1); (2.5, .3) by (2, .2);
    # (1, .6) by (1, .5)
    assert sa.pareto_front(cost, error).tolist() == [True, True, True, False, False, False]


def test_pareto_front_uses_the_magnitude_of_the_error_keeps_ties_and_drops_nans():
    assert sa.pareto_front([1, 2], [-0.5, 0.2]).tolist() == [True, True]
    assert sa.pareto_front([1, 2], [0.1, -0.2]).tolist() == [True, False]
    assert sa.pareto_front([1, 1, 2], [0.3, 0.3, 0.1]).tolist() == [True, True, True]
    assert sa.pareto_front([1, np.nan, 2], [np.nan, 0.1, 0.2]).tolist() == [False, False, True]
    with pytest.raises(sa.SpeedAccuracyInputError, match="1-D"):
        sa.pareto_front([1, 2], [0.1])


def test_every_point_off_the_front_is_dominated_by_one_on_it():
    rng = np.random.default_rng(5)
    cost, error = rng.uniform(1, 10, 200), rng.normal(0, 0.1, 200)
    front = sa.pareto_front(cost, error)
    assert 0 < front.sum() < 200
    for i in np.flatnonzero(~front):
        assert np.any(front & (cost <= cost[i]) & (np.abs(error) <= np.abs(error[i])))
    # along the front the error falls as the cost rises
    order = np.argsort(cost[front])
    assert np.all(np.diff(np.abs(error[front][order])) < 0)


# --- recommendation ----------------------------------------------------------------------------------


def synthetic_table():
    base = {"kind": "poiseuille", "collision": "srd", "density": 10.0, "threads": 1, "bx": np.nan, "bz": np.nan, "box": "16x10x8"}
    rows = [  # (job, dt, error, uncertainty, cost)
        ("cheap_wrong", 0.1, 0.10, 0.01, 1.0),
        ("cheap_noisy", 0.05, 0.01, 0.025, 2.0),  # |e| < 3 % but |e| + sigma > 3 %
        ("good", 0.02, 0.015, 0.01, 5.0),
        ("better_dearer", 0.01, 0.001, 0.005, 10.0),
    ]
    table = pd.DataFrame([{**base, "job": j, "dt": dt, "observable": "viscosity_srd", "error": e, "error_uncertainty": u,
                           "core_s_per_time_unit": c} for j, dt, e, u, c in rows])
    swim = pd.DataFrame([{**base, "kind": "swim", "bx": 2.0, "bz": 4.0, "box": "17x17x17", "dt": 0.02, "job": "swim_bx2",
                          "observable": "swim_speed", "error": -0.2, "error_uncertainty": 0.05, "core_s_per_time_unit": 3.0}])
    other = pd.DataFrame([{**base, "job": "srda", "dt": 0.02, "observable": "viscosity_srda", "error": 0.3,
                           "error_uncertainty": 0.01, "core_s_per_time_unit": 1.0}])
    return pd.concat([table, swim, other], ignore_index=True)


def test_recommend_picks_the_cheapest_setting_within_tolerance_with_margin():
    tolerances = {"viscosity_srd": 0.03, "swim_speed": 0.05, "viscosity_srda": None}
    chosen = sa.recommend(synthetic_table(), tolerances, sigmas=1.0).set_index("observable")
    assert chosen.loc["viscosity_srd", "job"] == "good" and chosen.loc["viscosity_srd", "verdict"] == "meets"
    assert chosen.loc["viscosity_srd", "candidates"] == 2
    assert chosen.loc["swim_speed", "verdict"] == "none meets" and pd.isna(chosen.loc["swim_speed", "job"])
    assert chosen.loc["viscosity_srda", "verdict"] == "no tolerance"
    # without the margin the noisy cheap setting qualifies
    assert sa.recommend(synthetic_table(), tolerances, sigmas=0.0).set_index("observable").loc["viscosity_srd", "job"] == "cheap_noisy"


def test_recommend_ranks_by_the_cost_column_it_is_given():
    table = synthetic_table()
    table["cpu_s_per_time_unit"] = table["core_s_per_time_unit"]
    table.loc[table["job"] == "better_dearer", "cpu_s_per_time_unit"] = 0.5  # cheap in CPU time, dear in wall
    chosen = sa.recommend(table, {"viscosity_srd": 0.03}, cost="cpu_s_per_time_unit").set_index("observable")
    assert chosen.loc["viscosity_srd", "job"] == "better_dearer"
    text = sa.recommendations_markdown(table, {"viscosity_srd": 0.03}, cost="cpu_s_per_time_unit")
    assert "job `better_dearer`" in text and "0.5 CPU s per unit time" in text
    with pytest.raises(sa.SpeedAccuracyInputError, match="cost"):
        sa.recommendations_markdown(table, {}, cost="wall")


def test_recommend_rejects_a_table_without_errors():
    with pytest.raises(sa.SpeedAccuracyInputError, match="error_uncertainty"):
        sa.recommend(synthetic_table().drop(columns="error_uncertainty"), {})
    with pytest.raises(sa.SpeedAccuracyInputError, match="sigmas"):
        sa.recommend(synthetic_table(), {}, sigmas=-1)


def test_recommendations_markdown_is_computed_from_the_table():
    text = sa.recommendations_markdown(synthetic_table(), {"viscosity_srd": 0.03, "swim_speed": 0.05, "viscosity_srda": None})
    assert "job `good`" in text and "+1.5 ± 1.0 %" in text and "2 of 4 settings" in text
    assert "**No setting meets 5 %.**" in text and "-20.0 ± 5.0 %" in text
    assert "No tolerance" in text and "30.0 %" in text


def test_every_setting_is_one_row_of_the_markdown_table():
    table = synthetic_table()
    table["value"], table["value_error"] = 18.0, 0.2
    table["reference_value"], table["reference"] = 18.5, "theory"
    table["cpu_s"], table["steps"], table["particles"] = 2.0, 1000, 100
    text = sa.table_markdown(table)
    rows = [line for line in text.splitlines()[2:] if line.startswith("| `")]
    assert len(rows) == len(table)
    good = next(line for line in rows if "`good`" in line)
    assert "+1.5 ± 1.0 %" in good and "18 ± 0.2" in good and "| 20000 |" in good  # 2 s / 1e5 particle-steps
    assert "## Every setting" in sa.recommendations_markdown(table, {"viscosity_srd": 0.03})
    with pytest.raises(sa.SpeedAccuracyInputError, match="cost"):
        sa.table_markdown(table, cost="wall")


# --- sizing ---------------------------------------------------------------------------------------------


def test_poiseuille_sizing_gives_the_peak_speed_and_the_target_error():
    eta, rho, ly, volume, v_max, target = 18.5, 10.0, 10, 1280, 0.12, 0.02
    s = sa.poiseuille_sizing(eta_prior=eta, density=rho, ly=ly, volume=volume, dt=0.02, v_max=v_max,
                             target_error=target, noise_factor=1.3)
    assert rho * s["force"] * ly**2 / (8 * eta) == pytest.approx(v_max)  # the Poiseuille peak
    tau1 = rho * ly**2 / (math.pi**2 * eta)
    assert s["relaxation_time"] == pytest.approx(tau1)
    predicted = 1.3 * math.sqrt(4 * tau1 / (rho * volume * s["analysed_time"])) / v_max
    assert predicted == pytest.approx(target)
    assert s["steps"] % s["sample_every"] == 0
    assert s["steps"] * 0.02 >= s["analysed_time"] + 8 * tau1
    # a loose target still leaves ten blocks of two relaxation times
    loose = sa.poiseuille_sizing(eta_prior=eta, density=rho, ly=ly, volume=volume, dt=0.02, v_max=v_max, target_error=0.5)
    assert loose["analysed_time"] == pytest.approx(sa.MIN_ANALYSED_RELAXATION_TIMES * tau1)
    with pytest.raises(sa.SpeedAccuracyInputError, match="target_error"):
        sa.poiseuille_sizing(eta_prior=eta, density=rho, ly=ly, volume=volume, dt=0.02, v_max=v_max, target_error=0)


def test_swim_sizing_from_the_diffusion_along_the_axis():
    s = sa.swim_sizing(bz=6, bx=3, B1=0.05, eta_prior=18.5, dt=0.02, target_error=0.05, discard_time=20)
    diffusion = 1.0 / translational_friction(6, 3, 18.5)[0]
    assert s["U0"] == pytest.approx(float(swim_speed(6, 3, 0.05)))
    assert math.sqrt(2 * diffusion / s["analysed_time"]) == pytest.approx(0.05 * s["U0"])
    assert s["steps"] == math.ceil((s["analysed_time"] + 20) / 0.02)


# --- the grids of config/speed_accuracy.yaml ----------------------------------------------------------


def test_the_quick_grid_has_one_job_per_setting_and_the_engine_accepts_every_scene():
    import warnings

    from engine.scene import scene_from_dict

    jobs = sa.expand_grid(CONFIG, "quick")
    poiseuille = [j for j, s in jobs.items() if s["kind"] == "poiseuille"]
    assert len(poiseuille) == 2 * 3 * 3 + 2  # collisions x densities x dts, + the two thread jobs
    assert sorted(s["bx"] for s in jobs.values() if s["kind"] == "swim") == [2, 3, 4]
    assert {s["threads"] for s in jobs.values()} == {1, 2}
    assert "poiseuille/srd+a_n10_dt0.02_e0.025_t1" in jobs and "swim/bx3_e0.08_t1" in jobs
    for s in jobs.values():
        scene = sa.poiseuille_scene(s) if s["kind"] == "poiseuille" else sa.body_scene(s)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            built = scene_from_dict(scene)
        assert built.run.steps == s["steps"]
        if s["kind"] == "poiseuille" and s["collision"] == "srd":  # sized from the SRD formula
            eta = float(srd_viscosity(s["density"], 130, s["dt"]))
            assert s["density"] * s["force"] * 100 / (8 * eta) == pytest.approx(0.12, rel=1e-5)
    # bx = 6 and passive equipartition only in the large grid
    large = sa.expand_grid(CONFIG, "large")
    assert 6.0 in {s["bx"] for s in large.values() if s["kind"] == "swim"}
    assert "equipartition_omega_axial" in sa.grid_observables(large)
    assert "equipartition_omega_axial" not in sa.grid_observables(jobs)
    with pytest.raises(sa.SpeedAccuracyInputError, match="huge"):
        sa.expand_grid(CONFIG, "huge")


def test_job_names_say_the_knobs():
    setting = {"kind": "poiseuille", "collision": "srd", "density": 10.0, "dt": 0.05, "threads": 2, "target_error": 0.015}
    assert sa.job_id(setting) == "poiseuille/srd_n10_dt0.05_e0.015_t2"
    with pytest.raises(sa.SpeedAccuracyInputError, match="kind"):
        sa.job_id({**setting, "kind": "kolmogorov"})


# --- the workflow target -----------------------------------------------------------------------------


@pytest.fixture(scope="module")
def repo_copy(tmp_path_factory):
    copy = tmp_path_factory.mktemp("speed_accuracy") / "repo"
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", "results", ".snakemake")
    for name in ("workflow", "config", "analysis", "engine"):
        shutil.copytree(REPO / name, copy / name, ignore=ignore)
    shutil.copy(REPO / "Snakefile", copy / "Snakefile")
    return copy


def dry_run(copy, *args):
    command = [sys.executable, "-m", "snakemake", "-s", str(copy / "Snakefile"), "--directory", str(copy), "-n", *args]
    result = subprocess.run(command, capture_output=True, text=True, timeout=300)
    return result.returncode, result.stdout + result.stderr


def job_stats(output):
    return {m.group(1): int(m.group(2)) for m in re.finditer(r"^(\w+)\s+(\d+)$", output.split("Job stats:")[-1], re.MULTILINE)}


def test_the_target_resolves_to_one_job_per_setting_and_is_not_in_rule_all(repo_copy):
    code, output = dry_run(repo_copy, "speed_accuracy", "speed_accuracy_large")
    assert code == 0, output[-3000:]
    jobs = set(re.findall(r"wildcards: job=(\S+)", output))
    expected = set(sa.expand_grid(CONFIG, "quick")) | set(sa.expand_grid(CONFIG, "large"))
    assert jobs == expected
    stats = job_stats(output)
    assert stats["speed_accuracy_job"] == len(expected)
    for rule in ("table", "pareto", "recommendations"):
        assert stats[f"speed_accuracy_{rule}_quick"] == 1 and stats[f"speed_accuracy_{rule}_large"] == 1
    assert "results/speed_accuracy/pareto_swim_speed.png" in output
    assert "results/speed_accuracy/large/pareto_equipartition_omega_axial.png" in output
    # the default target does not reach the study
    snakefile = (REPO / "Snakefile").read_text()
    rule_all = snakefile[snakefile.index("rule all:"):]
    assert "speed_accuracy" not in rule_all
    assert 'include: "workflow/rules/speed_accuracy.smk"' in snakefile


def test_the_config_key_speed_accuracy_config_selects_another_grids_file(repo_copy, tmp_path):
    # a file whose quick grid holds the default quick grid's swimmers only (and no other grid),
    # given relative to the repository or absolute
    other = {key: value for key, value in CONFIG.items() if key != "grids"}
    other["grids"] = {"quick": {key: value for key, value in CONFIG["grids"]["quick"].items() if key in ("fluid", "swim")}}
    expected = set(sa.expand_grid(other, "quick"))
    assert expected and expected < set(sa.expand_grid(CONFIG, "quick"))
    (repo_copy / "config" / "speed_accuracy_other.yaml").write_text(yaml.safe_dump(other))
    (tmp_path / "other.yaml").write_text(yaml.safe_dump(other))
    for path in ("config/speed_accuracy_other.yaml", str(tmp_path / "other.yaml")):
        code, output = dry_run(repo_copy, "speed_accuracy", "--config", f"speed_accuracy_config={path}")
        assert code == 0, output[-3000:]
        assert set(re.findall(r"wildcards: job=(\S+)", output)) == expected
        assert job_stats(output)["speed_accuracy_job"] == len(expected)
    # the default file's other grids are gone with it
    code, output = dry_run(repo_copy, "speed_accuracy_large", "--config", "speed_accuracy_config=config/speed_accuracy_other.yaml")
    assert code != 0 and "Job stats" not in output


def test_a_missing_grids_file_is_one_line_naming_the_key(repo_copy):
    code, output = dry_run(repo_copy, "speed_accuracy", "--config", "speed_accuracy_config=config/nothing.yaml")
    assert code != 0 and "Job stats" not in output
    assert "Invalid config (config/config.yaml + --config): speed_accuracy_config = 'config/nothing.yaml': no such file" in output
    assert "Traceback" not in output


# --- stored jobs in results/reference/speed_accuracy/ ---------------------------------------------


@pytest.fixture(scope="module")
def repo_with_reference(tmp_path_factory):
    copy = tmp_path_factory.mktemp("speed_accuracy_reference") / "repo"
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", "results", ".snakemake")
    for name in ("workflow", "config", "analysis", "engine"):
        shutil.copytree(REPO / name, copy / name, ignore=ignore)
    shutil.copy(REPO / "Snakefile", copy / "Snakefile")
    shutil.copytree(REPO / "results" / "reference" / "speed_accuracy", copy / "results" / "reference" / "speed_accuracy")
    return copy


def dry_run_files(output, field):
    return {path for line in re.findall(rf"^\s+{field}: (.+)$", output, re.MULTILINE) for path in line.split(", ")}


def test_the_default_targets_read_the_stored_jobs_and_write_the_ignored_folder(repo_with_reference):
    targets = ("speed_accuracy", "speed_accuracy_medium", "speed_accuracy_swim_box")
    code, output = dry_run(repo_with_reference, *targets)
    assert code == 0, output[-3000:]
    assert "speed_accuracy_job" not in job_stats(output)  # nothing to simulate: redrawn from the stored jobs
    inputs, outputs = dry_run_files(output, "input"), dry_run_files(output, "output")
    jobs = set(sa.expand_grid(CONFIG, "quick")) | set(sa.expand_grid(CONFIG, "medium")) | set(sa.expand_grid(CONFIG, "swim_box"))
    assert {path for path in inputs if "/jobs/" in path} == {f"results/reference/speed_accuracy/jobs/{job}.csv" for job in jobs}
    assert outputs and all(path.startswith("results/speed_accuracy/") for path in outputs)
    for grid in ("", "medium/", "swim_box/"):
        assert f"results/speed_accuracy/{grid}table.csv" in outputs
        assert f"results/speed_accuracy/{grid}recommendations.md" in outputs
    assert "results/speed_accuracy/pareto_swim_speed.pdf" in outputs


def test_a_forced_or_fresh_job_is_the_job_rules_output(repo_with_reference):
    quick = set(sa.expand_grid(CONFIG, "quick"))
    code, output = dry_run(repo_with_reference, "speed_accuracy", "--forcerun", "speed_accuracy_job")
    assert code == 0, output[-3000:]
    assert job_stats(output)["speed_accuracy_job"] == len(quick)
    assert not any(path.startswith("results/reference/") for path in dry_run_files(output, "input"))
    # one job forced by its file, or one whose fresh CSV exists: that one job only
    job = sorted(quick)[0]
    fresh = f"results/speed_accuracy/jobs/{job}.csv"
    code, output = dry_run(repo_with_reference, "speed_accuracy", "--forcerun", fresh)
    assert code == 0, output[-3000:]
    assert job_stats(output)["speed_accuracy_job"] == 1 and fresh in dry_run_files(output, "output")
    path = repo_with_reference / fresh
    path.parent.mkdir(parents=True)
    shutil.copy(repo_with_reference / "results" / "reference" / "speed_accuracy" / "jobs" / f"{job}.csv", path)
    try:
        code, output = dry_run(repo_with_reference, "speed_accuracy")
        assert code == 0, output[-3000:]
        inputs = dry_run_files(output, "input")
        assert fresh in inputs and f"results/reference/speed_accuracy/jobs/{job}.csv" not in inputs
    finally:
        shutil.rmtree(repo_with_reference / "results" / "speed_accuracy")


def test_the_reference_rule_declares_no_outputs(repo_with_reference):
    code, output = dry_run(repo_with_reference, "speed_accuracy_reference")
    assert code == 0, output[-3000:]
    assert job_stats(output)["speed_accuracy_reference"] == 1 and "speed_accuracy_job" not in job_stats(output)
    assert not any(path.startswith("results/reference/") for path in dry_run_files(output, "output"))
