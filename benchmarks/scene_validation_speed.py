"""How long the scene check takes for many bodies (engine.scene.scene_from_dict).

Scenes of passive spheres (radius 3, so that no body warns), one per site of a cubic lattice
of spacing 10 with a random jitter that keeps them apart, in a periodic box: dilute and valid.
The engine takes at most engine.coupling.MAX_BODIES = 4096 bodies, so scene_from_dict is timed
up to that cap, and the refusal of 10 000 bodies is timed too. The overlap search alone
(k-d tree candidates, then the exact check), which is what grew with N^2 before, is timed
on scenes built directly past the cap, beside the check of every pair on a small scene.

    python benchmarks/scene_validation_speed.py            # ~10 s; prints a table
    python benchmarks/scene_validation_speed.py --repeat 5

Prints wall times (best of --repeat; the first call of a process with 100 bodies or more also
imports scipy.spatial, timed once on its own).
"""

import argparse
import dataclasses
import math
import pathlib
import platform
import sys
import time
import warnings

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from engine import scene as scene_module  # noqa: E402
from engine import scene_checks  # noqa: E402
from engine.coupling import MAX_BODIES  # noqa: E402
from engine.scene import SceneError, scene_from_dict  # noqa: E402

RADIUS, SPACING, DV = 3.0, 10.0, 0.05


def lattice_scene(n: int, seed: int = 1) -> dict:
    """n spheres on a jittered cubic lattice in a periodic box (as plain data)."""
    side = math.ceil(n ** (1 / 3))
    rng = np.random.default_rng(seed)
    sites = np.stack(np.unravel_index(np.arange(n), (side,) * 3), axis=1)
    jitter = (SPACING - 2 * (RADIUS + DV) - 0.1) / 2
    centres = (sites + 0.5) * SPACING + rng.uniform(-jitter, jitter, (n, 3))
    return {
        "box": [int(side * SPACING)] * 3,
        "run": {"steps": 100},
        "bodies": [{"bz": RADIUS, "bx": RADIUS, "position": c.tolist()} for c in centres],
    }


def dense_spheroids(n: int) -> dict:
    """n parallel spheroids (bz = 6, bx = 3) packed 6.5 apart side by side (contact at 6.1):
    every body has eight neighbours close enough to need the contact function."""
    side = math.ceil(n ** (1 / 3))
    sites = np.stack(np.unravel_index(np.arange(n), (side,) * 3), axis=1)
    pitch = np.array([6.5, 6.5, 12.5])
    centres = (sites + 0.5) * pitch
    return {
        "box": [int(side * p) for p in pitch],
        "run": {"steps": 100},
        "bodies": [{"bz": 6, "bx": 3, "position": c.tolist()} for c in centres],
    }


def best_of(repeat: int, f) -> tuple[float, object]:
    times, result = [], None
    for _ in range(repeat):
        start = time.perf_counter()
        result = f()
        times.append(time.perf_counter() - start)
    return min(times), result


def scene_past_the_cap(n: int) -> scene_module.Scene:
    """The lattice scene as dataclasses, without the checks (the cap would refuse it)."""
    data = lattice_scene(n)
    base = scene_from_dict({"box": data["box"], "run": data["run"]})
    bodies = tuple(
        scene_module.Body(bz=RADIUS, bx=RADIUS, B1=0.0, beta=0.0, position=tuple(b["position"]),
                          orientation=(0.0, 0.0, 1.0))
        for b in data["bodies"]
    )
    return dataclasses.replace(base, bodies=bodies)


def every_pair(scene) -> list[tuple[int, int]]:
    """The check of every pair (what the candidates replace)."""
    bodies = scene.bodies
    return [(i, j) for i in range(len(bodies)) for j in range(i + 1, len(bodies))
            if scene_checks._contact_function(scene, bodies[i], bodies[j]) < 1.0]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    warnings.simplefilter("error", scene_module.MPCWarning)  # the scenes must not warn
    print(f"python {platform.python_version()}, {platform.machine()}, {platform.node()}")

    data = lattice_scene(scene_checks._TREE_FROM_BODIES)
    start = time.perf_counter()
    scene_from_dict(data)  # the first call with this many bodies imports scipy.spatial
    print(f"first call ({len(data['bodies'])} bodies, imports scipy.spatial): {time.perf_counter() - start:.3f} s")

    print("\nscene_from_dict, dilute spheres (valid):")
    print(f"{'bodies':>8} {'seconds':>9} {'us/body':>9}")
    for n in (100, 1000, 2000, MAX_BODIES):
        data = lattice_scene(n)
        seconds, scene = best_of(args.repeat, lambda: scene_from_dict(data))
        assert len(scene.bodies) == n
        print(f"{n:>8} {seconds:>9.3f} {1e6 * seconds / n:>9.0f}")

    data = lattice_scene(10_000)
    start = time.perf_counter()
    try:
        scene_from_dict(data)
    except SceneError as err:
        print(f"\n10000 bodies: refused in {time.perf_counter() - start:.3f} s: {err}")

    data = dense_spheroids(1000)
    seconds, scene = best_of(args.repeat, lambda: scene_from_dict(data))
    print(f"\nscene_from_dict, {len(scene.bodies)} densely packed spheroids (valid): {seconds:.3f} s, "
          f"{len(scene_checks._candidate_pairs(scene))} candidate pairs")

    print("\noverlap search alone (candidates + exact check), dilute spheres:")
    print(f"{'bodies':>8} {'seconds':>9}")
    for n in (MAX_BODIES, 10_000, 100_000):
        scene = scene_past_the_cap(n)
        seconds, problems = best_of(args.repeat, lambda: scene_checks._overlap_problems(scene))
        assert problems == []
        print(f"{n:>8} {seconds:>9.3f}")

    n = 500
    scene = scene_past_the_cap(n)
    seconds, pairs = best_of(1, lambda: every_pair(scene))
    assert pairs == []
    per_pair = seconds / (n * (n - 1) / 2)
    print(f"\nevery pair checked, {n} bodies: {seconds:.3f} s ({1e6 * per_pair:.1f} us a pair; "
          f"{MAX_BODIES} bodies would take ~{per_pair * MAX_BODIES * (MAX_BODIES - 1) / 2:.0f} s, "
          f"10000 ~{per_pair * 10_000 * 9_999 / 2:.0f} s)")


if __name__ == "__main__":
    main()
