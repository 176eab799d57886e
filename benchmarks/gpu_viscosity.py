"""The viscosity of the slit's Poiseuille flow measured on the GPU and on the CPU, side by side.

    python benchmarks/gpu_viscosity.py [--scene config/scenes/slit_poiseuille.yaml] [--steps N]
                                       [--devices cpu gpu] [--threads 16]

Runs the scene on each device (the same seed: the two runs start from the same state and part
only by rounding, so their viscosities agree within their errors, and closely) and prints
eta +- its block error (analysis.viscosity.poiseuille_viscosity), the temperature and the wall
time of each. Part of benchmarks/gpu_check.sh.
"""

import argparse
import dataclasses
import time
import warnings

import numba
import numpy as np


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--scene", default="config/scenes/slit_poiseuille.yaml")
    p.add_argument("--steps", type=int, default=None, help="run.steps (default: the scene's)")
    p.add_argument("--devices", nargs="+", default=["cpu", "gpu"], choices=("cpu", "gpu"))
    p.add_argument("--threads", type=int, default=numba.config.NUMBA_NUM_THREADS)
    args = p.parse_args()
    numba.set_num_threads(min(args.threads, numba.config.NUMBA_NUM_THREADS))
    from analysis.viscosity import poiseuille_viscosity
    from engine.runner import Runner
    from engine.scene import load_scene

    scene = load_scene(args.scene)
    if args.steps is not None:
        scene = dataclasses.replace(scene, run=dataclasses.replace(scene.run, steps=args.steps))
    print(f"{args.scene}: box {list(scene.box)}, {scene.run.steps} steps, sampled every {scene.run.sample_every}")
    for device in args.devices:
        runner = Runner(scene, threads=args.threads, device=device)
        t0 = time.perf_counter()
        runner.run(progress=False)
        wall = time.perf_counter() - t0
        samples = runner.sample_arrays()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            eta = poiseuille_viscosity(samples, scene=scene)
        kT = float(np.nanmean(samples["temperature"]))
        ns = 1e9 * wall / (scene.run.steps * runner.sim.n_particles)
        print(f"  {device}: eta = {eta.viscosity:.3f} +- {eta.viscosity_error:.3f}, kT = {kT:.4f}, "
              f"wall slip {eta.wall_slip:.3f}; {wall:.1f} s ({ns:.2f} ns per particle-step, compile included)",
              flush=True)


if __name__ == "__main__":
    main()
