"""The Snakemake workflow, through its command line (python -m snakemake), on small configs.

Dry runs check the sweep size and cost printout, validation before any job starts and the
cluster profile. The caching tests run the workflow for real in a copy of the repository whose
engine command is replaced by a stand-in that writes synthetic run files in the engine's
contract layout (fast, and independent of the engine's physics); an edit of the copied
engine's sources must then rerun every run it made.
"""

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

REPO = Path(__file__).resolve().parents[1]

# A stand-in for `python -m engine run`: synthetic two-body trajectories written with the
# engine's own writer (engine.io.write_run), so the file has the contract's layout. Pullers
# (beta > 0) align and stay at a gap of 0.3 cells; the others separate after the collision.
FAKE_ENGINE_MAIN = '''
import argparse
import sys

import numpy as np

from engine import SOURCE_HASH
from engine.io import write_cost, write_run
from engine.scene import load_scene

parser = argparse.ArgumentParser(prog="fake engine")
commands = parser.add_subparsers(dest="command", required=True)
run = commands.add_parser("run")
run.add_argument("scene")
run.add_argument("--out", required=True)
run.add_argument("--threads", type=int, default=1)
run.add_argument("--device", choices=("cpu", "gpu"), default="cpu")
run.add_argument("--checkpoint-every", type=int, default=0)
run.add_argument("--resume", action="store_true")
run.add_argument("--cost", default=None)
args = parser.parse_args()
if args.command != "run":
    sys.exit(2)

scene = load_scene(args.scene)
b = scene.bodies[0]
e = b.eccentricity  # Keller-Wu U0 (Eq. 29); e = 0.87 here, far from the cancellation at e -> 0
U0 = b.B1 / e * (1 / e - (1 / e**2 - 1) * np.arctanh(e))
n = scene.run.steps // scene.run.sample_every + 1  # the initial state, then one per interval
t = np.arange(n) * scene.run.sample_every * scene.fluid.dt
tau = t * U0 / (2 * b.bz)
rng = np.random.default_rng(scene.run.seed)
meet = np.clip(tau / 0.5, 0, 1)
gap = 3.0 * (1 - meet) + 0.3 + rng.uniform(0, 0.05, n)
if b.beta <= 0:
    gap += 2.0 * np.clip(tau - 0.5, 0, None)
tilt = 0.4 * (1 - meet) if b.beta > 0 else 0.4 * (1 - meet) + 0.3 * np.clip(tau - 0.5, 0, None)
e1 = np.stack([np.sin(tilt), 0 * tilt, np.cos(tilt)], axis=1)
e2 = e1 * [-1, 1, 1]
centre = np.array(b.position) * [0, 1, 1] + [scene.box[0] / 2, 0, 0]
c1 = centre - np.outer(b.bx + gap / 2, [1, 0, 0])
c2 = centre + np.outer(b.bx + gap / 2, [1, 0, 0])
half = tilt / 2
q1 = np.stack([np.cos(half), 0 * half, np.sin(half), 0 * half], axis=1)
q2 = np.stack([np.cos(half), 0 * half, -np.sin(half), 0 * half], axis=1)
samples = {
    "time": t,
    "temperature": np.r_[np.nan, np.ones(n - 1)],  # no collision before t = 0
    "momentum": np.zeros((n, 3)),
    "velocity_profile": np.r_[np.full((1, scene.box[1], 3), np.nan), np.zeros((n - 1, scene.box[1], 3))],
    "position": np.stack([c1, c2], axis=1),
    "orientation": np.stack([e1, e2], axis=1),
    "velocity": 0.8 * U0 * np.stack([e1, e2], axis=1),
    "angular_velocity": np.zeros((n, 2, 3)),
    "quaternion": np.stack([q1, q2], axis=1),
}
if args.cost:
    write_cost(args.cost, {"labels": dict(scene.labels), "steps_timed": scene.run.steps - 1, "wall_s": 0.5,
                           "cpu_s": 0.5, "first_step_s": 0.1, "ns_per_particle_step": 42.0,
                           "threads": args.threads, "engine_version": "fake", "engine_source_hash": SOURCE_HASH})
write_run(args.out, scene, samples, engine_version="fake", git_revision="fake", source_hash=SOURCE_HASH)
'''

SMALL = {
    "name": "test",
    "reduced": "test sweep",
    "scene_template": "config/scenes/pair_slit.yaml",
    "seeds": 2,
    "engine": {"threads": 1, "cost_ns_per_particle_step": 30},
    "sampling": {"samples_per_time_unit": 10},
    "base": {
        "aspect": 2, "bx": 2, "beta": 4, "B1": 0.05, "Ly": 5, "walls": "slit", "wall_potential": True,
        "L_factor": 8, "theta0_over_pi": 0.375, "dcm_over_bz": 3, "duration": 1.5,
    },
    "studies": {"squirmer_type": {"product": {"beta": [-4, 4]}}},
    "fixed_points": {},
}  # fmt: skip


def snakemake(*args, workdir, check=True):
    """Run the Snakemake CLI on the workflow in `workdir` (a copy of the repository, so that
    runs and Snakemake's metadata stay out of the real one); return (returncode, output)."""
    command = [sys.executable, "-m", "snakemake", "-s", str(workdir / "Snakefile"), "--directory", str(workdir), *map(str, args)]
    result = subprocess.run(command, capture_output=True, text=True, timeout=600)
    output = result.stdout + result.stderr
    if check and result.returncode != 0:
        raise AssertionError(f"snakemake {' '.join(map(str, args))} failed:\n{output[-5000:]}")
    return result.returncode, output


def job_counts(output) -> dict[str, int]:
    """The dry run's job table (rule -> count)."""
    table = output.split("Job stats:")[-1]
    return {m.group(1): int(m.group(2)) for m in re.finditer(r"^(\w+)\s+(\d+)$", table, re.MULTILINE)}


def jobs_of(output, rule) -> list[str]:
    """The `run` wildcard of every job of `rule` in a dry run's output."""
    blocks = output.split(f"rule {rule}:")[1:]
    return [re.search(r"wildcards: run=(\S+)", block).group(1) for block in blocks]


def write_config(path, config):
    path.write_text(yaml.safe_dump(config, sort_keys=False))
    return path


# --- dry runs -------------------------------------------------------------------------------------


@pytest.fixture
def repo_copy(tmp_path):
    """The workflow, the configs and the analysis and engine packages, copied; the engine's
    command line replaced by the synthetic stand-in."""
    copy = tmp_path / "repo"
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", "results", ".snakemake")
    for name in ("workflow", "config", "analysis", "engine"):
        shutil.copytree(REPO / name, copy / name, ignore=ignore)
    shutil.copy(REPO / "Snakefile", copy / "Snakefile")
    (copy / "engine" / "__main__.py").write_text(FAKE_ENGINE_MAIN)
    return copy




def test_default_sweep_prints_its_size_and_cost(repo_copy):
    _, output = snakemake("-n", "--cores", "2", workdir=repo_copy)
    assert re.search(r"\[default \(reduced\)\] Sweep: 70 runs \(14 grid points x 5 seeds\), estimated [0-9.]+ core-hours", output)
    assert re.search(r"\[default \(reduced\)\] Runs to make on --cores 2: 2 runs at a time, 1 thread each, [0-9.]+ core-hours, about \d+ min of wall time", output)
    counts = job_counts(output)
    assert counts["run_engine"] == 70 and counts["observables"] == 70 and counts["aggregate"] == 1
    assert counts["summary"] == 1 and sum(v for k, v in counts.items() if k.startswith("figure_")) == 8
    assert "box_size_table" not in counts  # the box side is not swept here


def test_a_sweep_over_the_box_side_writes_the_box_size_table(repo_copy):
    config = {**SMALL, "outputs": "results/box", "studies": {"box": {"product": {"L_factor": [6, 8]}}}}
    # targets before --configfile, which takes every word after it as a config file
    snakemake("box_size_table", "--cores", "2", "--configfile", write_config(repo_copy / "box.yaml", config),
              workdir=repo_copy)
    lines = (repo_copy / "results/box/box_size.md").read_text().splitlines()
    assert lines[0].startswith("| β | Lx/bz |") and len(lines) == 4  # header, rule, two box sides
    assert lines[2].startswith("| 4 | 6 |") and lines[3].startswith("| 4 | 8 |")
    assert lines[2].endswith("| 0 |")  # the stand-in engine's 0.5 s per run, from its cost records


@pytest.mark.slow
def test_paper_study_on_the_cluster_profile(repo_copy):
    _, output = snakemake(
        "-n", "--cores", "64", "--configfile", "config/paper.yaml",
        "--workflow-profile", "workflow/profiles/slurm", workdir=repo_copy,
    )  # fmt: skip
    assert re.search(r"\[paper\] Sweep: 260 runs \(52 grid points x 5 seeds\)", output)
    assert job_counts(output)["run_engine"] == 260
    assert "[paper] Runs to make per cluster job (run_engine, 8 threads):" in output
    assert "260 jobs, 100 at a time (--jobs 100)" in output
    block = output[output.index("rule run_engine:") :].split("\n\n")[0]
    assert "threads: 8" in block
    mem_mb = int(re.search(r"mem_mb=(\d+)", block).group(1))
    runtime = int(re.search(r"runtime=(\d+)", block).group(1))
    assert 1000 < mem_mb < 16000 and 10 <= runtime < 24 * 60


def test_a_bad_config_value_fails_before_any_job(repo_copy):
    config = {**SMALL, "studies": {"s": {"product": {"beta": [4], "bx": [2, -1]}}}}
    code, output = snakemake("-n", "--configfile", write_config(repo_copy / "bad.yaml", config), workdir=repo_copy, check=False)
    assert code != 0 and "Job stats" not in output
    assert "studies.s.product.bx[1] = -1: -1 is less than or equal to the minimum of 0" in output
    assert "Failed validating" not in output  # one line, not jsonschema's dump of the schema


def test_a_sweep_keeps_its_reference_figures_in_its_own_folder(repo_copy):
    _, output = snakemake("-n", "reference", "--configfile", write_config(repo_copy / "small.yaml", SMALL), workdir=repo_copy)
    assert "results/reference/fig7_squirmer_types.png" in output  # no `reference` key: the default's folder
    config = write_config(repo_copy / "scan.yaml", {**SMALL, "reference": "results/reference/scan"})
    _, output = snakemake("-n", "reference", "--configfile", config, workdir=repo_copy)
    assert "results/reference/scan/fig7_squirmer_types.png" in output and "results/reference/scan/README.md" in output
    assert "results/reference/fig7_squirmer_types.png" not in output
    taken = write_config(repo_copy / "taken.yaml", {**SMALL, "reference": "results/reference/stability"})
    code, output = snakemake("-n", "reference", "--configfile", taken, workdir=repo_copy, check=False)
    assert code != 0 and "Job stats" not in output
    assert "reference = 'results/reference/stability' is a folder of the stability target's stored results" in output


def test_engine_device_gpu_runs_each_engine_job_on_one_gpu(repo_copy):
    config = write_config(repo_copy / "gpu.yaml", {**SMALL, "engine": {**SMALL["engine"], "device": "gpu"}})
    _, output = snakemake("-n", "-p", "--cores", "2", "--until", "run_engine", "--configfile", config, workdir=repo_copy)
    assert output.count("--device gpu") == 4 and "gpu=1" in output  # 2 grid points x 2 seeds
    _, output = snakemake("-n", "-p", "--cores", "2", "--until", "run_engine", "--configfile",
                          write_config(repo_copy / "cpu.yaml", SMALL), workdir=repo_copy)
    assert output.count("--device cpu") == 4 and "gpu=1" not in output


def test_the_default_config_needs_no_configfile_and_takes_config_overrides(repo_copy):
    _, output = snakemake("-n", "--config", "seeds=1", "--until", "run_engine", workdir=repo_copy)
    assert "[default (reduced)] Sweep: 14 runs (14 grid points x 1 seeds)" in output


def test_a_configfile_replaces_the_default_config(repo_copy):
    # merged into config/config.yaml, the default's studies (beta x bz/bx) would add points to
    # this one-point sweep; --config applies on top
    config = write_config(repo_copy / "one.yaml", {**SMALL, "studies": {"one": {}}})
    _, output = snakemake("-n", "--configfile", config, "--config", "seeds=1", "--until", "run_engine", workdir=repo_copy)
    assert "[test] Sweep: 1 runs (1 grid points x 1 seeds)" in output


def test_a_misspelt_config_key_is_one_line_naming_it(repo_copy):
    code, output = snakemake("-n", "--config", "sedds=1", workdir=repo_copy, check=False)
    assert code != 0 and "Job stats" not in output
    assert "Invalid config (config/config.yaml + --config): sedds = 1: no such key (did you mean seeds?)" in output
    assert "Failed validating" not in output and len(output.splitlines()) < 10
    config = {**SMALL, "base": {**SMALL["base"], "betaa": 4}}
    code, output = snakemake("-n", "--configfile", write_config(repo_copy / "bad.yaml", config), workdir=repo_copy, check=False)
    assert code != 0 and "base.betaa = 4: no such key (did you mean base.beta?)" in output


def test_a_grid_point_the_engine_rejects_fails_before_any_job_and_is_named(repo_copy):
    config = {**SMALL, "studies": {"s": {"product": {"Ly": [5, 4]}}}}
    code, output = snakemake("-n", "--configfile", write_config(repo_copy / "bad.yaml", config), workdir=repo_copy, check=False)
    assert code != 0 and "Job stats" not in output
    assert "grid point aspect~2/bx~2/beta~4/B1~0.05/Ly~4/walls~slit" in output
    assert "does not fit between the walls" in output


# --- cached reruns, in a copy of the repository with a stand-in engine --------------------------------


def test_cached_reruns(repo_copy):
    run = lambda *args, **kw: snakemake(*args, workdir=repo_copy, **kw)  # noqa: E731
    config = write_config(repo_copy / "small.yaml", SMALL)
    run("--cores", "2", "--configfile", config, "--until", "run_engine")
    runs = sorted(repo_copy.glob("results/runs/**/run.nc"))
    assert len(runs) == 4

    # the same config again: nothing to do
    _, output = run("-n", "--configfile", config, "--until", "run_engine")
    assert job_counts(output).get("total", 0) == 0
    assert "4 made by this engine already, 0 to make" in output

    # one more grid value: only the new point's runs
    more = write_config(repo_copy / "more.yaml", {**SMALL, "studies": {"squirmer_type": {"product": {"beta": [-4, 0, 4]}}}})
    _, output = run("-n", "--configfile", more, "--until", "run_engine")
    assert job_counts(output)["run_engine"] == 2
    assert all("/beta~0/" in run for run in jobs_of(output, "run_engine"))

    # a change of the engine's code (not a comment: the source hash leaves those out): every
    # run it made is out of date
    with open(repo_copy / "engine" / "rng.py", "a") as f:
        f.write("\n_AN_EDIT_OF_THE_ENGINE = 1\n")
    _, output = run("-n", "--configfile", config, "--until", "run_engine")
    assert job_counts(output)["run_engine"] == 4
    assert "made by this engine already" not in output  # all four are to make again
    assert "Params have changed since last execution" in output


def test_the_engine_job_execs_the_engine_and_keeps_the_log_of_every_attempt(repo_copy):
    """The stand-in fails its first attempt; with one retry the job succeeds, and both attempts'
    logs remain. The engine's pid is the shell's (exec), so a signal to the job reaches it."""
    main = repo_copy / "engine" / "__main__.py"
    main.write_text(main.read_text().replace(
        "scene = load_scene(args.scene)\n",
        "import os, pathlib\n"
        "print(f'engine pid {os.getpid()}', flush=True)\n"
        "marker = pathlib.Path(args.out).with_name('failed-once')\n"
        "if not marker.exists():\n"
        "    marker.touch()\n"
        "    sys.exit('the first attempt fails')\n"
        "scene = load_scene(args.scene)\n",
    ))  # fmt: skip
    config = write_config(repo_copy / "one.yaml", {**SMALL, "seeds": 1, "studies": {"one": {}}})
    _, output = snakemake("--cores", "1", "--retries", "1", "-p", "--configfile", config, "--until", "run_engine", workdir=repo_copy)
    assert f"exec {sys.executable} -m engine run " in output  # the interpreter that runs Snakemake
    (run,) = repo_copy.glob("results/runs/**/run.nc")
    first, second = (run.with_name(f"engine.log.{n}").read_text() for n in (1, 2))
    assert first.startswith("== attempt 1: ") and "the first attempt fails" in first
    assert second.startswith("== attempt 2: ") and run.with_name("engine.log").read_text() == second
    for log in (first, second):
        shell_pid = re.match(r"== attempt \d: .* pid (\d+)", log).group(1)
        assert f"engine pid {shell_pid}\n" in log


# --- the whole pipeline on synthetic runs -------------------------------------------------------------


@pytest.mark.slow
def test_the_whole_pipeline_and_its_report(repo_copy):
    pytest.importorskip("analysis.observables")
    run = lambda *args, **kw: snakemake(*args, workdir=repo_copy, **kw)  # noqa: E731
    # beta = 0 too: a scan of two beta >= 0, so that the summary has a critical beta
    config = write_config(repo_copy / "small.yaml", {**SMALL, "seeds": 5,
                                                     "studies": {"squirmer_type": {"product": {"beta": [-4, 0, 4]}}}})
    run("--cores", "2", "--configfile", config)
    results = repo_copy / "results"
    table = pd.read_csv(results / "aggregate/fixed_points.csv").set_index("beta")
    assert table.loc[4.0, "verdict"] == "yes" and table.loc[-4.0, "verdict"] == "no"
    from analysis.aggregate import open_timeseries
    timeseries = open_timeseries(results / "aggregate/timeseries.nc")
    assert (timeseries["cos_theta_count"].isel(tau=-1) == 5).any()  # every run reaches the axis' end
    assert table.loc[4.0, "cos_theta"] == pytest.approx(1.0, abs=1e-6)  # the stand-in's pullers end parallel
    assert table.loc[4.0, "speed"] == pytest.approx(0.8, abs=1e-6)
    for name in ("fig7_squirmer_types", "fig9_initial_angle", "phase_beta_aspect", "phase_beta_slit_width", "walls_vs_periodic", "spheres_vs_spheroids", "box_size", "capture_sensitivity"):
        assert (results / f"figures/{name}.png").stat().st_size > 10_000
        assert (results / f"figures/{name}.pdf").exists()
    summary = (results / "summary.md").read_text()
    assert "reduced sweep" in summary and "| 0.77 |" in summary
    assert re.search(r"Engine that made the runs: fake\+[0-9a-f]{64}\.", summary)  # the runs' cost records
    # the capture-criterion table, written once by its rule, is the one the summary prints
    sensitivity = pd.read_csv(results / "aggregate/capture_sensitivity.csv")
    assert len(sensitivity) == 12  # 3 late windows x 4 capture distances at the one aspect ratio
    assert "## Critical beta" in summary and "| bz/bx = 2 |" in summary
    from analysis.capture_sensitivity import markdown
    from analysis.fixed_points import Criterion
    criterion = yaml.safe_load((repo_copy / "config/config.yaml").read_text())["fixed_points"]  # SMALL's is empty
    assert "\n".join(markdown(sensitivity, Criterion(**criterion))) in summary
    # what each seed did: 15 runs, and their captures add up to the fixed-point table's
    seeds = pd.read_csv(results / "aggregate/seeds.csv")
    assert len(seeds) == 15 and (seeds.groupby("beta")["captured"].sum() == table["captured"]).all()
    every_seed = summary.split("## Every seed")[1]
    assert len(re.findall(r"^\| 4 \| \d \| yes \| ", every_seed, flags=re.M)) == 5  # beta = 4's five seeds, captured
    _, output = run("--report", results / "report.html", "--configfile", config)
    report = (results / "report.html").read_text()
    assert "fig7_squirmer_types.png" in report and "Fig. 7 of the paper" in report
    _, output = run("-n", "--configfile", config)
    assert "Nothing to be done" in output
    run("reference", "--cores", "1", "--configfile", config)
    readme = (results / "reference/README.md").read_text()
    assert "python -m snakemake --cores 2 reference" in readme and "machine:" in readme
    assert "engine speed: median 42.0 ns per particle-step" in readme  # from the runs' cost records
    assert re.search(r"^- engine that made the runs: fake\+[0-9a-f]{64}$", readme, re.M)  # the runs' own records
    assert re.search(r"^- runs: 15, 1 thread each$", readme, re.M)  # SMALL's engine.threads, as the runs recorded it
    assert (results / "reference/fig7_squirmer_types.png").stat().st_size > 10_000


# --- the figures on a synthetic aggregate ------------------------------------------------------------


def synthetic_aggregate(betas=(-4, 0, 4)):
    import xarray as xr

    from analysis import aggregate
    from analysis.sweep import canonical_point, run_path

    rng = np.random.default_rng(3)
    tau = np.round(np.arange(61) / 20, 10)
    runs = []
    base = canonical_point(SMALL["base"] | {"duration": 3})
    points = [{"beta": b} for b in betas] + [{"aspect": 3, "beta": b} for b in (0, 4)]
    points += [{"theta0_over_pi": t} for t in (0.125, 0.25)] + [{"walls": "none"}, {"aspect": 1}]
    points += [{"L_factor": 12, "beta": b} for b in (-4, 4)]
    for changes in points:
        p = {**base, **changes}
        pull = p["beta"] > 0 and p["walls"] == "slit" and p["aspect"] > 1
        for s in range(5):  # the fewest seeds that can decide (Criterion.min_seeds)
            cos = np.where(tau < 1, 0.38 + 0.4 * tau, 0.78) + rng.normal(0, 0.01, tau.size)
            ds = np.where(tau < 1, 4 * (1 - tau), 0.3) + (0 if pull else 2 * np.clip(tau - 1, 0, None))
            runs.append(
                xr.Dataset(
                    {"cos_theta": ("tau", cos), "surface_distance": ("tau", ds + rng.uniform(0, 0.05, tau.size)),
                     "swimming_speed": (("tau", "body"), np.full((tau.size, 2), 0.8))},
                    coords={"tau": tau},
                    attrs={**{k: (int(v) if isinstance(v, bool) else v) for k, v in p.items()}, "run": run_path(p, s), "seed_index": s, "engine_version": "t"},
                )
            )  # fmt: skip
    return base, aggregate.aggregate_timeseries(runs, 20)


def test_figures_from_a_synthetic_aggregate(tmp_path):
    from analysis import figures
    from analysis.fixed_points import Criterion, fixed_point_table

    base, timeseries = synthetic_aggregate()
    table = fixed_point_table(timeseries, Criterion())
    assert set(table[table["fixed_point"]]["beta"]) == {4.0}
    made = {
        "fig7": figures.figure_7(timeseries, base),
        "fig9": figures.figure_9(timeseries, base),
        "phase_aspect": figures.phase_diagram(table, base, y="aspect"),
        "phase_slit": figures.phase_diagram(table, base, y="Ly_over_bz"),
        "walls": figures.comparison(timeseries, base, "walls", "none", ("walls", "periodic y")),
        "spheres": figures.comparison(timeseries, base, "aspect", 1.0, ("spheroid", "sphere")),
        "box_size": figures.box_size(table, base),
    }
    fig7 = made["fig7"]
    assert len(fig7.axes[0].lines) == 3 and len(fig7.axes[1].collections) == 3  # three beta, shaded
    assert fig7.axes[0].get_title().endswith(r"$\theta_0 = 3\pi/8$")  # the base's theta0 as a fraction of pi
    fig9_top, fig9_bottom = made["fig9"].axes  # (a) d_s, (b) cos theta; theta0 = 1/8, 1/4, 3/8
    for ax in (fig9_top, fig9_bottom):  # each theta0's mean, and its 5 seeds faint behind it
        assert sum(line.get_alpha() is None for line in ax.lines) == 3
        assert sum(line.get_alpha() == figures.SEED_LINE["alpha"] for line in ax.lines) == 3 * 5
    fig9_legend = fig9_bottom.get_legend()
    assert [t.get_text() for t in fig9_legend.get_texts()] == [
        rf"$\theta_0 = {a}\pi{b}$, 5 seeds" for a, b in (("", "/8"), ("", "/4"), ("3", "/8"))]
    made["fig9"].canvas.draw()
    assert fig9_legend.get_window_extent().y1 < fig9_bottom.get_window_extent().y0  # below the data
    walls_only = timeseries.sel(walls=["slit"])
    lonely = figures.comparison(walls_only, base, "walls", "none", ("walls", "periodic y")).axes[0]
    assert not lonely.lines and any("nothing to compare" in t.get_text() for t in lonely.texts)  # a note only
    legend = made["walls"].axes[1].get_legend()  # the comparisons say what their lines average, below the axes
    assert legend.get_title().get_text() == "lines: mean over seeds; faint: each seed"
    assert legend.get_texts() and all(re.search(r", \d+ seeds$", t.get_text()) for t in legend.get_texts())
    # behind each mean its seeds, faint and unlabelled: as many lines as seeds with data, plus the mean
    walls_top = made["walls"].axes[0]
    faint = [line for line in walls_top.lines if line.get_alpha() == figures.SEED_LINE["alpha"]]
    means = [line for line in walls_top.lines if line.get_alpha() is None]
    around = figures.around_base(timeseries, base, ("beta", "walls"))
    seeds_drawn = int(around["surface_distance"].notnull().any("tau").sum())
    assert seeds_drawn == 4 * 5  # three beta with walls, the base's beta without
    assert len(faint) == seeds_drawn and len(means) == len(legend.get_texts())
    assert all(line.get_label().startswith("_") for line in faint)
    made["walls"].canvas.draw()
    assert legend.get_window_extent().y1 < made["walls"].axes[1].get_window_extent().y0
    import matplotlib.pyplot as plt
    ticks_figure, ticks = plt.subplots()
    ticks.set_ylim(1, 2.5)
    figures._evenly_spaced(ticks, "y", np.array([7 / 6, 2.0]))  # Ly = 7 at bz = 6, and Ly = 12
    ticks_figure.canvas.draw()
    assert [t.get_text() for t in ticks.get_yticklabels()] == ["1.167", "2"]  # three decimals at most
    plt.close(ticks_figure)
    phase = made["phase_aspect"].axes[0]
    found, missing = phase.collections[0], phase.collections[1]
    assert len(found.get_offsets()) == 2 and len(missing.get_offsets()) == 4  # fixed points: beta 4 at bz/bx 2, 3
    box_top = made["box_size"].axes[0]
    drawn = [list(c.lines[0].get_xdata()) for c in box_top.containers]  # one errorbar per beta
    assert drawn == [[], [], [8, 12]]  # beta = -4, 0: none; beta = 4: fixed points at L_factor 8 and 12
    pushers = [c for c in box_top.collections if "-4" in str(c.get_label()) and "no or undecided fixed point" in str(c.get_label())]
    assert len(pushers) == 1 and len(pushers[0].get_offsets()) == 2  # open markers at 8, 12
    for name, figure in made.items():
        paths = figures.save(figure, tmp_path / name)
        assert all(p.stat().st_size > 5_000 for p in paths)
    assert os.path.getsize(tmp_path / "fig7.pdf") > 5_000


def test_phase_diagram_marks_and_legend_stay_off_the_data():
    """The critical-beta marks (the paper's 3.7 beside a square at beta = 4, this sweep's
    interval) sit below their row, clear of every square; the legend lies outside the axes; a
    tick names each beta of the scan."""
    from analysis import figures
    from analysis.fixed_points import Criterion, fixed_point_table

    base, timeseries = synthetic_aggregate()
    figure = figures.phase_diagram(fixed_point_table(timeseries, Criterion()), base, y="aspect")
    figure.canvas.draw()
    ax = figure.axes[0]
    to_pixels = figure.dpi / 72
    squares = ax.transData.transform(ax.collections[0].get_offsets())
    assert len(squares) == 2
    half_square = 0.5 * np.sqrt(150) * to_pixels
    marks = [line for line in ax.lines if line.get_marker() in ("|", "D")]
    assert {line.get_marker() for line in marks} == {"|", "D"}  # the paper's and this sweep's
    for line in marks:
        half_mark = 0.5 * line.get_markersize() * to_pixels
        for x, y in line.get_transform().transform(line.get_xydata()):
            apart = np.abs(squares - [x, y])
            assert not np.any((apart[:, 0] < half_square + half_mark) & (apart[:, 1] < half_square + half_mark)), line
    legend, frame = ax.get_legend().get_window_extent(), ax.get_window_extent()
    assert legend.y1 < frame.y0  # below the axes
    assert [t.get_text() for t in ax.get_xticklabels()] == ["\N{MINUS SIGN}4", "0", "4"]


def test_the_paper_critical_beta_is_in_view_when_the_scan_stops_short_of_it():
    """A scan over beta = -4 to 0 only: the axis reaches past the paper's 3.7 (the legend names
    that mark, so it is drawn inside the axes, with its value beside it), and still starts at
    the scan's first beta."""
    from analysis import figures
    from analysis.fixed_points import Criterion, fixed_point_table

    base, timeseries = synthetic_aggregate(betas=(-4, -2, 0))
    table = fixed_point_table(timeseries, Criterion())
    ax = figures.phase_diagram(table[table["beta"] <= 0], base, y="aspect").axes[0]
    paper = [line.get_xdata()[0] for line in ax.lines if line.get_marker() == "|"]
    assert sorted(paper) == [figures.PAPER_CRITICAL_BETA[3.0], figures.PAPER_CRITICAL_BETA[2.0]]  # bz/bx = 3, 2
    low, high = ax.get_xlim()
    assert low < -4 and high > max(paper) and high < max(paper) + 1  # in view, and no further
    assert {"3.6", "3.7"} <= {text.get_text() for text in ax.texts}  # no tick of the scan reads them off
    assert "paper's critical" in " ".join(t.get_text() for t in ax.get_legend().get_texts())


def test_figure_7_of_a_long_beta_scan_keeps_its_legend_off_the_data():
    """Six beta: no shaded bands (they would hide each other), the legend below the axes."""
    from analysis import figures

    base, timeseries = synthetic_aggregate(betas=(-4, 0, 2, 3, 4, 5))
    figure = figures.figure_7(timeseries, base)
    figure.canvas.draw()
    top, bottom = figure.axes
    assert len(top.lines) == 6 and len(top.collections) == 0 and len(bottom.collections) == 0
    assert top.get_legend() is None
    legend = bottom.get_legend()
    assert len(legend.get_texts()) == 6 and legend.get_title().get_text() == "lines: mean over seeds"
    assert legend.get_window_extent().y1 < bottom.get_window_extent().y0  # below the lower axes


def test_bands_stay_inside_the_range_of_their_quantity():
    """A ±SD band of <cos theta> near 1 is clipped at 1 (and d_s at 0), not drawn beyond."""
    import matplotlib.pyplot as plt

    from analysis import figures

    figure, ax = plt.subplots()
    tau = np.linspace(0, 3, 31)
    figures._band(ax, tau, np.full(31, 0.95), np.full(31, 0.2), "k", "-", "x", limits=figures.COS_LIMITS)
    figures._band(ax, tau, np.full(31, 0.1), np.full(31, 0.3), "k", "-", "y", limits=figures.DS_LIMITS)
    cos_band, ds_band = (c.get_paths()[0].vertices[:, 1] for c in ax.collections)
    assert cos_band.max() == 1.0 and cos_band.min() == pytest.approx(0.75)
    assert ds_band.min() == 0.0 and ds_band.max() == pytest.approx(0.4)
    plt.close(figure)


# --- one real, tiny end-to-end run of the engine -------------------------------------------------------


def engine_available():
    result = subprocess.run([sys.executable, "-m", "engine", "run", "--help"], capture_output=True, cwd=REPO)
    return result.returncode == 0


@pytest.mark.slow
@pytest.mark.skipif(not engine_available(), reason="the engine's command line is not there yet")
def test_a_real_engine_run_end_to_end(tmp_path):
    """Two seeds of one point, run to tU0/sigma = 0.2 by the real engine, through observables,
    aggregation, fixed points, Fig. 7 and the summary (workdir outside the repository)."""
    import xarray as xr

    config = write_config(tmp_path / "tiny.yaml", {**SMALL, "base": {**SMALL["base"], "duration": 0.2}, "studies": {"one": {}}})
    targets = ["results/summary.md", "results/figures/fig7_squirmer_types.png"]
    command = [sys.executable, "-m", "snakemake", "-s", str(REPO / "Snakefile"), "--directory", str(tmp_path)]
    result = subprocess.run([*command, *targets, "--cores", "2", "--configfile", str(config)], capture_output=True, text=True, timeout=1800)
    assert result.returncode == 0, (result.stdout + result.stderr)[-5000:]
    runs = sorted(tmp_path.glob("results/runs/**/run.nc"))
    assert len(runs) == 2
    with xr.open_dataset(runs[0]) as run:
        assert run["position"].dims == ("time", "body", "component") and run.sizes["body"] == 2
        assert {"orientation", "velocity", "angular_velocity", "quaternion", "temperature"} <= set(run.data_vars)
        seed = int(run.attrs["run_seed"])
    from analysis.sweep import canonical_point, engine_seed

    assert seed in {engine_seed(canonical_point(SMALL["base"] | {"duration": 0.2}), i) for i in range(2)}
    with xr.open_dataset(runs[0].with_name("observables.nc")) as obs:
        # the run ends with the first sample at or past tU0/sigma = 0.2 (samples 0.1 apart)
        assert np.isfinite(obs["cos_theta"]).all() and 0.2 <= obs["tau"].values[-1] < 0.2 + 0.1
        assert obs["cos_theta"].values[0] == pytest.approx(np.cos(0.375 * np.pi), abs=1e-9)
    assert len(pd.read_csv(tmp_path / "results/aggregate/fixed_points.csv")) == 1
    assert "test sweep" in (tmp_path / "results/summary.md").read_text()
