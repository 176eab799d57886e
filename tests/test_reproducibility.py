"""Same scene and seed, same bytes: for any thread count, and across an interrupted run."""

import hashlib
import os
import signal
import subprocess
import sys
import time

import numba
import numpy as np
import pytest
import yaml

from engine.fluid_pass import CELLS_PER_BLOCK, MAX_BLOCKS_PER_CHUNK, MIN_CHUNKS, chunk_cells, n_chunks, range_chunks
from engine.simulation import Simulation

from conftest import make_scene

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _state_after(scene, steps, threads):
    numba.set_num_threads(threads)
    try:
        sim = Simulation(scene)
        for k in range(steps):
            sim.do_step(sample=(k % 5 == 0))
        return sim.x.copy(), sim.v.copy(), sim.temperature()
    finally:
        numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="needs 2 threads")
@pytest.mark.parametrize("walls", ["none", "slit"])
def test_bit_identical_for_any_thread_count(walls):
    # several work chunks, so that two threads share the work
    scene = make_scene(box=(16, 12, 14), walls=walls, thermostat="mbs", force=[1e-3, 0, 0])
    x1, v1, t1 = _state_after(scene, 25, 1)
    x2, v2, t2 = _state_after(scene, 25, 2)
    assert x1.shape[0] > 16384
    assert np.array_equal(x1, x2) and np.array_equal(v1, v2) and t1 == t2


@pytest.mark.parametrize("ncells", [1, 127, 129, 3456, 18432, 40000, 64800, 262144])
def test_chunks_tile_the_grid_so_that_two_threads_share_it_evenly(ncells):
    # the chunks are the unit of threads and partial sums: they must cover every cell once, in
    # order, and be small enough in small grids that two threads get nearly equal shares
    nch = n_chunks(ncells)
    bounds = [chunk_cells(ch, ncells) for ch in range(nch)]
    assert bounds[0][0] == 0 and bounds[-1][1] == ncells
    assert all(a[1] == b[0] for a, b in zip(bounds, bounds[1:]))
    sizes = [hi - lo for lo, hi in bounds]
    assert min(sizes) > 0 and max(sizes) <= MAX_BLOCKS_PER_CHUNK * CELLS_PER_BLOCK
    nblocks = -(-ncells // CELLS_PER_BLOCK)
    assert nch >= min(nblocks, MIN_CHUNKS)
    shares = []
    for t in range(2):
        lo, hi = range_chunks(t, 2, nch)
        shares.append(sum(sizes[lo:hi]))
    assert sum(shares) == ncells
    assert abs(shares[0] - shares[1]) <= max(sizes)
    if nblocks >= MIN_CHUNKS:
        assert abs(shares[0] - shares[1]) <= 0.07 * ncells


def _scene_file(tmp_path, steps=300, sample_every=20):
    d = make_scene(box=(10, 6, 8), walls="slit", steps=steps, sample_every=sample_every,
                   thermostat="mbs", force=[0.002, 0, 0]).to_dict()
    path = tmp_path / "scene.yaml"
    path.write_text(yaml.safe_dump(d))
    return path


def _engine(*args, **kw):
    return subprocess.run([sys.executable, "-m", "engine", "run", *map(str, args), "--quiet"],
                          cwd=REPO, capture_output=True, text=True, **kw)


def _sha(path):
    return hashlib.sha256(open(path, "rb").read()).hexdigest()


def test_cli_output_is_bit_identical_for_1_and_2_threads(tmp_path):
    scene = _scene_file(tmp_path, steps=60)
    for threads in (1, 2):
        r = _engine(scene, "--out", tmp_path / f"t{threads}.nc", "--threads", threads)
        assert r.returncode == 0, r.stderr
    assert _sha(tmp_path / "t1.nc") == _sha(tmp_path / "t2.nc")


def _interrupted_run(tmp_path, sig):
    """A 3000-step run with a checkpoint every 500 steps, sent `sig` once its first checkpoint
    exists, and the same scene run whole: (scene file, whole run, output, checkpoint, exit
    code, stderr). Skips if the run ends before the signal arrives."""
    scene = _scene_file(tmp_path, steps=3000, sample_every=100)
    ref = tmp_path / "ref.nc"
    assert _engine(scene, "--out", ref, "--threads", 1).returncode == 0
    out = tmp_path / "run.nc"
    ckpt = tmp_path / "run.ckpt.npz"
    proc = subprocess.Popen([sys.executable, "-m", "engine", "run", str(scene), "--out", str(out),
                             "--threads", "1", "--checkpoint-every", "500", "--quiet"], cwd=REPO,
                            stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 300
    while not ckpt.exists() and time.time() < deadline and proc.poll() is None:
        time.sleep(0.05)
    assert ckpt.exists(), "no checkpoint was written"
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=120)
    if out.exists():
        pytest.skip("the run finished before the signal arrived (machine too fast for this test)")
    return scene, ref, out, ckpt, proc.returncode, err


def _resume_gives_the_whole_run(scene, ref, out):
    r = _engine(scene, "--out", out, "--threads", 2, "--resume", "--checkpoint-every", "500")
    assert r.returncode == 0, r.stderr
    assert _sha(out) == _sha(ref)


def test_run_killed_with_sigkill_resumes_to_the_same_bytes(tmp_path):
    scene, ref, out, ckpt, _, _ = _interrupted_run(tmp_path, signal.SIGKILL)
    _resume_gives_the_whole_run(scene, ref, out)
    assert not ckpt.exists()  # removed once the run is complete


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_sigint_and_sigterm_save_a_checkpoint_and_say_how_to_resume(tmp_path, sig):
    scene, ref, out, _, code, err = _interrupted_run(tmp_path, sig)
    assert code == 128 + sig, err
    said = [line for line in err.splitlines() if "stopped by" in line]
    assert len(said) == 1 and "Traceback" not in err, err  # one line, no traceback
    assert f"stopped by {signal.Signals(sig).name} at step" in said[0] and "--resume" in said[0]
    _resume_gives_the_whole_run(scene, ref, out)
