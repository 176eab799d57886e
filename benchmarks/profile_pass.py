"""Where the fluid pass's time goes: its pieces timed one after another on the same state.

    python benchmarks/profile_pass.py [--box 64 64 64] [--walls] [--collision srd+a]
                                      [--thermostat mbs] [--repeats 5]

One thread, wall time per particle (median of `repeats`, the state restored before each):
the pass is rebuilt from its own block functions (`engine.fluid_pass`), adding one piece at a
time, so each row's increment is that piece's cost:

    sums            block_sums of every block (cell sums, velocity profile)
    + wall ghosts   block_wall_ghosts (slit only)
    + rules         block_rules (axes, SRD / SRD+a, thermostat, exact redo of undecided cells)
    + collide       block_collide_fly without the flight (v' = Eq. 35, written back)
    + fly and bin   the same with the flight, the wrap, the next cell and the histogram
    sort            cells.sort_by_cell (prefix + moving every row), after a full pass
"""

import argparse
import time
import warnings

import numba
import numpy as np
from numba import njit

from engine import cells, fluid_pass
from engine.cell_sums import NSUMS
from engine.collision import NRULE, block_rules
from engine.scene import scene_from_dict
from engine.simulation import Simulation
from engine.walls import ghost_scratch

SUMS, GHOSTS, RULES, COLLIDE, FLY = 1, 2, 3, 4, 5


@njit
def _pass(p, cell_start, binning, geom, fluid, what, bodies, out, upto):
    B = fluid_pass.CELLS_PER_BLOCK
    sums = np.zeros(NSUMS * B)
    rules = np.zeros(NRULE * B)
    redo = np.zeros(B, dtype=np.uint32)
    ghosts = ghost_scratch(B)
    flight = fluid_pass.Flight(binning.counts[0], binning.cell)
    shift = what.shift
    fly = fluid_pass.PassStep(what.step, what.shift, what.next_shift, what.wall_exp, True, upto >= FLY, False)
    for ch in range(out.profile.shape[0]):
        lo, hi = fluid_pass.chunk_cells(ch, geom.ncells)
        for c_lo in range(lo, hi, B):
            nc = min(B, hi - c_lo)
            fluid_pass.block_sums(p, cell_start, bodies.done, c_lo, nc, geom, shift[0], shift[1], shift[2],
                                  fluid.angular, sums, out.profile[ch])
            if upto >= GHOSTS and geom.walls:
                fluid_pass.block_wall_ghosts(cell_start, bodies.done, c_lo, nc, geom, shift[1], fluid, what.step,
                                             what.wall_exp, sums, ghosts)
            if upto >= RULES:
                block_rules(sums, rules, redo, nc, c_lo, what.step, fluid)
            if upto >= COLLIDE:
                fluid_pass.block_collide_fly(p, cell_start, c_lo, nc, geom, fluid, fly, bodies, out, ch, sums, rules,
                                             flight)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--box", type=int, nargs=3, default=[64, 64, 64])
    ap.add_argument("--walls", action="store_true")
    ap.add_argument("--collision", default="srd+a")
    ap.add_argument("--thermostat", default="mbs")
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    numba.set_num_threads(1)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sim = Simulation(scene_from_dict({
            "box": args.box, "walls": "slit" if args.walls else "none",
            "fluid": {"collision": args.collision, "thermostat": args.thermostat},
            "run": {"steps": 1, "sample_every": 1}}))
    for _ in range(3):
        sim.do_step()
    state = sim.state.copy()
    now, nxt = sim._body_cells_now, sim._body_cells_next
    next_shift = cells.grid_shift(sim.seed, sim.step + 1)
    n = sim.n_particles

    def run(upto):
        sim.state[:] = state
        sim.binning.counts[:] = 0
        t0 = time.perf_counter()
        what = fluid_pass.PassStep(sim.step, sim._shift, next_shift, sim._wall_exp(), True, True, False)
        bodies = fluid_pass.BodyCellFlags(now.flags, nxt.flags, sim._pack)
        out = fluid_pass.PassSums(sim.profile_partial, sim._momentum_partial, sim._heat_partial, sim._transfer)
        _pass(sim.state, sim.cell_start, sim.binning, sim.geometry, sim.params, what, bodies, out, upto)
        return time.perf_counter() - t0

    def sort():
        run(FLY)
        bounds = np.array([0, n], dtype=np.int64)
        t0 = time.perf_counter()
        cells.sort_by_cell(sim.state, sim._spare, bounds, sim.binning, sim._spare_start)
        return time.perf_counter() - t0

    rows = [("sums", lambda: run(SUMS))]
    if args.walls:
        rows.append(("+ wall ghosts", lambda: run(GHOSTS)))
    rows += [("+ rules", lambda: run(RULES)), ("+ collide", lambda: run(COLLIDE)),
             ("+ fly and bin", lambda: run(FLY)), ("sort (separate)", sort)]
    for _, f in rows:  # compile
        f()
    results = {name: [] for name, _ in rows}
    for _ in range(args.repeats):  # alternate, so that drifts of a shared machine hit every row
        for name, f in rows:
            results[name].append(f() * 1e9 / n)
    print(f"box {args.box}, walls {args.walls}, {args.collision}, thermostat {args.thermostat}: {n} particles, "
          f"1 thread, wall ns per particle, median of {args.repeats}")
    previous = 0.0
    for name, _ in rows:
        t = float(np.median(results[name]))
        step = t if name.startswith("sort") else t - previous
        print(f"  {name:18s} {t:8.2f}   ({step:+.2f})")
        if not name.startswith("sort"):
            previous = t


if __name__ == "__main__":
    main()
