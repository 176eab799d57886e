"""The collision rules' loops, the flight's common case and the collision of a cell's particles
vectorise (LLVM's loop-vectorize remarks on a fresh compile).

They did not for a while, silently: a run-time stride and the builtin max kept LLVM's loop
vectoriser away and made the rules ~3x slower per cell. Not a timing: a property of the
compiled code, which a numba or LLVM upgrade may change (then look at the remarks)."""

import inspect
import os
import re
import subprocess
import sys
from pathlib import Path

from engine import collision

REPO = Path(__file__).resolve().parents[1]

_COMPILE = """
import llvmlite.binding as llvm
llvm.set_option('', '-pass-remarks=loop-vectorize')
import numpy as np
from engine.cell_sums import NSUMS
from engine.collision import BLOCK_CELLS, NRULE, block_rules
from engine.scene import scene_from_dict
from engine.simulation import fluid_params
B = BLOCK_CELLS
for collision in ("srd+a", "srd"):
    for thermostat in ("mbs", "none"):
        p = fluid_params(scene_from_dict({"box": [8, 8, 8], "run": {"steps": 1, "sample_every": 1},
                                          "fluid": {"collision": collision, "thermostat": thermostat}}))
        block_rules(np.zeros(NSUMS * B), np.zeros(NRULE * B), np.zeros(B, dtype=np.uint32), B, 0, 1, p)
"""


def _loop_bodies(function):
    """[first, last] source lines of each `for jj in range(uint64(0), nc_u):` loop of function."""
    source, first = inspect.getsourcelines(function)
    indent = lambda line: len(line) - len(line.lstrip())  # noqa: E731
    bodies = []
    for k, line in enumerate(source):
        if "for jj in range(uint64(0), nc_u):" in line:
            end = k + 1
            while end < len(source) and (not source[end].strip() or indent(source[end]) > indent(line)):
                end += 1
            bodies.append((first + k, first + end - 1))
    return bodies


def test_every_per_cell_loop_of_block_rules_vectorises(tmp_path):
    loops = _loop_bodies(collision.block_rules)
    assert len(loops) == 5  # axes + SRD+a rule, axes + SRD rule, thermostat, no thermostat, few particles
    env = {**os.environ, "NUMBA_DEBUGINFO": "1", "NUMBA_CACHE_DIR": str(tmp_path)}  # a fresh compile
    out = subprocess.run([sys.executable, "-c", _COMPILE], cwd=REPO, env=env, capture_output=True, text=True,
                         timeout=600)
    assert out.returncode == 0, out.stderr[-3000:]
    # a remark names a line of the loop: the `for` or an instruction in its body
    vectorised = {int(m) for m in re.findall(r"collision\.py:(\d+):\d+: vectorized loop", out.stderr)}
    missed = [loop for loop in loops if not any(loop[0] <= line <= loop[1] for line in vectorised)]
    assert not missed, f"loops (first, last line) not vectorised: {missed}; vectorised lines {sorted(vectorised)}"


_COMPILE_PASS = """
import llvmlite.binding as llvm
llvm.set_option('', '-pass-remarks=loop-vectorize')
import numpy as np
from engine import coupling, fluid_pass
from engine.cell_sums import NSUMS
from engine.collision import NRULE
from engine.geometry import make_geometry
from engine.scene import scene_from_dict
from engine.simulation import fluid_params
# block_collide_fly alone (and what it calls), on arguments of the types the pass gives it: a
# fresh compile of the loops in question without the rest of the engine's kernels
scene = scene_from_dict({"box": [8, 5, 8], "walls": "slit", "run": {"steps": 1, "sample_every": 1}})
geom, fluid = make_geometry(scene.box, True), fluid_params(scene)
n, ncells, B = 16, geom.ncells, fluid_pass.CELLS_PER_BLOCK
p, cell_start = np.zeros((6, n)), np.zeros(ncells + 1, dtype=np.int64)
what = fluid_pass.PassStep(1, np.zeros(3), np.zeros(3), np.ones(2), True, True, False)
flags = np.zeros(ncells, dtype=np.uint8)
bodies = fluid_pass.BodyCellFlags(flags, flags.copy(), np.zeros((2, coupling.NPACK)))
out = fluid_pass.PassSums(np.zeros((1, 5, 4)), np.zeros((1, 3)), np.zeros((1, 2)),
                          np.zeros((1, 2, coupling.NTRANSFER)))
flight = fluid_pass.Flight(np.zeros((1, ncells), dtype=np.int32)[0], np.zeros(n, dtype=np.int32))
fluid_pass.block_collide_fly(p, cell_start, 0, 0, geom, fluid, what, bodies, out, 0, np.zeros(NSUMS * B),
                             np.zeros(NRULE * B), flight)
"""


def _loop_after(function, marker):
    """[first, last] source lines of the first `for` loop after the line containing marker."""
    source, first = inspect.getsourcelines(function)
    indent = lambda line: len(line) - len(line.lstrip())  # noqa: E731
    start = next(k for k, line in enumerate(source) if marker in line)
    k = next(k for k in range(start, len(source)) if source[k].lstrip().startswith("for "))
    end = k + 1
    while end < len(source) and (not source[end].strip() or indent(source[end]) > indent(source[k])):
        end += 1
    return first + k, first + end - 1


def _lines(function):
    source, first = inspect.getsourcelines(function)
    return first, first + len(source) - 1


def test_the_flight_and_the_collision_loop_vectorise(tmp_path):
    """The flight's common case (fly_range's first loop) and the collision of a cell's
    particles when the step takes no sample are vector loops: together about a third of the
    fluid pass's time per particle."""
    from engine import fluid_pass

    loops = {"flight": [_loop_after(fluid_pass.fly_range, "if vector:"), _lines(fluid_pass.wrap_once)],
             "collision": [_loop_after(fluid_pass.block_collide_fly, "elif kappa >= 0.0:")]}
    env = {**os.environ, "NUMBA_DEBUGINFO": "1", "NUMBA_CACHE_DIR": str(tmp_path)}  # a fresh compile
    out = subprocess.run([sys.executable, "-c", _COMPILE_PASS], cwd=REPO, env=env, capture_output=True, text=True,
                         timeout=900)
    assert out.returncode == 0, out.stderr[-3000:]
    vectorised = {int(m) for m in re.findall(r"fluid_pass\.py:(\d+):\d+: vectorized loop", out.stderr)}
    # LLVM names the loop by one of its instructions, which may be in a helper inlined only
    # there (wrap_once: the flight's loop)
    missed = {name: spans for name, spans in loops.items()
              if not any(lo <= line <= hi for lo, hi in spans for line in vectorised)}
    assert not missed, f"loops (first, last line) not vectorised: {missed}; vectorised lines {sorted(vectorised)}"
