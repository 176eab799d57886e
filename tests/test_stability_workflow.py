"""The `stability` target (workflow/rules/stability.smk), through Snakemake's command line.

Dry runs in a copy of the repository (results, engine and analysis as they are, the reference
in results/reference/stability/ with the stored CSVs of the long sweeps included): the default
target `stability` runs the cheap scripts and only re-plots the long sweeps from the reference
into the ignored results/stability/; `--config stability_full=true` adds the sweeps, whose fresh
CSVs the plots then read; `rule all` does not reach it.
"""

import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
RULES = "workflow/rules/stability.smk"
CHEAP = {"stability", "stability_theory", "stability_steric", "stability_mach_plot", "stability_timestep_plot",
         "stability_thermostat_plot"}
SWEEPS = {"stability_mach_sweep", "stability_timestep_sweep", "stability_thermostat_sweep"}


@pytest.fixture(scope="module")
def repo_copy(tmp_path_factory):
    copy = tmp_path_factory.mktemp("stability") / "repo"
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", ".snakemake")
    for name in ("workflow", "config", "analysis", "engine", "studies", "tests"):
        shutil.copytree(REPO / name, copy / name, ignore=ignore)
    shutil.copytree(REPO / "results" / "reference" / "stability", copy / "results" / "reference" / "stability")
    shutil.copy(REPO / "Snakefile", copy / "Snakefile")
    return copy


def snakemake(copy, *args, snakefile=RULES):
    # --forceall: every job of the target is scheduled, whatever the stored files' times
    command = [sys.executable, "-m", "snakemake", "-s", str(copy / snakefile), "--directory", str(copy), "-n",
               "--forceall", *args]
    result = subprocess.run(command, capture_output=True, text=True, timeout=300)
    return result.returncode, result.stdout + result.stderr


def dry_run(copy, *args, snakefile=RULES, full=None):
    """Job counts; full=None leaves stability_full out of the config (its default: false)."""
    config = [] if full is None else ["--config", f"stability_full={full}"]
    code, output = snakemake(copy, *args, *config, snakefile=snakefile)
    assert code == 0, output[-4000:]
    table = output.split("Job stats:")[-1]
    return {m.group(1): int(m.group(2)) for m in re.finditer(r"^(\w+)\s+(\d+)$", table, re.MULTILINE)}


def test_stability_target_runs_the_cheap_scripts_and_replots_the_sweeps(repo_copy):
    jobs = dry_run(repo_copy, "stability")
    assert set(jobs) - {"total"} == CHEAP
    assert all(jobs[rule] == 1 for rule in CHEAP)


def files(output, field):
    """The paths a dry run names on its `input:` or `output:` lines."""
    return {path for line in re.findall(rf"^\s+{field}: (.+)$", output, re.MULTILINE) for path in line.split(", ")}


PLOTTED = {"mach.csv", "timestep.csv", "thermostat.csv", "thermostat_traces.csv"}


def test_the_default_target_reads_the_reference_and_writes_the_ignored_folder(repo_copy):
    code, output = snakemake(repo_copy, "stability", "--printshellcmds")
    assert code == 0, output[-4000:]
    inputs, outputs = files(output, "input"), files(output, "output")
    assert output.count("--plot-only --data results/reference/stability") == 3
    assert {f"results/reference/stability/{name}" for name in PLOTTED} <= inputs
    assert not {path for path in inputs if path.startswith("results/stability/") and not path.endswith(".png")}
    assert outputs and all(path.startswith("results/stability/") for path in outputs)
    assert {f"results/stability/{name}.png" for name in ("theory", "steric", "thermostat", "mach", "timestep")} <= outputs
    # with the long sweeps rerun, the plots read their fresh CSVs and nothing from the reference
    code, output = snakemake(repo_copy, "stability", "--config", "stability_full=true")
    assert code == 0, output[-4000:]
    inputs, outputs = files(output, "input"), files(output, "output")
    assert {f"results/stability/{name}" for name in PLOTTED} <= inputs and {f"results/stability/{name}" for name in PLOTTED} <= outputs
    assert not any(path.startswith("results/reference/") for path in inputs | outputs)


def test_fresh_csvs_in_the_ignored_folder_replace_the_reference(tmp_path):
    copy = tmp_path / "repo"
    for name in ("workflow", "studies", "analysis", "engine"):
        shutil.copytree(REPO / name, copy / name, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    shutil.copytree(REPO / "results" / "reference" / "stability", copy / "results" / "reference" / "stability")
    (copy / "results" / "stability").mkdir()
    shutil.copy(REPO / "results" / "reference" / "stability" / "mach.csv", copy / "results" / "stability" / "mach.csv")
    code, output = snakemake(copy, "stability")
    assert code == 0, output[-4000:]
    inputs = files(output, "input")
    assert "results/stability/mach.csv" in inputs and "results/reference/stability/mach.csv" not in inputs
    assert "results/reference/stability/timestep.csv" in inputs


def test_the_reference_rule_copies_fresh_files_only(repo_copy):
    code, output = snakemake(repo_copy, "stability_reference")  # no fresh sweep CSVs: refused
    assert code != 0 and "results/stability/mach.csv" in output
    code, output = snakemake(repo_copy, "stability_reference", "--config", "stability_full=true")
    assert code == 0, output[-4000:]
    assert not any(path.startswith("results/reference/") for path in files(output, "output"))


@pytest.mark.parametrize("value", ["true", "True"])  # --config hands true on as a string, True as a boolean
def test_the_full_key_adds_the_long_sweeps(repo_copy, value):
    jobs = dry_run(repo_copy, "stability", full=value)
    assert set(jobs) - {"total"} == CHEAP | SWEEPS
    assert set(dry_run(repo_copy, "stability", full="false")) - {"total"} == CHEAP


@pytest.mark.parametrize("snakefile", [RULES, "Snakefile"])
def test_a_bad_full_value_is_one_line_naming_it(repo_copy, snakefile):
    if snakefile == "Snakefile" and not _included():
        pytest.skip("Snakefile lacks the stability rules")
    code, output = snakemake(repo_copy, "stability", "--config", "stability_full=yes", snakefile=snakefile)
    assert code != 0 and "Job stats" not in output
    assert "stability_full = 'yes': 'yes' is not of type 'boolean'" in output
    assert "Failed validating" not in output and "Traceback" not in output


def test_every_figure_has_a_caption_file():
    text = (REPO / RULES).read_text()
    captions = set(re.findall(r'caption=f?"\.\./report/(stability_\{?\w+\}?\.rst)"', text))
    assert captions, "no report(...) captions found"
    for name in ("theory", "steric", "thermostat", "mach", "timestep"):
        assert (REPO / "workflow" / "report" / f"stability_{name}.rst").read_text().strip()


def _included():
    return re.search(r'^include:\s*"workflow/rules/stability\.smk"', (REPO / "Snakefile").read_text(), re.MULTILINE)


@pytest.mark.skipif(not _included(), reason='Snakefile lacks include: "workflow/rules/stability.smk" (the lead adds it)')
def test_stability_through_the_top_level_snakefile_and_not_in_rule_all(repo_copy):
    assert set(dry_run(repo_copy, "stability", snakefile="Snakefile")) - {"total"} == CHEAP
    assert set(dry_run(repo_copy, "stability", snakefile="Snakefile", full="true")) - {"total"} == CHEAP | SWEEPS
    default = dry_run(repo_copy, snakefile="Snakefile")
    assert not any(rule.startswith("stability") for rule in default)
