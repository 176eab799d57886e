"""studies/validate_bodies.py: its runs are engine runs of its scene files (an interrupted
one continues to the trace of the uninterrupted run), its reports and figures read them."""

import importlib.util
import pathlib

import numpy as np
import pytest

from analysis import bodies_validation as bv

SCRIPT = pathlib.Path(__file__).resolve().parents[1] / "studies" / "validate_bodies.py"


@pytest.fixture
def script(tmp_path, monkeypatch):
    spec = importlib.util.spec_from_file_location("validate_bodies", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    monkeypatch.setattr(module, "OUT", tmp_path)
    return module


ARGS = ["orientation", "--bz", "2", "--bx", "1", "--box", "10", "--steps", "240", "--sample-every", "4",
        "--seed", "3", "--discard", "0", "--fit-lags", "0.16"]
TAG = "orientation_bz2_bx1_L10_s3"


def _trace(directory):
    return bv.BodyTrace.load(directory / f"{TAG}.npz")


def _interrupted_once_checkpointed(monkeypatch):
    """Make the next engine run (studies.road.launch) stop by SIGINT once its first
    checkpoint is written."""
    import signal
    import subprocess
    import time

    from studies import road

    def run_then_interrupt(command):
        checkpoint = pathlib.Path(command[command.index("--checkpoint") + 1])
        process = subprocess.Popen(command, cwd=road.REPO)
        while not checkpoint.exists() and process.poll() is None:
            time.sleep(0.005)
        process.send_signal(signal.SIGINT)
        return process.wait()

    monkeypatch.setattr(road, "launch", run_then_interrupt)


def test_an_interrupted_run_continues_to_the_uninterrupted_trace_and_refuses_another_scene(
        script, tmp_path, monkeypatch, capfd):
    """The runs are `python -m engine run` of the script's scene file: with --chunk-steps the
    engine checkpoints, an interrupted run leaves its checkpoint, the same command continues it
    to the trace of the run made in one piece, and a checkpoint of another scene is refused."""
    long_run = [{"240": "3000"}.get(a, a) for a in ARGS]
    script.main(long_run)  # one piece, no checkpoint
    whole = _trace(tmp_path)
    for suffix in ("npz", "nc", "cost.json", "json"):
        (tmp_path / f"{TAG}.{suffix}").unlink()
    with monkeypatch.context() as patch:
        _interrupted_once_checkpointed(patch)
        with pytest.raises(SystemExit, match="failed"):
            script.main(long_run + ["--chunk-steps", "80"])
    assert (tmp_path / f"{TAG}.ckpt.npz").exists() and not (tmp_path / f"{TAG}.nc").exists()
    capfd.readouterr()
    with pytest.raises(SystemExit, match="failed"):  # another sampling: another scene
        script.main([{"4": "8"}.get(a, a) for a in long_run] + ["--chunk-steps", "80"])
    assert "belongs to another scene" in capfd.readouterr().err
    script.main(long_run + ["--chunk-steps", "80"])  # the same command continues it
    resumed = _trace(tmp_path)
    assert not (tmp_path / f"{TAG}.ckpt.npz").exists()
    for name in ("time", "position", "velocity", "omega_body", "axis"):
        assert np.array_equal(getattr(resumed, name), getattr(whole, name)), name


def test_figure4_draws_data_fit_and_theory_of_a_saved_run(script, tmp_path):
    script.main(ARGS + ["--chunk-steps", "80"])
    script.main(["figure4", TAG, "--fit-lags", "0.16", "--max-lag-time", "2"])
    assert (tmp_path / "figure_4.png").stat().st_size > 10_000
    from analysis import figures

    curve = {"label": "x", "t": np.linspace(0, 10, 11), "c": np.exp(-0.1 * np.linspace(0, 10, 11)),
             "rate": 0.1, "rate_error": 0.01, "fit_time": 5.0, "theory": 0.09, "running": np.ones(11)}
    figure = figures.orientation_correlation([curve, dict(curve, label="y")])
    assert len(figure.axes[0].lines) == 6  # data, fit and theory per body
    assert len(figure.axes[1].lines) == 3  # the running D of each body and the theory's 1


def test_figure6_draws_theory_beside_a_saved_flow_run(script, tmp_path):
    script.main(["flow", "--bz", "3", "--bx", "1.5", "--B1", "0.1", "--beta", "3", "--box", "14", "--steps", "120",
                 "--fluid-every", "1", "--discard", "0", "--seed", "2"])
    name = "flow_bz3_bx1.5_L14_s2_B0.1_beta3"
    script.main(["figure6", name, "--bin", "2", "--extent", "2"])
    assert (tmp_path / f"{name}_figure_6.png").stat().st_size > 10_000


def test_report_combine_pools_flow_runs_of_one_scene_and_refuses_others(script, tmp_path, capsys):
    flow = ["flow", "--bz", "3", "--bx", "1.5", "--B1", "0.1", "--beta", "3", "--box", "14", "--steps", "120",
            "--fluid-every", "1", "--discard", "0"]
    for seed in ("2", "3"):
        script.main(flow + ["--seed", seed])
    names = ["flow_bz3_bx1.5_L14_s2_B0.1_beta3", "flow_bz3_bx1.5_L14_s3_B0.1_beta3"]
    capsys.readouterr()
    script.main(["report", "--combine", *names])
    pooled = capsys.readouterr().out
    assert "weighted mean" in pooled and "4 blocks" in pooled  # two complete blocks of 50 snapshots per run
    script.main(ARGS + ["--chunk-steps", "80"])  # an orientation run: not a flow run
    with pytest.raises(SystemExit, match="flow runs of one scene"):
        script.main(["report", "--combine", names[0], TAG])


def test_report_combine_pools_the_equipartition_of_passive_runs_by_their_length(script, tmp_path, capsys):
    script.main(ARGS)
    script.main([{"240": "160", "3": "4"}.get(a, a) for a in ARGS])  # another seed, two thirds as long
    names = [TAG, "orientation_bz2_bx1_L10_s4"]
    capsys.readouterr()
    script.main(["report", "--combine", *names])
    pooled = capsys.readouterr().out
    assert "equipartition over" in pooled
    eqs = [bv.equipartition(bv.BodyTrace.load(tmp_path / f"{n}.npz"), n_blocks=20) for n in names]
    expected = (eqs[0].angular * (236 / 4) + eqs[1].angular * (156 / 4)) / ((236 + 156) / 4)
    line = next(line for line in pooled.splitlines() if "<Ob^2> I/kT" in line)
    measured = [float(part.split("±")[0]) for part in line.split(":")[1].split()]
    assert np.allclose(measured, expected, atol=1e-4)  # weighted by the analysed time, 236 and 156 steps
    script.main([{"10": "12"}.get(a, a) for a in ARGS])  # the same body in another box
    with pytest.raises(SystemExit, match="passive runs of one body"):
        script.main(["report", "--combine", TAG, "orientation_bz2_bx1_L12_s3"])


def test_figure5_pools_seeds_per_body_and_draws_them_against_eq_29(script, tmp_path, capsys):
    swim = ["swim", "--bz", "3", "--bx", "1.5", "--B1", "0.1", "--box", "14", "--steps", "120", "--discard", "0"]
    for seed in ("2", "3"):
        script.main(swim + ["--seed", seed])
    names = ["swim_bz3_bx1.5_L14_s2_B0.1_beta0", "swim_bz3_bx1.5_L14_s3_B0.1_beta0"]
    capsys.readouterr()
    script.main(["figure5", *names])
    assert "2 run(s)" in capsys.readouterr().out  # the two seeds of one body are one point
    assert (tmp_path / "figure_5.png").stat().st_size > 10_000
    script.main(ARGS)
    with pytest.raises(SystemExit, match="swim or flow runs"):
        script.main(["figure5", TAG])
    from analysis import figures

    points = [{"e": 0.0, "u": 0.64, "error": 0.02, "beta": b, "runs": 2} for b in (-3.0, 0.0, 3.0)]
    figure = figures.swim_speed_against_eccentricity(points, np.linspace(0, 0.9, 10), np.full(10, 0.7))
    assert len(figure.axes[0].lines) >= 4  # the theory line and one marker line per beta
    assert len(figure.axes[0].containers) == 3  # one error-bar set per beta
