"""Does a run's step cost change as the run goes on, or with the bodies' swim speed?

    python benchmarks/late_steps.py SCENE --advance 14000 [--B1 0.05] [--steps 300] [--repeats 7]

Two simulations of the same scene file, one thread: one at its start, one advanced `--advance`
steps (for a pair scene: the bodies in contact, near the walls); with `--B1`, a third at its
start with every body's B1 set to that value. Their steps are timed in turns (`--steps` steps
each, `--repeats` rounds), so that the drift of a shared machine hits each alike. Prints CPU ns
per particle-step, the median of the rounds, and each one's ratio to the start's, round by
round. A benchmark, not a run: nothing is written.
"""

import argparse
import time
import warnings

import numba
import numpy as np


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("scene")
    p.add_argument("--advance", type=int, required=True, help="steps the late simulation runs first")
    p.add_argument("--B1", type=float, help="also time the scene at its start with every body's B1 = this")
    p.add_argument("--steps", type=int, default=300)
    p.add_argument("--repeats", type=int, default=7)
    args = p.parse_args()
    numba.set_num_threads(1)
    warnings.simplefilter("ignore")
    from engine.scene import load_scene, scene_from_dict
    from engine.simulation import Simulation

    scene = load_scene(args.scene)
    if args.B1 is not None and not scene.has_bodies:
        p.error(f"--B1 {args.B1}: the scene {args.scene} has no bodies")

    def simulation(B1=None):
        if B1 is None:
            return Simulation(scene)
        d = scene.to_dict()  # fresh data each call; scene_from_dict checks the new B1
        for body in d["bodies"]:
            body["B1"] = B1
        return Simulation(scene_from_dict(d))

    sims = {"start": simulation()}
    if args.B1 is not None:
        sims[f"start, B1 = {args.B1:g}"] = simulation(args.B1)
    late = simulation()
    for _ in range(args.advance):
        late.do_step()
    sims[f"after {args.advance} steps"] = late

    def cpu_ns(sim):
        t0 = time.process_time()
        for _ in range(args.steps):
            sim.do_step()
        return 1e9 * (time.process_time() - t0) / (args.steps * sim.n_particles)

    for sim in sims.values():  # compile, and leave the first steps out
        for _ in range(5):
            sim.do_step()
    ns = {name: [] for name in sims}
    for _ in range(args.repeats):
        for name, sim in sims.items():
            ns[name].append(cpu_ns(sim))
    start = np.array(ns["start"])
    n = sims["start"].n_particles
    print(f"{args.scene}: {n} particles, 1 thread, CPU ns per particle-step, {args.steps} steps x "
          f"{args.repeats} rounds in turns")
    for name, row in ns.items():
        ratio = np.array(row) / start
        print(f"  {name:24s} median {np.median(row):7.2f}   rounds {np.round(row, 1).tolist()}   "
              f"/ start: median {np.median(ratio):.3f} (rounds {np.round(ratio, 2).tolist()})")


if __name__ == "__main__":
    main()
