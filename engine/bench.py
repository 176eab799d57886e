"""``python -m engine bench``: cost per particle-step, beside the memory-bandwidth floor and,
with ``--against REV``, beside another revision of the engine measured in the same run.

Each case is a scene. Every engine runs in its own process (`_DRIVER`, which needs only
`engine.scene.scene_from_dict` and `engine.simulation.Simulation`, so that older revisions
run unchanged); the processes alternate, repeat by repeat, so that both engines see the same
state of a shared machine. A process builds every case, runs warm-up steps for WARMUP_S (the
compilation is not timed; a small box's first steps are slower) and times at least `steps`
steps and MIN_TIMED_S per case, as wall time per particle-step.
The figure reported is the median over the repeats. The floor is what a step must at least
move: every position and velocity read and written once, 96 bytes per particle in float64,
at the STREAM-like triad bandwidth measured in the same run.
"""

import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np
from numba import njit, prange

FLOOR_BYTES_PER_PARTICLE = 96.0
WARMUP_S = 0.5  # untimed steps per case first, at least 3
MIN_TIMED_S = 1.0  # timed steps per case and repeat: at least `steps`, and at least this long
REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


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


def _scene(box, walls, collision="srd+a", thermostat="mbs", density=10, bodies=None, steric=None):
    d = {
        "box": list(box), "walls": "slit" if walls else "none",
        "fluid": {"density": density, "collision": collision, "angle": 130, "dt": 0.02,
                  "thermostat": thermostat},
        "run": {"steps": 1000, "seed": 1, "sample_every": 1000},
    }
    if bodies:
        d["bodies"] = bodies
    if steric:
        d["steric"] = steric
    return d


def pair_bodies(lx, ly, lz, bz=6.0, bx=3.0, theta0=3 * np.pi / 8, dcm=18.0, beta=4.0):
    """The two squirmers of the paper's Sec. VI (Eqs. 59-60)."""
    alpha0 = 0.5 * (np.pi - theta0)
    return [{"bz": bz, "bx": bx, "B1": 0.05, "beta": beta,
             "position": [lx / 2 + sign * dcm / 2, ly / 2, lz / 2],
             "orientation": [float(-sign * np.cos(alpha0)), 0.0, float(np.sin(alpha0))]} for sign in (-1, 1)]


def bench_cases(quick=False):
    """(name, scene dict) of every case; `quick`: small boxes, for a smoke test."""
    cube = (16, 16, 16) if quick else (64, 64, 64)
    slit = (36, 7, 36) if quick else (90, 7, 90)
    sweep = (24, 5, 24)  # the default sweep's slit (config/config.yaml): Lx = Lz = 6 bz, Ly = 5
    cases = [
        ("periodic 64^3, SRD+a, MBS", _scene(cube, False)),
        ("paper slit 90x7x90, walls", _scene(slit, True)),
        ("paper pair slit (two bz=6 bx=3)", _scene(slit, True, bodies=pair_bodies(*slit),
                                                   steric={"walls": True})),
        ("sweep slit 24x5x24 (two bz=4 bx=2)", _scene(sweep, True, bodies=pair_bodies(*sweep, bz=4.0, bx=2.0,
                                                                                    dcm=12.0),
                                                      steric={"walls": True})),
        # the component ladder: what each piece of the step costs
        ("components: SRD", _scene(cube, False, collision="srd", thermostat="none")),
        ("components: SRD + MBS", _scene(cube, False, collision="srd", thermostat="mbs")),
        ("components: SRD+a", _scene(cube, False, collision="srd+a", thermostat="none")),
    ]
    sizes = [(16, 16, 16), (24, 24, 24)] if quick else [(22, 22, 22), (47, 47, 47), (100, 100, 100)]
    cases += [(f"scaling {s[0]}^3 ({10 * s[0] ** 3:.1e} particles)", _scene(s, False)) for s in sizes]
    return cases


# Runs in a child process with cwd = the engine's repository; reads {"cases", "steps",
# "threads"} as JSON on stdin, prints one JSON line per case.
_DRIVER = r"""
import json, sys, time, warnings
import numpy as np
req = json.loads(sys.stdin.read())
import numba
numba.set_num_threads(min(req["threads"], numba.config.NUMBA_NUM_THREADS))
from engine.scene import scene_from_dict
from engine.simulation import Simulation
if req.get("device", "cpu") == "gpu":
    from engine.gpu import GpuSimulation as Simulation, copy_bandwidth
    print(json.dumps({"device_bandwidth_GBps": copy_bandwidth()}), flush=True)
def array_bytes(sim):
    if hasattr(sim, "memory_bytes"):
        return sim.memory_bytes()
    arrays = list(vars(sim).values()) + (list(vars(sim.bodies).values()) if sim.bodies is not None else [])
    return sum(v.nbytes for v in arrays if isinstance(v, np.ndarray))
for name, d in req["cases"]:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sim = Simulation(scene_from_dict(d))
    # warm up for at least 3 steps and WARMUP_S (a small box's first steps run slower)
    t0 = time.perf_counter()
    warm = 0
    while warm < 3 or time.perf_counter() - t0 < req["warmup_s"]:
        sim.do_step()
        warm += 1
    t0 = time.perf_counter()
    steps = 0
    while steps < req["steps"] or time.perf_counter() - t0 < req["min_s"]:
        sim.do_step()
        steps += 1
    if hasattr(sim, "synchronize"):  # a GPU's kernels run asynchronously
        sim.synchronize()
    wall = time.perf_counter() - t0
    print(json.dumps({"name": name, "particles": sim.n_particles,
                      "ns": 1e9 * wall / (steps * sim.n_particles),
                      "bytes_per_particle": array_bytes(sim) / sim.n_particles}), flush=True)
"""


def _run_driver(repo, cases, steps, threads, device="cpu"):
    env = dict(os.environ)
    env["PYTHONPATH"] = repo
    req = json.dumps({"cases": cases, "steps": steps, "threads": threads, "warmup_s": WARMUP_S,
                      "min_s": MIN_TIMED_S, "device": device})
    r = subprocess.run([sys.executable, "-c", _DRIVER], input=req, capture_output=True, text=True,
                       cwd=repo, env=env)
    if r.returncode != 0:
        raise RuntimeError(f"bench driver in {repo} failed:\n{r.stderr[-3000:]}")
    return [json.loads(line) for line in r.stdout.splitlines() if line.startswith("{")]


def gpu_cases(quick=False):
    """The cases of the GPU engine: the CPU's periodic 64^3, paper slit and pair slit, and a
    128^3 box (the CPU's list has none that fills a GPU)."""
    cube = (16, 16, 16) if quick else (64, 64, 64)
    big = (24, 24, 24) if quick else (128, 128, 128)
    slit = (36, 7, 36) if quick else (90, 7, 90)
    return [("periodic 64^3, SRD+a, MBS", _scene(cube, False)),
            ("periodic 128^3, SRD+a, MBS", _scene(big, False)),
            ("paper slit 90x7x90, walls", _scene(slit, True)),
            ("paper pair slit (two bz=6 bx=3)", _scene(slit, True, bodies=pair_bodies(*slit), steric={"walls": True})),
            ("components: SRD", _scene(cube, False, collision="srd", thermostat="none"))]


def _worktree(rev):
    """A checkout of revision `rev` of this repository in a temporary folder."""
    path = tempfile.mkdtemp(prefix="engine-bench-")
    subprocess.run(["git", "-C", REPO, "worktree", "add", "--detach", "-f", path, rev], check=True,
                   capture_output=True, text=True)
    return path


def run_benchmarks(quick=False, steps=None, threads=2, repeats=3, against=None, only=None, device="cpu"):
    """Print the table; returns {"bandwidth_GBps", "floor_ns", "engines": {label: {case: [ns]}}}.

    device "gpu": the GPU engine's cases (`gpu_cases`), beside the card's device-to-device copy
    bandwidth measured in the same process (`engine.gpu.copy_bandwidth`)."""
    listed = gpu_cases(quick) if device == "gpu" else bench_cases(quick)
    cases = [c for c in listed if only is None or any(o in c[0] for o in only)]
    steps = steps or (10 if quick else 20)
    if device == "gpu":
        bw = next(r for r in _run_driver(REPO, [], 0, threads, device) if "device_bandwidth_GBps" in r)
        bw = bw["device_bandwidth_GBps"]
        print(f"device: gpu; copy bandwidth {bw:.0f} GB/s")
    else:
        bw = memory_bandwidth(n=2_000_000 if quick else 20_000_000)
    floor_ns = FLOOR_BYTES_PER_PARTICLE / bw
    engines = {"this engine": REPO}
    worktree = None
    if against:
        worktree = _worktree(against)
        engines[against] = worktree
    print(f"threads: {threads}; {repeats} repeats, alternating engines; {steps} timed steps per case")
    print(f"memory bandwidth ({'device copy' if device == 'gpu' else 'triad'}): {bw:.1f} GB/s -> floor "
          f"{floor_ns:.3f} ns per particle-step ({FLOOR_BYTES_PER_PARTICLE:.0f} bytes)", flush=True)
    times = {label: {} for label in engines}
    info = {}
    try:
        for r in range(repeats):
            for label, repo in engines.items():
                for row in _run_driver(repo, cases, steps, threads, device):
                    if "name" not in row:
                        continue
                    times[label].setdefault(row["name"], []).append(row["ns"])
                    info[(label, row["name"])] = row
            print(f"  repeat {r + 1}/{repeats} done", flush=True)
    finally:
        if worktree:
            subprocess.run(["git", "-C", REPO, "worktree", "remove", "--force", worktree], capture_output=True)
    labels = list(engines)
    head = f"{'case':38s} {'particles':>10s}" + "".join(f" {lab[:16]:>16s}" for lab in labels)
    head += f" {'x floor':>8s} {'B/particle':>10s}" + (f" {'ratio':>6s}" if against else "")
    print(head)
    medians = {lab: {k: float(np.median(v)) for k, v in times[lab].items()} for lab in labels}
    for name, _ in cases:
        first = medians[labels[0]][name]
        row = info[(labels[0], name)]
        line = f"{name:38s} {row['particles']:10d}" + "".join(f" {medians[lab][name]:16.2f}" for lab in labels)
        line += f" {first / floor_ns:8.2f} {row['bytes_per_particle']:10.1f}"
        if against:
            line += f" {medians[labels[1]][name] / first:6.2f}"
        print(line)
    m = medians[labels[0]]
    periodic = m.get("periodic 64^3, SRD+a, MBS")
    if periodic:
        for name in ("paper slit 90x7x90, walls", "sweep slit 24x5x24 (two bz=4 bx=2)"):
            if name in m:
                print(f"{name} / periodic: {m[name] / periodic:.2f}")
    if "paper pair slit (two bz=6 bx=3)" in m and "paper slit 90x7x90, walls" in m:
        print(f"pair slit / slit: {m['paper pair slit (two bz=6 bx=3)'] / m['paper slit 90x7x90, walls']:.2f}")
    return {"bandwidth_GBps": bw, "floor_ns": floor_ns, "engines": times}
