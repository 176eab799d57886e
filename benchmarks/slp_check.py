"""The whole engine compiled with LLVM's SLP vectoriser on and off: its speed and its bytes.

    python benchmarks/slp_check.py [--cases periodic "paper slit"] [--steps 10] [--min-seconds 3]
                                   [--threads 1] [--repeats 3]

numba compiles with SLP vectorisation off by default since 0.57 (numba PR #8852:
miscompilations); `NUMBA_SLP_VECTORIZE=1` turns it on. Each repeat runs the named cases of
`python -m engine bench` (by the start of their names) in two child processes, SLP off then on,
each with a numba cache of its own (kept in the temporary folder's slp_check_cache, so only
a first call compiles). Prints wall ns per particle-step of at least `steps` steps and
`min-seconds` after 3 warm-up steps, and whether the sha256 of the particles' state after
3 + `steps` steps is the same with SLP as without. Measured on 2026-12-24: see the
performance record.
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile

import numpy as np

_DRIVER = r"""
import hashlib, json, sys, time, warnings
import numba
req = json.loads(sys.stdin.read())
numba.set_num_threads(req["threads"])
warnings.simplefilter("ignore")
from engine.bench import bench_cases
from engine.scene import scene_from_dict
from engine.simulation import Simulation
for name, d in bench_cases():
    if not any(name.startswith(c) for c in req["cases"]):
        continue
    sim = Simulation(scene_from_dict(d))
    for _ in range(3):
        sim.do_step()
    steps, wall, sha = 0, 0.0, None
    while steps < req["steps"] or wall < req["min_s"]:
        t0 = time.perf_counter()
        sim.do_step()
        wall += time.perf_counter() - t0
        steps += 1
        if steps == req["steps"]:  # the bytes after a fixed number of steps, outside the timing
            sha = hashlib.sha256(sim.state.tobytes()).hexdigest()
    ns = 1e9 * wall / (steps * sim.n_particles)
    print(json.dumps({"name": name, "ns": ns, "sha256": sha}))
"""


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cases", nargs="+", default=["periodic", "paper slit"])
    ap.add_argument("--steps", type=int, default=10)
    ap.add_argument("--min-seconds", type=float, default=3.0, help="timed steps: at least --steps and this long")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    if args.steps < 1:
        ap.error(f"--steps {args.steps}: the bytes are compared after --steps steps, so at least 1")
    repo = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    req = json.dumps({"cases": args.cases, "steps": args.steps, "min_s": args.min_seconds, "threads": args.threads})
    results = {}  # (slp, case) -> [ns], sha256s
    cache = os.path.join(tempfile.gettempdir(), "slp_check_cache")
    for _ in range(args.repeats):
        for slp in (0, 1):
            env = dict(os.environ, PYTHONPATH=repo, NUMBA_SLP_VECTORIZE=str(slp),
                       NUMBA_CACHE_DIR=os.path.join(cache, f"slp{slp}"))
            r = subprocess.run([sys.executable, "-c", _DRIVER], input=req, capture_output=True, text=True,
                               cwd=repo, env=env, check=True)
            for line in r.stdout.splitlines():
                row = json.loads(line)
                ns, shas = results.setdefault((slp, row["name"]), ([], set()))
                ns.append(row["ns"])
                shas.add(row["sha256"])
    print(f"{args.threads} thread(s), {args.steps} steps, wall ns per particle-step, median of {args.repeats} "
          f"(alternating SLP off, on)")
    for name in dict.fromkeys(n for _, n in results):
        (off, sha_off), (on, sha_on) = results[(0, name)], results[(1, name)]
        same = "same bytes" if sha_off == sha_on and len(sha_off) == 1 else "bytes DIFFER"
        print(f"  {name:38s} off {np.median(off):7.2f}   on {np.median(on):7.2f}   ({np.median(on) / np.median(off):.2f}x)"
              f"   {same}")


if __name__ == "__main__":
    main()
