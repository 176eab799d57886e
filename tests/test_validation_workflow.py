"""The `validation` target (workflow/rules/validation.smk): the single-body validations of
config/validation.yaml as rules, and a tiny real run of two swimmers and their Fig. 5."""

import re
import subprocess
import sys
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parents[1]


def snakemake(workdir, *args, timeout=600):
    command = [sys.executable, "-m", "snakemake", "-s", str(REPO / "Snakefile"), "--directory", str(workdir), *args]
    result = subprocess.run(command, capture_output=True, text=True, timeout=timeout)
    return result.returncode, result.stdout + result.stderr


def job_counts(output):
    table = output.split("Job stats:")[-1]
    return {m.group(1): int(m.group(2)) for m in re.finditer(r"^(\w+)\s+(\d+)$", table, re.MULTILINE)}


def test_the_validation_target_plans_every_run_and_figure_of_its_config(tmp_path):
    config = yaml.safe_load((REPO / "config" / "validation.yaml").read_text())
    flows = sum(args.startswith("flow ") for args in config["runs"])
    code, output = snakemake(tmp_path, "-n", "validation")
    assert code == 0, output[-4000:]
    jobs = job_counts(output)
    assert jobs["validation_flow_run"] == flows and jobs["validation_run"] == len(config["runs"]) - flows
    assert jobs["validation_figure"] == len(config["figures"])
    # a run's arguments name it: the Fig. 4 body of the record, checkpointed every 20000 steps
    assert "--steps 1000000 --sample-every 10 --chunk-steps 20000" in snakemake(
        tmp_path, "-n", "-p", "results/validation_bodies/orientation_bz6_bx3_L26_s1.npz")[1]


def test_a_figure_of_a_run_the_config_does_not_list_is_refused_before_any_job(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump({"runs": ["swim --bz 2 --bx 1 --box 10 --steps 100"],
                                   "figures": {"figure_5": {"draw": "figure5", "runs": ["swim_bz2_bx1_L10_s9_B0.05_beta0"]}}}))
    code, output = snakemake(tmp_path, "-n", "validation", "--config", f"validation_config={bad}")
    assert code != 0
    assert "figures.figure_5.runs: ['swim_bz2_bx1_L10_s9_B0.05_beta0'] are not among the runs" in output
    assert "swim_bz2_bx1_L10_s1_B0.05_beta0" in output  # the names it has


def test_two_tiny_swimmers_run_and_draw_fig_5(tmp_path):
    """Two 300-step runs of a small squirmer through the rules (python -m engine run each) and
    the figure drawn from their saved traces, all in a working directory outside the repository."""
    tiny = tmp_path / "tiny.yaml"
    runs = [f"swim --bz 2 --bx 1 --B1 0.5 --box 10 --steps 300 --discard 1 --seed {seed}" for seed in (1, 2)]
    tiny.write_text(yaml.safe_dump({"runs": runs, "figures": {"tiny_figure_5": {
        "draw": "figure5", "runs": [f"swim_bz2_bx1_L10_s{seed}_B0.5_beta0" for seed in (1, 2)]}}}))
    code, output = snakemake(tmp_path, "--cores", "2", "validation", "--config", f"validation_config={tiny}")
    assert code == 0, output[-4000:]
    out = tmp_path / "results" / "validation_bodies"
    assert (out / "tiny_figure_5.png").stat().st_size > 10_000
    for seed in (1, 2):
        name = f"swim_bz2_bx1_L10_s{seed}_B0.5_beta0"
        assert {f"{name}.{suffix}" for suffix in ("npz", "json", "nc", "scene.yaml", "log")} <= {p.name for p in out.iterdir()}
    log = (out / "tiny_figure_5.figure.log").read_text()
    assert "bz=2 bx=1 B1=0.5 beta=0: 2 run(s), <e.U>/U0 =" in log


def test_the_fluid_validation_target_runs_each_study_script_once_per_case(tmp_path):
    from studies import viscosity_extra, viscosity_kolmogorov

    code, output = snakemake(tmp_path, "-n", "fluid_validation")
    assert code == 0, output[-4000:]
    jobs = job_counts(output)
    assert jobs["fluid_kolmogorov"] == len(viscosity_kolmogorov.CASES)
    assert jobs["fluid_poiseuille"] == len(viscosity_extra.CASES)
    assert jobs["fluid_kinetic_temperature"] == jobs["fluid_wall_slip_model"] == 1
    # the model needs no engine: run it, in a working directory outside the repository
    code, output = snakemake(tmp_path, "--cores", "1", "results/viscosity/wall_slip_model.txt")
    assert code == 0, output[-4000:]
    lines = (tmp_path / "results" / "viscosity" / "wall_slip_model.txt").read_text().splitlines()
    assert len(lines) == 6 and "Ly =  10: wall velocity / v_max = +8.97 %, slip length = +0.246 a" in lines[1]
