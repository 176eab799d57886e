"""``python -m engine bench``: cost per particle-step against the memory-bandwidth floor.

Prints, for each case, the wall time per step (median over blocks of SORT_EVERY steps) in ns per
particle-step, the bytes of engine arrays per particle, and the ratio to the floor set by
memory bandwidth: a step must at least read and write every position and velocity once
(4 x 3 x 8 = 96 bytes per particle in float64), measured against a STREAM-like triad.
"""

import time

import numba
import numpy as np
from numba import njit, prange

from .scene import scene_from_dict
from .simulation import SORT_EVERY, Simulation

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


def _scene(box, walls, collision="srd+a", thermostat="mbs", density=10, bodies=None):
    d = {
        "box": list(box), "walls": "slit" if walls else "none",
        "fluid": {"density": density, "collision": collision, "angle": 130, "dt": 0.02,
                  "thermostat": thermostat},
        "run": {"steps": 1000, "seed": 1, "sample_every": 1000},
    }
    if bodies:
        d["bodies"] = bodies
    return scene_from_dict(d)


def pair_bodies(lx, ly, lz, bz=6.0, bx=3.0, theta0=3 * np.pi / 8, dcm=18.0, beta=4.0):
    """The two squirmers of the paper's Sec. VI (Eqs. 59-60)."""
    alpha0 = 0.5 * (np.pi - theta0)
    return [{"bz": bz, "bx": bx, "B1": 0.05, "beta": beta,
             "position": [lx / 2 + sign * dcm / 2, ly / 2, lz / 2],
             "orientation": [-sign * np.cos(alpha0), 0.0, np.sin(alpha0)]} for sign in (-1, 1)]


def array_bytes(sim):
    """Bytes held by the simulation's arrays (and its bodies')."""
    arrays = list(vars(sim).values())
    if sim.bodies is not None:
        arrays += list(vars(sim.bodies).values())
    return sum(v.nbytes for v in arrays if isinstance(v, np.ndarray))


def time_case(scene, steps, warmup=3):
    """Wall time per step in ns per particle-step: the median over blocks of SORT_EVERY steps
    of each block's mean, so that the periodic reorder by cell is paid in every block."""
    sim = Simulation(scene)
    for _ in range(warmup):
        sim.do_step()
    nblocks = max(1, round(steps / SORT_EVERY))
    per_step = []
    for _ in range(nblocks):
        t0 = time.perf_counter()
        for _ in range(SORT_EVERY):
            sim.do_step()
        per_step.append((time.perf_counter() - t0) / SORT_EVERY)
    ns = 1e9 * float(np.median(per_step)) / sim.n_particles
    return ns, sim.n_particles, array_bytes(sim) / sim.n_particles


def bench_cases(quick=False):
    cube = (16, 16, 16) if quick else (64, 64, 64)
    slit = (36, 7, 36) if quick else (90, 7, 90)
    cases = [
        ("periodic 64^3, SRD+a, MBS", _scene(cube, False)),
        ("paper slit 90x7x90, SRD+a, MBS, walls", _scene(slit, True)),
        ("paper slit + two squirmers (Sec. VI)", _scene(slit, True, bodies=pair_bodies(*slit))),
        # the component ladder: what each piece of the step costs
        ("  components: SRD", _scene(cube, False, collision="srd", thermostat="none")),
        ("  components: SRD + MBS", _scene(cube, False, collision="srd", thermostat="mbs")),
        ("  components: SRD+a", _scene(cube, False, collision="srd+a", thermostat="none")),
    ]
    sizes = [(16, 16, 16), (24, 24, 24)] if quick else [(22, 22, 22), (47, 47, 47), (100, 100, 100)]
    cases += [(f"scaling {s[0]}^3, SRD+a, MBS", _scene(s, False)) for s in sizes]
    return cases


def run_benchmarks(quick=False, steps=None):
    threads = numba.get_num_threads()
    print(f"threads: {threads}")
    bw = memory_bandwidth(n=2_000_000 if quick else 20_000_000)
    floor_ns = FLOOR_BYTES_PER_PARTICLE / bw
    print(f"memory bandwidth (triad): {bw:.1f} GB/s -> floor {floor_ns:.2f} ns per particle-step "
          f"({FLOOR_BYTES_PER_PARTICLE:.0f} bytes)")
    steps = steps or (SORT_EVERY if quick else 3 * SORT_EVERY)
    print(f"{'case':42s} {'particles':>10s} {'ns/particle-step':>17s} {'x floor':>8s} {'bytes/particle':>15s}")
    results = []
    for name, scene in bench_cases(quick):
        ns, n, bpp = time_case(scene, steps)
        results.append((name, n, ns, bpp))
        print(f"{name:42s} {n:10d} {ns:17.2f} {ns / floor_ns:8.2f} {bpp:15.1f}", flush=True)
    by_name = {r[0]: r[2] for r in results}
    ratio = by_name["paper slit + two squirmers (Sec. VI)"] / by_name["paper slit 90x7x90, SRD+a, MBS, walls"]
    print(f"two squirmers cost {ratio:.2f} x the pure-fluid slit per particle-step")
    return {"bandwidth_GBps": bw, "floor_ns": floor_ns, "cases": results, "pair_over_slit": ratio}
