"""Compile (or load from numba's cache) every kernel a scene can ask for: ``python -m engine compile``.

After an engine change the first run of each component pays numba's compilation (tens of
seconds); this runs two tiny scenes, which together use every component (SRD and SRD+a, the
thermostat, slit walls and their ghosts, a constant force and Kolmogorov forcing, squirmers
with steric forces, sampling), for a few steps, so that later runs start at once.
"""

import time
import warnings

from .runner import Runner
from .scene import scene_from_dict

_SQUIRMER = {"bz": 2.0, "bx": 1.0, "B1": 0.05, "beta": 1.0}

SCENES = {
    "periodic, SRD+a, MBS, Kolmogorov forcing, a squirmer": {
        "box": [12, 12, 12], "walls": "none",
        "fluid": {"collision": "srd+a", "thermostat": "mbs",
                  "kolmogorov": {"amplitude": 0.001}},
        "run": {"steps": 3, "seed": 1, "sample_every": 1},
        "bodies": [{**_SQUIRMER, "position": [6.0, 6.0, 6.0], "orientation": [0.0, 0.0, 1.0]}],
    },
    "slit, SRD, constant force, two squirmers with steric forces": {
        "box": [16, 7, 16], "walls": "slit",
        "fluid": {"collision": "srd", "thermostat": "none", "force": [0.001, 0.0, 0.0]},
        "run": {"steps": 3, "seed": 1, "sample_every": 1},
        "bodies": [{**_SQUIRMER, "position": [4.0, 3.5, 8.0], "orientation": [1.0, 0.0, 0.0]},
                   {**_SQUIRMER, "position": [12.0, 3.5, 8.0], "orientation": [-1.0, 0.0, 0.0]}],
        "steric": {"walls": True},
    },
}


def warm_up(threads, report=print):
    """Run every warm-up scene; returns the seconds each took (compilation, mostly)."""
    seconds = {}
    for name, data in SCENES.items():
        started = time.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # tiny boxes are outside the recommended regimes
            runner = Runner(scene_from_dict(data), threads=threads)
        runner.run(progress=False)
        runner.sample_arrays()
        seconds[name] = time.perf_counter() - started
        report(f"  {name}: {seconds[name]:.1f} s")
    return seconds
