"""Which numba threading layer and OpenMP wait policy a run should use: measured, idle and
beside a competing process.

    python benchmarks/threading_layers.py [--box 48] [--repeats 2]

For each configuration (omp busy-waiting, omp with OMP_WAIT_POLICY=PASSIVE, workqueue) a
fresh process times 2-thread steps of a periodic SRD+a + MBS box (median of 5 blocks of 5
steps), first on the otherwise idle machine, then with a busy-looping process holding one
core. Configurations alternate, `repeats` times; the table gives the median per cell. On a
machine with two cores, the fair figure beside a competitor is the one-thread speed.
"""

import argparse
import os
import statistics
import subprocess
import sys
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

CONFIGS = {
    "omp, busy wait": {"NUMBA_THREADING_LAYER": "omp", "OMP_WAIT_POLICY": "ACTIVE"},
    "omp, OMP_WAIT_POLICY=PASSIVE": {"NUMBA_THREADING_LAYER": "omp", "OMP_WAIT_POLICY": "PASSIVE"},
    "workqueue": {"NUMBA_THREADING_LAYER": "workqueue"},
}

DRIVER = r"""
import sys, time, warnings, numba, numpy as np
from engine.scene import scene_from_dict
from engine.simulation import Simulation
threads, box = int(sys.argv[1]), int(sys.argv[2])
numba.set_num_threads(threads)
with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    sim = Simulation(scene_from_dict({"box": [box] * 3, "fluid": {"thermostat": "mbs"},
                                      "run": {"steps": 1, "sample_every": 1}}))
for _ in range(3):
    sim.do_step()
ts = []
for _ in range(5):
    t0 = time.perf_counter()
    for _ in range(5):
        sim.do_step()
    ts.append((time.perf_counter() - t0) / (5 * sim.n_particles) * 1e9)
print(numba.threading_layer(), float(np.median(ts)))
"""


def measure(env_changes, threads, box):
    env = dict(os.environ)
    env.pop("OMP_WAIT_POLICY", None)
    env.update(env_changes)
    env["PYTHONPATH"] = REPO
    r = subprocess.run([sys.executable, "-c", DRIVER, str(threads), str(box)], capture_output=True, text=True,
                       env=env, cwd=REPO, check=True)
    layer, ns = r.stdout.split()[-2:]
    return layer, float(ns)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--box", type=int, default=48)
    p.add_argument("--repeats", type=int, default=2)
    args = p.parse_args()
    results = {}
    for loaded in (False, True):
        competitor = None
        if loaded:
            competitor = subprocess.Popen([sys.executable, "-c", "while True: pass"])
            time.sleep(1.0)
        try:
            for _ in range(args.repeats):
                _, one = measure(CONFIGS["omp, busy wait"], 1, args.box)
                results.setdefault((loaded, "1 thread (reference)"), []).append(one)
                for name, env in CONFIGS.items():
                    layer, ns = measure(env, 2, args.box)
                    results.setdefault((loaded, name), []).append(ns)
                    results[("layer", name)] = layer
        finally:
            if competitor is not None:
                competitor.kill()
    print(f"periodic {args.box}^3 SRD+a + MBS, ns per particle-step (wall), median of {args.repeats}")
    print(f"{'configuration':32s} {'layer':>10s} {'idle':>8s} {'1 core busy':>12s}")
    for name in ["1 thread (reference)", *CONFIGS]:
        layer = results.get(("layer", name), "")
        idle = statistics.median(results[(False, name)])
        busy = statistics.median(results[(True, name)])
        print(f"{name:32s} {layer:>10s} {idle:8.1f} {busy:12.1f}")


if __name__ == "__main__":
    main()
