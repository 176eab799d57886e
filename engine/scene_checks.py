"""The semantic checks of a scene: what its JSON schema cannot express (walls against
forcing, bodies inside the box and the walls, minimum image per interacting pair, overlaps
found by a k-d tree and the Perram-Wertheim contact function). Each returns messages that name
the key and the value; `engine.scene_loading` raises them together as one SceneError.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from .geometry import minimum_image
from .scene import AXES, Body, Scene, _show
from .steric import contact_function


# --------------------------------------------------------------------------------------------
# Semantic checks: what the schema cannot express
# --------------------------------------------------------------------------------------------

# Range of the truncated, shifted LJ potential beyond contact: (2^(1/6) - 1) sigma0, sigma0 = 2 dv.
_LJ_RANGE_PER_DV = 2.0 * (2.0 ** (1.0 / 6.0) - 1.0)


def _wall_confined(scene: Scene) -> bool:
    """Bodies are kept inside (0, Ly) by walls or by the wall potential alone."""
    return scene.has_walls or scene.steric.walls


def _body_periodic_axes(scene: Scene) -> tuple[int, ...]:
    """Directions in which bodies see periodic images (minimum image applies)."""
    return (0, 2) if _wall_confined(scene) else (0, 1, 2)


def _body_separations(scene: Scene, separation) -> np.ndarray:
    """Separations (..., 3) of bodies, minimum image where bodies see periodic images."""
    return minimum_image(separation, scene.box, [k in _body_periodic_axes(scene) for k in range(3)])


def _flow_field_problems(scene: Scene) -> list[str]:
    """run.flow_field: a body to follow, and a grid the minimum image can fill."""
    flow = scene.run.flow_field
    if flow is None:
        return []
    if flow.body >= len(scene.bodies):
        return [f"run.flow_field.body = {flow.body}: the scene has {len(scene.bodies)} bodies "
                f"(indices 0 .. {len(scene.bodies) - 1})" if scene.bodies else
                f"run.flow_field.body = {flow.body}: the scene has no bodies (add one to follow)"]
    problems = []
    fluid_periodic = (0, 2) if scene.has_walls else (0, 1, 2)
    for k in fluid_periodic:
        if flow.extent > 0.5 * scene.box[k]:
            problems.append(f"run.flow_field.extent = {flow.extent:g}: beyond half the box side "
                            f"L{AXES[k]} / 2 = {0.5 * scene.box[k]:g}, where the minimum image would "
                            "mix the body's periodic images into its field")
    if flow.n_rho < 1:
        problems.append(f"run.flow_field.spacing = {flow.spacing:g}: larger than the extent "
                        f"{flow.extent:g}, the grid would have no bin")
    return problems


def semantic_problems(scene: Scene) -> list[str]:
    problems = []
    box = scene.box
    # the two sines along y (a force, an initial velocity) need a periodic y
    for key, sine, what in (("kolmogorov", scene.fluid.kolmogorov, "Kolmogorov forcing"),
                            ("shear_wave", scene.fluid.shear_wave, "a shear wave")):
        if sine is not None and scene.has_walls:
            problems.append(f"fluid.{key} = {_show(dataclasses.asdict(sine))} with walls: {scene.walls}: "
                            f"{what} needs a periodic y direction (walls: none)")
    if scene.run.records("shear_wave") and scene.fluid.shear_wave is None:
        problems.append(f"run.record = {_show(list(scene.run.record))}: 'shear_wave' records the amplitude of "
                        "the scene's fluid.shear_wave, which it has not (add fluid.shear_wave)")
    force = scene.fluid.force
    if force[1] != 0.0 and scene.has_walls:
        problems.append(
            f"fluid.force = {list(force)} with walls: {scene.walls}: the walls are normal to y, and a "
            "force along y is not supported there (fluid.force[1] must be 0)"
        )
    problems += _flow_field_problems(scene)
    dv = scene.steric.safety_distance
    lj_range = _LJ_RANGE_PER_DV * dv
    partner = _largest_partners(scene.bodies)
    for i, body in enumerate(scene.bodies):
        for k in range(3):
            if not 0.0 <= body.position[k] < box[k]:
                problems.append(
                    f"bodies[{i}].position[{k}] = {body.position[k]}: "
                    f"outside the box, must lie in [0, L{AXES[k]} = {box[k]})"
                )
        if _wall_confined(scene):
            half_height = math.sqrt(body.inverse_shape_matrix()[1, 1])
            y = body.position[1]
            if not (y - half_height - dv > 0.0 and y + half_height + dv < box[1]):
                problems.append(
                    f"bodies[{i}] does not fit between the walls: y = {y} with half-height "
                    f"sqrt((A^-1)_yy) = {half_height:.6g} plus safety distance {dv} "
                    f"must lie inside (0, Ly = {box[1]})"
                )
        for k in _body_periodic_axes(scene):
            problems += _minimum_image_problems(scene, i, partner[i], k, lj_range)
    if problems:
        return problems
    return _overlap_problems(scene)


def _largest_partners(bodies) -> list[int | None]:
    """For each body, the other body with the largest bz (None for a lone body)."""
    if len(bodies) < 2:
        return [None] * len(bodies)
    order = sorted(range(len(bodies)), key=lambda i: -bodies[i].bz)
    first, second = order[0], order[1]
    return [second if i == first else first for i in range(len(bodies))]


def _minimum_image_problems(scene: Scene, i: int, j: int | None, k: int, lj_range: float) -> list[str]:
    """Whether body i, along the periodic axis k, can meet its own image or two images of body j.

    Two bodies interact only at centre distances below (bz_i + dv) + (bz_j + dv) + LJ range,
    whatever their orientations. Minimum image is exact when that is at most half the box
    side; the largest partner j is the strictest. A lone body's only partner is its own image,
    which the steric forces do not see: the box side need only be at least its steric diameter
    plus the LJ range, and 2 bz + 1 cell, so that no cell holds both ends of the body (the
    fluid coupling takes each cell's nearest image of the body).
    """
    body, side, axis = scene.bodies[i], scene.box[k], AXES[k]
    dv = scene.steric.safety_distance
    where = f"the box side L{axis} = {side:g} in the periodic {axis} direction"
    own = 2.0 * (body.bz + dv) + lj_range
    if own > side:
        return [f"bodies[{i}]: steric diameter 2 (bz + dv) + LJ range = {own:.6g} exceeds {where} "
                "(the body would meet its own periodic image)"]
    cells = 2.0 * body.bz + 1.0
    if cells > side:
        return [f"bodies[{i}]: diameter 2 bz + 1 cell = {cells:.6g} exceeds {where} (a cell would hold "
                "both ends of the body, which the fluid coupling's minimum image cannot tell apart)"]
    if j is None:
        return []
    other = scene.bodies[j]
    reach = (body.bz + dv) + (other.bz + dv) + lj_range
    if reach <= side / 2:
        return []
    half = f"half the box side L{axis}/2 = {side / 2:g} in the periodic {axis} direction (minimum image would break)"
    if other.bz == body.bz:
        return [f"bodies[{i}]: steric diameter 2 (bz + dv) + LJ range = {reach:.6g} exceeds {half}"]
    return [f"bodies[{i}] with bodies[{j}]: steric reach (bz + dv) of both + LJ range = {reach:.6g} exceeds {half}"]


# Below this many bodies every pair is listed (a few thousand distances), which spares the
# import of scipy.spatial; from here on a k-d tree finds the near pairs.
_TREE_FROM_BODIES = 100


def _candidate_pairs(scene: Scene) -> np.ndarray:
    """The pairs (i < j, sorted) whose circumscribed steric spheres meet: centre distance
    (minimum image) at most bz_i + bz_j + 2 dv, the only pairs that can overlap.

    Many bodies: a k-d tree finds them in O(N log N). Each pair is searched from its larger
    member, within 2 (bz + dv) of it, so that one large body does not widen the search around
    all the others.
    """
    n = len(scene.bodies)
    if n < 2:
        return np.empty((0, 2), dtype=np.int64)
    dv = scene.steric.safety_distance
    centres = np.array([b.position for b in scene.bodies], dtype=float)
    bz = np.array([b.bz for b in scene.bodies], dtype=float)
    if n < _TREE_FROM_BODIES:
        a, b = np.triu_indices(n, 1)
    else:
        a, b = _near_pairs_from_tree(scene, centres, 2.0 * (bz + dv))
        larger = (bz[b] < bz[a]) | ((bz[b] == bz[a]) & (b < a))  # a is the larger member: keep it once
        a, b = a[larger], b[larger]
    r = _body_separations(scene, centres[b] - centres[a])
    # slightly wider than the bound: the exact test, in _contact_function, decides at the bound
    near = np.linalg.norm(r, axis=1) <= (bz[a] + bz[b] + 2.0 * dv) * (1.0 + 1e-9) + 1e-9
    pairs = np.sort(np.stack([a[near], b[near]], axis=1), axis=1)
    return pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))]


def _near_pairs_from_tree(scene: Scene, centres: np.ndarray, radius: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(a, b): every b within radius[a] of a (minimum image where bodies see images), a != b."""
    from scipy.spatial import cKDTree  # imported here: scipy is slow to import

    boxsize = np.zeros(3)  # 0: not periodic for the tree
    for k in _body_periodic_axes(scene):
        boxsize[k] = scene.box[k]
    tree = cKDTree(centres, boxsize=boxsize)
    # slightly wider, so that the tree's rounding loses no pair at the bound
    found = tree.query_ball_point(centres, radius * (1.0 + 1e-9) + 1e-9, return_sorted=False)
    counts = np.fromiter((len(f) for f in found), dtype=np.int64, count=len(centres))
    a = np.repeat(np.arange(len(centres)), counts)
    b = np.fromiter((j for f in found for j in f), dtype=np.int64, count=int(counts.sum()))
    return a, b


# F(lambda) at these lambdas is a lower bound of max F: above 1 (with a margin far beyond the
# maximiser's tolerance) the pair is apart whatever the maximiser would find.
_SAMPLE_LAMBDAS = (0.1, 0.3, 0.5, 0.7, 0.9)
_SURELY_APART_MARGIN = 1e-9


def _surely_apart(scene: Scene, pairs: np.ndarray) -> np.ndarray:
    """Mask of the candidate pairs that F(lambda) > 1 at some sampled lambda proves apart.

    One batched evaluation for all pairs; it spares the scalar maximisation (about a
    millisecond a pair) for the neighbours of a dense but valid packing.
    """
    apart = np.zeros(len(pairs), dtype=bool)
    if len(pairs) == 0:
        return apart
    dv = scene.steric.safety_distance
    e = np.array([b.orientation for b in scene.bodies], dtype=float)
    bz = np.array([b.bz for b in scene.bodies], dtype=float) + dv
    bx = np.array([b.bx for b in scene.bodies], dtype=float) + dv
    eet = e[:, :, None] * e[:, None, :]
    inverse_shape = bx[:, None, None] ** 2 * (np.eye(3) - eet) + bz[:, None, None] ** 2 * eet
    i, j = pairs[:, 0], pairs[:, 1]
    r = np.array([b.position for b in scene.bodies], dtype=float)
    r = _body_separations(scene, r[j] - r[i])
    for lam in _SAMPLE_LAMBDAS:
        m = (1.0 - lam) * inverse_shape[i] + lam * inverse_shape[j]
        f = lam * (1.0 - lam) * np.einsum("pk,pk->p", r, np.linalg.solve(m, r[:, :, None])[:, :, 0])
        apart |= f > 1.0 + _SURELY_APART_MARGIN
    return apart


def _overlap_problems(scene: Scene) -> list[str]:
    """Every pair of bodies whose steric shapes overlap, in the order (i, j), i < j."""
    dv = scene.steric.safety_distance
    problems = []
    pairs = _candidate_pairs(scene)
    for i, j in pairs[~_surely_apart(scene, pairs)].tolist():
        contact = _contact_function(scene, scene.bodies[i], scene.bodies[j])
        if contact < 1.0:
            problems.append(
                f"bodies[{i}] and bodies[{j}] overlap: Perram-Wertheim contact function "
                f"max F = {contact:.6g} < 1 for the steric shapes (semi-axes + safety distance {dv})"
            )
    return problems


def _separation(scene: Scene, a: Body, b: Body) -> np.ndarray:
    """C_b - C_a, minimum image in the directions where bodies see periodic images."""
    return _body_separations(scene, np.subtract(b.position, a.position))


def _contact_function(scene: Scene, a: Body, b: Body) -> float:
    """The Perram-Wertheim contact function F of the steric shapes (semi-axes + dv): the shapes
    overlap iff F < 1. The engine's own solver (`steric.contact_function`, the one the steric
    forces use); far pairs return a bound > 1 unsolved."""
    dv = scene.steric.safety_distance
    r = _separation(scene, a, b)
    distance = float(np.linalg.norm(r))
    if distance > a.bz + b.bz + 2 * dv:  # circumscribed spheres apart: F > 1
        return (distance / (a.bz + b.bz + 2 * dv)) ** 2
    return contact_function(np.zeros(3), a.orientation, a.bz + dv, a.bx + dv, r, b.orientation, b.bz + dv, b.bx + dv)
