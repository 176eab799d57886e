"""Where the time of one MPC step goes: CPU time per operation, in ns per particle-step.

    python benchmarks/profile_step.py [--box 64 64 64] [--walls] [--steps 10] [--threads 1]
    python benchmarks/profile_step.py --scene config/scenes/pair_slit.yaml --steps 200

Times each operation of `Simulation.phases` (the same calls, in the same order, that a run
makes), so every component the scene assembled is listed with its cost. CPU time
(time.process_time) rather than wall time, so that a single-threaded profile stays meaningful
on a shared machine; with more threads it sums over threads; --wall reports wall time.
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
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--wall", action="store_true", help="wall time instead of CPU time")
    args = p.parse_args()
    numba.set_num_threads(args.threads)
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
    clock = time.perf_counter if args.wall else time.process_time
    cpu = np.zeros((args.steps, len(phases)))
    for s in range(args.steps):
        for k, (_, phase) in enumerate(phases):
            t0 = clock()
            phase(False)
            cpu[s, k] = clock() - t0
    per_particle = cpu * 1e9 / sim.n_particles
    print(f"{what}: {sim.n_particles} particles, {args.threads} thread(s); "
          f"{'wall' if args.wall else 'CPU'} ns per particle-step, mean over {args.steps} steps (median in brackets)")
    for k, (name, _) in enumerate(phases):
        print(f"  {name:40s} {per_particle[:, k].mean():8.2f}  ({np.median(per_particle[:, k]):.2f})")
    if sim.bodies is not None:
        listed = sim._body_cells_now.n
        body = cpu[:, 0].mean() * 1e9 / max(listed, 1)
        print(f"  body cells listed per step: {listed} ({100.0 * listed / sim.geometry.ncells:.1f} % of the cells), "
              f"{body:.0f} ns per listed cell (kernel and the bodies' bookkeeping)")
    print(f"  {'total':40s} {per_particle.sum(axis=1).mean():8.2f}")


if __name__ == "__main__":
    main()
