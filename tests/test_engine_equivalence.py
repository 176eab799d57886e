"""The engine against its predecessor: the same physics, measured side by side (slow).

The rewrite of the particle layout (every step in cell order, the fused pass, new random
streams for the rotation axes) changes every trajectory, so the check is statistical: the
viscosity and the temperature of a Poiseuille run, and the swimming speed of a spherical
squirmer, from this engine and from revision REFERENCE_REVISION (a git worktree, run through
its own `python -m engine run`), must agree within four combined standard errors.

    python -m pytest tests/test_engine_equivalence.py -m slow -q -s
"""

import math
import os
import subprocess
import sys

import numpy as np
import pytest
import yaml

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
REFERENCE_REVISION = "da42818"  # the last engine before the cell-ordered layout

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def reference_engine(tmp_path_factory):
    path = tmp_path_factory.mktemp("reference") / "engine"
    r = subprocess.run(["git", "-C", REPO, "worktree", "add", "--detach", "-f", str(path), REFERENCE_REVISION],
                       capture_output=True, text=True)
    if r.returncode != 0:
        pytest.skip(f"revision {REFERENCE_REVISION} is not in this clone's history: {r.stderr.strip()}")
    yield str(path)
    subprocess.run(["git", "-C", REPO, "worktree", "remove", "--force", str(path)], capture_output=True)


def _run(repo, scene, out, threads=2):
    path = out.with_suffix(".yaml")
    path.write_text(yaml.safe_dump(scene))
    env = dict(os.environ, PYTHONPATH=repo)
    r = subprocess.run([sys.executable, "-m", "engine", "run", str(path), "--out", str(out), "--quiet",
                        "--threads", str(threads)], cwd=repo, env=env, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-2000:]
    from engine.io import read_run

    return read_run(out)


def _both(reference_engine, scene, tmp_path, name):
    return (_run(REPO, scene, tmp_path / f"{name}_new.nc"),
            _run(reference_engine, scene, tmp_path / f"{name}_reference.nc"))


def _agree(a, da, b, db, what):
    combined = math.hypot(da, db)
    print(f"{what}: this engine {a:.5g} ± {da:.2g}, reference {b:.5g} ± {db:.2g}, "
          f"difference {(a - b) / combined:+.2f} combined standard errors")
    assert abs(a - b) < 4.0 * combined


def test_poiseuille_viscosity_and_temperature_agree(reference_engine, tmp_path):
    from analysis.viscosity import poiseuille_viscosity

    scene = {"box": [10, 10, 10], "walls": "slit",
             "fluid": {"density": 10, "collision": "srd+a", "angle": 130, "dt": 0.02, "thermostat": "mbs",
                       "force": [0.016, 0.0, 0.0]},
             "run": {"steps": 40_000, "seed": 11, "sample_every": 50}}
    new, ref = _both(reference_engine, scene, tmp_path, "poiseuille")
    eta = [poiseuille_viscosity(run) for run in (new, ref)]
    _agree(eta[0].viscosity, eta[0].viscosity_error, eta[1].viscosity, eta[1].viscosity_error, "eta")
    assert eta[0].relative_error < 0.03  # resolves a 10 % difference
    temperatures = []
    for run in (new, ref):
        t = run["temperature"].values[len(run["temperature"]) // 5:]
        blocks = np.array([b.mean() for b in np.array_split(t, 10)])
        temperatures.append((blocks.mean(), blocks.std(ddof=1) / math.sqrt(len(blocks))))
    _agree(*temperatures[0], *temperatures[1], "kT")


def test_squirmer_speed_agrees(reference_engine, tmp_path):
    from analysis.statistics import block_mean

    L = 18
    scene = {"box": [L, L, L], "walls": "none",
             "fluid": {"density": 10, "collision": "srd+a", "angle": 130, "dt": 0.02, "thermostat": "mbs"},
             "run": {"steps": 12_000, "seed": 3, "sample_every": 10},
             "bodies": [{"bz": 3.0, "bx": 3.0, "B1": 0.05, "beta": 0.0, "position": [L / 2] * 3,
                         "orientation": [0.0, 0.0, 1.0]}]}
    speeds = []
    for run in _both(reference_engine, scene, tmp_path, "squirmer"):
        along = np.einsum("tk,tk->t", run["orientation"].values[:, 0], run["velocity"].values[:, 0])
        speeds.append(block_mean(along[len(along) // 10:], 20))
    _agree(*speeds[0], *speeds[1], "<e.U>")
    assert speeds[0][0] > 0.5 * 2.0 / 3.0 * 0.05  # it swims forward, at the order of U0 = 2 B1/3
