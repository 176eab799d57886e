"""Where the time of one MPC step goes: CPU time per operation, in ns per particle-step.

    python benchmarks/profile_step.py [--box 64 64 64] [--walls] [--steps 10] [--threads 1]
    python benchmarks/profile_step.py --scene config/scenes/pair_slit.yaml --steps 200
    python benchmarks/profile_step.py --scene SCENE --steps 300 --threads 1 2

Times each operation of `Simulation.phases` (the same calls, in the same order, that a run
makes), so every component the scene assembled is listed with its cost. CPU time
(time.process_time) rather than wall time, so that a single-threaded profile stays meaningful
on a shared machine; with more threads it sums over threads; --wall reports wall time.
Several thread counts: wall time, `--steps` steps for each count (rounded down to a multiple
of 5) in five rounds that alternate the counts (so that a drift of a shared machine hits
each), and how much faster each phase runs on the last count than on the first.
"""

import argparse
import time
import warnings

import numba
import numpy as np


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--scene", help="a scene file (its bodies, walls and fluid); overrides the options below")
    p.add_argument("--box", type=int, nargs=3, default=[64, 64, 64])
    p.add_argument("--walls", action="store_true")
    p.add_argument("--collision", default="srd+a")
    p.add_argument("--thermostat", default="mbs")
    p.add_argument("--steps", type=int, default=20)
    p.add_argument("--threads", type=int, nargs="+", default=[1], help="one or more thread counts")
    p.add_argument("--wall", action="store_true", help="wall time instead of CPU time")
    args = p.parse_args()
    counts = list(dict.fromkeys(args.threads))  # each count once, in the order given
    if max(counts) > numba.config.NUMBA_NUM_THREADS:
        p.error(f"--threads {max(counts)}: numba has {numba.config.NUMBA_NUM_THREADS} threads here")
    numba.set_num_threads(counts[0])
    warnings.simplefilter("ignore")
    from engine.bench import _scene
    from engine.scene import load_scene
    from engine.scene import scene_from_dict
    from engine.simulation import Simulation

    if args.scene:
        scene = load_scene(args.scene)
        what = args.scene
    else:
        scene = scene_from_dict(_scene(args.box, args.walls, collision=args.collision,
                                       thermostat=args.thermostat))
        what = f"box {args.box}, walls {args.walls}, {args.collision}, thermostat {args.thermostat}"
    sim = Simulation(scene)
    for _ in range(3):  # compile (or load the cached kernels)
        sim.do_step()
    phases = sim.phases()
    wall = args.wall or len(counts) > 1
    clock = time.perf_counter if wall else time.process_time
    rounds = 5 if len(counts) > 1 else 1
    per_round = max(1, args.steps // rounds)
    times = {nt: [] for nt in counts}
    for _ in range(rounds):
        for nt in counts:
            numba.set_num_threads(nt)
            sim.do_step()  # untimed: the step after a change of count splits the work anew
            for _ in range(per_round):
                row = []
                for _, phase in phases:
                    t0 = clock()
                    phase(False)
                    row.append(clock() - t0)
                times[nt].append(row)
    per_particle = {nt: np.array(rows) * 1e9 / sim.n_particles for nt, rows in times.items()}
    for nt, ns in per_particle.items():
        print(f"{what}: {sim.n_particles} particles, {nt} thread(s); {'wall' if wall else 'CPU'} ns per "
              f"particle-step, mean over {len(ns)} steps (median in brackets)")
        for k, (name, _) in enumerate(phases):
            print(f"  {name:40s} {ns[:, k].mean():8.2f}  ({np.median(ns[:, k]):.2f})")
        if sim.bodies is not None:
            listed = sim._body_cells_now.n
            body = ns[:, 0].mean() * sim.n_particles / max(listed, 1)
            print(f"  body cells listed per step: {listed} ({100.0 * listed / sim.geometry.ncells:.1f} % of the "
                  f"cells), {body:.0f} ns per listed cell (kernel and the bodies' bookkeeping)")
        print(f"  {'total':40s} {ns.sum(axis=1).mean():8.2f}")
    if len(counts) > 1:
        first, last = per_particle[counts[0]], per_particle[counts[-1]]
        print(f"{counts[-1]} threads against {counts[0]}: how many times faster (medians)")
        for k, (name, _) in enumerate(phases):
            print(f"  {name:40s} {np.median(first[:, k]) / np.median(last[:, k]):8.2f}")
        print(f"  {'total':40s} {np.median(first.sum(axis=1)) / np.median(last.sum(axis=1)):8.2f}")


if __name__ == "__main__":
    main()
