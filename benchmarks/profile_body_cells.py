"""Where a body cell's collision time goes: the kernel with parts of it switched off.

    python benchmarks/profile_body_cells.py SCENE [--repeats 30]

One thread, the same listed cells of the same state each time (restored before each call).
Variants of `engine.coupling.collide_body_cells`, made from its source text with one part
switched off (the script stops if that text has changed):

    full                        the kernel as the engine runs it
    no body-ghost candidates    no candidate drawn, nor their counts (cell sums, wall ghosts, rule, collided)
    no rule                     the sums and every ghost drawn, then stop (no rule, no collision)

and the bodies' Python-side calls of a step around the kernels, timed alone.

A benchmark, not a run: the variants give wrong physics by design.
"""

import argparse
import time
import timeit
import warnings

import numba
import numpy as np
from source_variant import variant_module  # benchmarks/source_variant.py (scripts run from their folder)


def _variant_module():
    """engine/coupling.py with a `mode` argument threaded into the body-cell kernel."""
    from engine import coupling

    edits = [
        ("def _collide_body_unit(lo, hi, p, cell_start, geom, fluid, what, pack, listed, scratch):",
         "def _collide_body_unit(lo, hi, p, cell_start, geom, fluid, what, pack, listed, scratch, mode):"),
        ("            if may_touch_body(e0, e1, e2, pack, b):  # else",
         "            if mode != 1 and may_touch_body(e0, e1, e2, pack, b):  # else"),
        ("    block_rules(sums, rules, scratch.redo, nc, ids, step, fluid)\n",
         "    if mode == 2:\n        return\n    block_rules(sums, rules, scratch.redo, nc, ids, step, fluid)\n"),
        ("def collide_body_cells(p, cell_start, geom, fluid, what, pack, listed):",
         "def collide_body_cells(p, cell_start, geom, fluid, what, pack, listed, mode):"),
        ("                           listed, body_cell_scratch())",
         "                           listed, body_cell_scratch(), mode)"),
    ]
    return variant_module(coupling, edits, "profile_body_cells")


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("scene")
    p.add_argument("--repeats", type=int, default=30)
    args = p.parse_args()
    numba.set_num_threads(1)
    warnings.simplefilter("ignore")
    from engine import coupling, fluid_pass
    from engine.scene import load_scene
    from engine.simulation import Simulation

    variant = _variant_module()
    sim = Simulation(load_scene(args.scene))
    for _ in range(5):
        sim.do_step()
    now = sim._body_cells_now
    sim.bodies.fill_pack(sim._pack)
    state = sim.state.copy()
    modes = {0: "full", 1: "no body-ghost candidates", 2: "no rule"}
    times = {m: [] for m in modes}
    for _ in range(args.repeats):
        for m in modes:
            sim.state[:] = state
            t0 = time.perf_counter()
            what = fluid_pass.PassStep(sim.step, sim._shift, sim._shift, sim._wall_exp(), True, False, False)
            variant.collide_body_cells(sim.state, sim.cell_start, sim.geometry, sim.params, what, sim._pack,
                                       now.listed(), m)
            times[m].append(time.perf_counter() - t0)
    counts = np.diff(sim.cell_start)[now.cells[:now.n]]
    print(f"{args.scene}: {now.n} listed body cells, {counts.sum()} fluid particles in them; "
          f"1 thread, median of {args.repeats}, ns per listed cell")
    for m, name in modes.items():
        print(f"  {name:28s} {np.median(times[m]) * 1e9 / now.n:8.1f}")
    # the Python-side calls of a step around the kernels, microseconds each
    b = sim.bodies
    calls = {"fill_pack": lambda: b.fill_pack(sim._pack), "sum_rows": lambda: coupling.sum_rows(now.transfer, now.n),
             "receive": lambda: b.receive(np.zeros((b.n, 6))), "wrap": b.wrap, "end_step": b.end_step,
             "advance_free (bodies: free flight + steric)": lambda: b.advance_free(0.0),
             "list the next grid's body cells": lambda: sim._list_body_cells(sim._body_cells_next, sim.step + 1)}
    print("the bodies' calls per step, microseconds each (median of 7 x 200):")
    for name, call in calls.items():
        print(f"  {name:44s} {np.median(timeit.repeat(call, number=200, repeat=7)) / 200 * 1e6:8.2f}")


if __name__ == "__main__":
    main()
