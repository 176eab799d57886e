"""``python -m engine bench``: cost per particle-step against the memory-bandwidth floor.

Prints, for each case, the median wall time per step over the timed steps in ns per
particle-step, the bytes of engine arrays per particle, and the ratio to the floor set by
memory bandwidth: a step must at least read and write every position and velocity once
(4 x 3 x 8 = 96 bytes per particle in float64), measured against a STREAM-like triad.
"""

import time

import numba
import numpy as np
from numba import njit, prange

from .scene import scene_from_dict
from .simulation import Simulation

FLOOR_BYTES_PER_PARTICLE = 96.0


@njit(parallel=True, cache=True)
def _triad(a, b, c, s):
    for i in prange(a.shape[0]):
        a[i] = b[i] + s * c[i]


def memory_bandwidth(n=20_000_000, repeats=7):
    """Best-of STREAM triad bandwidth in GB/s (3 arrays of n doubles; counts 24 bytes per element)."""
    a = np.zeros(n)
    b = np.ones(n)
    c = np.full(n, 2.0)
    _triad(a, b, c, 3.0)
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        _triad(a, b, c, 3.0)
        times.append(time.perf_counter() - t0)
    return 24.0 * n / min(times) / 1e9


def _scene(box, walls, collision="srd+a", thermostat="mbs", density=10):
    return scene_from_dict({
        "box": list(box), "walls": "slit" if walls else "none",
        "fluid": {"density": density, "collision": collision, "angle": 130, "dt": 0.02,
                  "thermostat": thermostat},
        "run": {"steps": 1000, "seed": 1, "sample_every": 1000},
    })


def array_bytes(sim):
    """Bytes held by the simulation's arrays."""
    return sum(v.nbytes for v in vars(sim).values() if isinstance(v, np.ndarray))


def time_case(scene, steps, warmup=3):
    sim = Simulation(scene)
    for _ in range(warmup):
        sim.do_step()
    per_step = []
    for _ in range(steps):
        t0 = time.perf_counter()
        sim.do_step()
        per_step.append(time.perf_counter() - t0)
    ns = 1e9 * float(np.median(per_step)) / sim.n_particles
    return ns, sim.n_particles, array_bytes(sim) / sim.n_particles


def run_benchmarks(quick=False, steps=None):
    threads = numba.get_num_threads()
    print(f"threads: {threads}")
    bw = memory_bandwidth(n=2_000_000 if quick else 20_000_000)
    floor_ns = FLOOR_BYTES_PER_PARTICLE / bw
    print(f"memory bandwidth (triad): {bw:.1f} GB/s -> floor {floor_ns:.2f} ns per particle-step "
          f"({FLOOR_BYTES_PER_PARTICLE:.0f} bytes)")
    steps = steps or (5 if quick else 40)
    cases = [
        ("periodic 64^3, SRD+a, MBS", _scene((16, 16, 16) if quick else (64, 64, 64), False)),
        ("paper slit 90x7x90, SRD+a, MBS, walls", _scene((30, 7, 30) if quick else (90, 7, 90), True)),
        ("periodic 64^3, SRD, no thermostat", _scene((16, 16, 16) if quick else (64, 64, 64), False,
                                                     collision="srd", thermostat="none")),
    ]
    sizes = [(16, 16, 16), (24, 24, 24)] if quick else [(22, 22, 22), (47, 47, 47), (100, 100, 100)]
    cases += [(f"scaling {s[0]}^3", _scene(s, False)) for s in sizes]
    print(f"{'case':42s} {'particles':>10s} {'ns/particle-step':>17s} {'x floor':>8s} {'bytes/particle':>15s}")
    results = []
    for name, scene in cases:
        ns, n, bpp = time_case(scene, steps)
        results.append((name, n, ns, bpp))
        print(f"{name:42s} {n:10d} {ns:17.2f} {ns / floor_ns:8.2f} {bpp:15.1f}", flush=True)
    return {"bandwidth_GBps": bw, "floor_ns": floor_ns, "cases": results}
