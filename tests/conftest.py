import os

# The GPU engine's tests (tests/test_gpu.py) run in numba's CUDA simulator unless the
# environment chooses (NUMBA_ENABLE_CUDASIM=0 on a machine with a GPU); numba reads the variable
# when it is first imported, so it is set before anything imports it.
os.environ.setdefault("NUMBA_ENABLE_CUDASIM", "1")
# The suite runs on every core (pytest -n auto): numba's default OpenMP layer would busy-wait for
# a core another test holds; passive waiting keeps a two-thread test near its one-thread speed
# (docs/records/performance.md, "Threads"). Read when numba first starts its threads.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

import pytest

from engine.scene import scene_from_dict


def make_scene(box=(8, 8, 8), walls="none", steps=20, seed=1, sample_every=None, bodies=None, steric=None, **fluid):
    """A validated scene from a few keyword arguments (fluid keys as in the scene file)."""
    d = {
        "box": list(box),
        "walls": walls,
        "fluid": {"density": 10, "collision": "srd+a", "angle": 130, "dt": 0.02, "kT": 1.0,
                  "thermostat": "none", "force": [0.0, 0.0, 0.0], **fluid},
        "run": {"steps": steps, "seed": seed, "sample_every": sample_every or steps},
    }
    if bodies:
        d["bodies"] = bodies
    if steric:
        d["steric"] = steric
    return scene_from_dict(d)


@pytest.fixture
def scene_factory():
    return make_scene
