"""The scene file: defaults, normalisation, round trips, errors that name the key, warnings."""

import copy
import dataclasses
import math
import re
import sys
import time
import warnings
from pathlib import Path

import jsonschema
import mpmath
import numpy as np
import pytest
import yaml

from engine import regimes, scene_checks, scene_loading
from engine import scene as scene_module
from engine.io import scene_attrs
from engine.scene import MPCWarning, SceneError, load_scene, scene_from_dict, scene_schema

REPO = Path(__file__).resolve().parents[1]
SCENES = sorted((REPO / "config" / "scenes").glob("*.yaml"))
OWN_EXAMPLES = ["periodic_box.yaml", "slit_poiseuille.yaml", "passive_spheroid.yaml", "squirmer.yaml"]

MINIMAL = {"box": [10, 10, 10], "run": {"steps": 100}}

# The paper's slit pair (Sec. VI): bz = 6, bx = 3, Ly = 7, Lx = Lz = 15 bz.
PAPER_PAIR = {
    "box": [90, 7, 90],
    "walls": "slit",
    "run": {"steps": 1000, "sample_every": 100},
    "bodies": [
        {"bz": 6, "bx": 3, "B1": 0.05, "beta": 4, "position": [36, 3.5, 45], "orientation": [1, 0, 1]},
        {"bz": 6, "bx": 3, "B1": 0.05, "beta": 4, "position": [54, 3.5, 45], "orientation": [-1, 0, 1]},
    ],
}


def quiet(data):
    """scene_from_dict with MPCWarnings turned into errors: the scene must not warn."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", MPCWarning)
        return scene_from_dict(data)


def with_changes(base, **changes):
    """Deep copy of `base` with dotted keys set, e.g. with_changes(MINIMAL, **{"fluid.angle": 190})."""
    data = copy.deepcopy(base)
    for dotted, value in changes.items():
        node = data
        *parents, last = dotted.split(".")
        for key in parents:
            node = node[int(key)] if isinstance(node, list) else node.setdefault(key, {})
        if isinstance(node, list):
            node[int(last)] = value
        else:
            node[last] = value
    return data


# ------------------------------------------------------------------ defaults and normalisation


def test_schema_is_valid_draft_2020_12():
    jsonschema.Draft202012Validator.check_schema(scene_schema())


def test_minimal_scene_gets_the_documented_defaults():
    s = quiet(MINIMAL)
    assert s.box == (10, 10, 10) and s.walls == "none" and not s.has_walls
    f = s.fluid
    assert (f.density, f.collision, f.angle, f.dt, f.kT, f.thermostat, f.force) == (
        10.0, "srd+a", 130.0, 0.02, 1.0, "mbs", (0.0, 0.0, 0.0)
    )
    assert (s.run.steps, s.run.seed, s.run.sample_every, s.run.record) == (100, 1, 100, ("fluid", "bodies"))
    assert s.bodies == () and not s.has_bodies
    assert (s.steric.safety_distance, s.steric.walls) == (0.05, False)


def test_types_are_normalised():
    s = quiet(with_changes(MINIMAL, walls="slit", **{"fluid.density": 5, "fluid.force": [1, 0, 0], "box": [10.0, 10, 10]}))
    assert isinstance(s.fluid.density, float) and isinstance(s.fluid.force, tuple)
    assert all(isinstance(x, float) for x in s.fluid.force)
    assert all(type(n) is int for n in s.box)


def test_steric_walls_default_follows_walls_and_may_be_set_alone():
    assert quiet(with_changes(MINIMAL, walls="slit")).steric.walls is True
    assert quiet(MINIMAL).steric.walls is False
    # the paper's control: walls removed, potential kept
    assert quiet(with_changes(MINIMAL, **{"steric.walls": True})).steric.walls is True
    assert quiet(with_changes(MINIMAL, walls="slit", **{"steric.walls": False})).steric.walls is False


def test_empty_bodies_and_steric_sections_mean_defaults():
    s = quiet(with_changes(MINIMAL, bodies=None, steric=None))
    assert s.bodies == () and s.steric.safety_distance == 0.05


def test_body_orientation_is_normalised_and_properties():
    s = quiet(PAPER_PAIR)
    b0, b1 = s.bodies
    assert np.allclose(b0.orientation, [2**-0.5, 0, 2**-0.5], rtol=0, atol=1e-15)
    assert math.isclose(np.linalg.norm(b1.orientation), 1.0, rel_tol=1e-15)
    assert b0.B2 == pytest.approx(0.2) and b0.is_squirmer and not b0.is_sphere
    assert s.has_walls and s.has_bodies and isinstance(s.bodies, tuple)
    passive = quiet(with_changes(PAPER_PAIR, **{"bodies.0.B1": 0, "bodies.0.bz": 3}))
    assert passive.bodies[0].is_sphere and not passive.bodies[0].is_squirmer


def test_tiny_orientation_vector_is_normalised_without_underflow():
    s = quiet(with_changes(PAPER_PAIR, **{"bodies.0.orientation": [1e-320, 0, 0]}))
    assert s.bodies[0].orientation == (1.0, 0.0, 0.0)


def test_normalising_twice_changes_no_bit():
    """Loading a normalised scene again must give the same scene (round trips, fingerprints)."""
    rng = np.random.default_rng(7)
    for _ in range(2000):
        v = rng.standard_normal(3) * 10 ** rng.uniform(-8, 8)
        once = scene_loading._unit_vector(v)
        assert scene_loading._unit_vector(once) == once
        assert abs(np.linalg.norm(once) - 1.0) <= 4e-16


def test_numpy_scalars_and_tuples_are_accepted():
    """A sweep table hands numpy scalars (snakemake Paramspace) and tuples."""
    data = {"box": (np.int64(12), 12, 12), "run": {"steps": np.int64(100)}, "fluid": {"angle": np.float64(120)}}
    s = quiet(data)
    assert s.box == (12, 12, 12) and s.fluid.angle == 120.0 and type(s.run.steps) is int


def test_half_extent_from_inverse_shape_matrix():
    """sqrt((A^-1)_kk) = sqrt(bx^2 + (bz^2 - bx^2) e_k^2): e along z -> bz along z, bx across."""
    s = quiet(with_changes(PAPER_PAIR, **{"bodies.0.orientation": [0, 0, 1]}))
    inv = s.bodies[0].inverse_shape_matrix()
    assert np.allclose(np.sqrt(np.diag(inv)), [3, 3, 6])
    tilted = quiet(PAPER_PAIR).bodies[0].inverse_shape_matrix()
    assert math.sqrt(tilted[0, 0]) == pytest.approx(math.sqrt(9 + 27 / 2))


# ------------------------------------------------------------------ round trips and identity


def test_to_dict_round_trips_through_yaml():
    for data in (MINIMAL, PAPER_PAIR):
        s = quiet(data)
        again = quiet(yaml.safe_load(yaml.safe_dump(s.to_dict())))
        assert again == s
        assert quiet(yaml.safe_load(s.to_yaml())) == s


def test_load_scene_reads_the_brief_example(tmp_path):
    text = """
box: [90, 30, 90]
walls: none
fluid:
  density: 10
  collision: srd+a
  angle: 130
  dt: 2e-2            # YAML 1.1 would read this as a string; the scene loader reads a float
  kT: 1.0
  thermostat: mbs
  force: [0.0, 0.0, 0.0]
run:
  steps: 10000
  seed: 1
  sample_every: 100
bodies:
  - bz: 6
    bx: 3
    B1: 0.05
    beta: 4
    position: [45, 3.5, 45]
    orientation: [1, 0, 1]
steric:
  safety_distance: 0.05
  walls: false
"""
    path = tmp_path / "scene.yaml"
    path.write_text(text)
    with warnings.catch_warnings():
        warnings.simplefilter("error", MPCWarning)
        s = load_scene(path)
    assert s.fluid.dt == 0.02 and s.bodies[0].B2 == pytest.approx(0.2)


def test_fingerprint_is_stable_and_sees_every_change():
    a = quiet(PAPER_PAIR)
    assert a.fingerprint() == quiet(copy.deepcopy(PAPER_PAIR)).fingerprint()
    assert len(a.fingerprint()) == 64
    # writing a default explicitly does not change the scene
    assert quiet(with_changes(PAPER_PAIR, **{"fluid.angle": 130})).fingerprint() == a.fingerprint()
    for change in ({"run.seed": 2}, {"bodies.1.position": [54, 3.5, 45.5]}, {"fluid.dt": 0.0200001}):
        assert quiet(with_changes(PAPER_PAIR, **change)).fingerprint() != a.fingerprint()


def test_run_record_is_kept_in_canonical_order_and_written_only_when_not_the_default():
    a = quiet(PAPER_PAIR)
    # the default, spelled out in either order, is the scene without the key
    for record in (["fluid", "bodies"], ["bodies", "fluid"]):
        assert quiet(with_changes(PAPER_PAIR, **{"run.record": record})).fingerprint() == a.fingerprint()
    bodies_only = quiet(with_changes(PAPER_PAIR, **{"run.record": ["bodies"]}))
    assert bodies_only.run.record == ("bodies",) and bodies_only.fingerprint() != a.fingerprint()
    assert bodies_only.to_dict()["run"]["record"] == ["bodies"] and "record" not in a.to_dict()["run"]
    assert quiet(yaml.safe_load(bodies_only.to_yaml())) == bodies_only
    kinetic = quiet(with_changes(PAPER_PAIR, **{"run.record": ["kinetic_temperature", "bodies"]}))
    assert kinetic.run.record == ("bodies", "kinetic_temperature") and kinetic.run.records("kinetic_temperature")
    # a fluid alone may record its kinetic temperature without the fluid group
    fluid_only = {"box": [10, 10, 10], "run": {"steps": 10, "sample_every": 10, "record": ["kinetic_temperature"]}}
    assert quiet(fluid_only).run.record == ("kinetic_temperature",)


def test_run_flow_field_fills_its_defaults_round_trips_and_is_written_only_when_asked_for():
    a = quiet(PAPER_PAIR)
    flowing = quiet(with_changes(PAPER_PAIR, **{"run.flow_field": {"extent": 12, "body": 1}}))
    flow = flowing.run.flow_field
    assert (flow.body, flow.extent, flow.spacing, flow.every, flow.after, flow.block_samples) == (1, 12.0, 0.5, 10, 0.0, 50)
    assert (flow.n_rho, flow.n_z, flow.z_min) == (24, 48, -12.0)
    assert a.run.flow_field is None and "flow_field" not in a.to_dict()["run"]
    assert quiet(with_changes(PAPER_PAIR, **{"run.flow_field": None})).fingerprint() == a.fingerprint()
    assert flowing.fingerprint() != a.fingerprint() and quiet(yaml.safe_load(flowing.to_yaml())) == flowing


@pytest.mark.parametrize("flow, message", [
    ({"extent": 5, "body": 2}, "run.flow_field.body = 2: the scene has 2 bodies (indices 0 .. 1)"),
    # along x and z the box is 90 wide: 45 is the limit; y is walled, not periodic
    ({"extent": 45.5}, "run.flow_field.extent = 45.5: beyond half the box side Lx / 2 = 45"),
    ({"extent": 1, "spacing": 3}, "run.flow_field.spacing = 3: larger than the extent 1"),
    ({"spacing": 0.5}, "missing required key 'run.flow_field.extent'"),
    ({"extent": 5, "every": 0}, "run.flow_field.every = 0"),
])
def test_run_flow_field_refuses_what_it_cannot_record(flow, message):
    with pytest.raises(SceneError, match=re.escape(message)):
        scene_from_dict(with_changes(PAPER_PAIR, **{"run.flow_field": flow}))


def test_run_flow_field_needs_a_body():
    fluid_only = {"box": [10, 10, 10], "run": {"steps": 10, "sample_every": 10, "flow_field": {"extent": 4}}}
    with pytest.raises(SceneError, match=re.escape("run.flow_field.body = 0: the scene has no bodies")):
        scene_from_dict(fluid_only)


def test_labels_change_the_fingerprint_only_when_given_and_round_trip():
    a = quiet(PAPER_PAIR)
    assert quiet(with_changes(PAPER_PAIR, labels={})).fingerprint() == a.fingerprint()  # empty: absent
    labelled = quiet(with_changes(PAPER_PAIR, labels={"beta": 4.0, "walls": "slit", "wall_potential": True}))
    assert labelled.fingerprint() != a.fingerprint()
    assert labelled.labels == (("beta", 4.0), ("walls", "slit"), ("wall_potential", True))
    assert scene_from_dict(yaml.safe_load(labelled.to_yaml())) == labelled
    # labels change nothing in the run: the scene without them is the same physics
    assert dataclasses.replace(labelled, labels=()) == a
    attrs = scene_attrs(labelled)
    assert (attrs["label_beta"], attrs["label_walls"], attrs["label_wall_potential"]) == (4.0, "slit", 1)


@pytest.mark.parametrize(
    "labels, message",
    [
        ({"grid point": 1}, "labels: the name 'grid point' must be letters, digits and '_'"),
        ({"beta": [1, 2]}, "labels.beta = [1, 2]: must be a string or a number or true or false"),
        ({"beta": None}, "labels.beta = None: must be"),
    ],
)
def test_bad_labels_are_refused_naming_them(labels, message):
    with pytest.raises(SceneError, match=re.escape(message)):
        scene_from_dict(with_changes(PAPER_PAIR, labels=labels))


def test_attrs_are_netcdf_safe_and_complete():
    s = quiet(PAPER_PAIR)
    attrs = scene_attrs(s)
    for key, value in attrs.items():
        ok = isinstance(value, (str, int, float)) and not isinstance(value, bool)
        ok = ok or (isinstance(value, np.ndarray) and value.ndim == 1 and value.dtype.kind in "if")
        assert ok, (key, value)
    assert list(attrs["box"]) == [90, 7, 90] and attrs["walls"] == "slit"
    assert attrs["fluid_density"] == 10.0 and attrs["fluid_collision"] == "srd+a"
    assert not any(key.startswith("bodies_") for key in attrs)  # variables on `body` instead (engine.io)
    assert attrs["steric_walls"] == 1 and attrs["n_bodies"] == 2
    assert attrs["scene_sha256"] == s.fingerprint()
    assert quiet(yaml.safe_load(attrs["scene_yaml"])) == s


def test_attrs_without_bodies_keep_the_keys():
    assert scene_attrs(quiet(MINIMAL)).keys() == scene_attrs(quiet(PAPER_PAIR)).keys()
    assert scene_attrs(quiet(MINIMAL))["n_bodies"] == 0


# ------------------------------------------------------------------ errors name the key and value


ERRORS = [
    ({"fluid.densty": 3}, "unknown key 'fluid.densty' (did you mean 'fluid.density'?)"),
    ({"colour": "red"}, "unknown key 'colour'"),
    ({"run.step": 5}, "unknown key 'run.step' (did you mean 'run.steps'?)"),
    ({"steric.safety": 0.1}, "unknown key 'steric.safety' (did you mean 'steric.safety_distance'?)"),
    ({"box": [10, 10]}, "box = [10, 10]: must have 3 entries"),
    ({"box": [1, 10, 10]}, "box[0] = 1: must be >= 2"),
    ({"box": [10, 10, 0]}, "box[2] = 0: must be >= 2"),
    ({"box": [10, -4, 10]}, "box[1] = -4: must be >= 2"),
    ({"box": [10, 10.5, 10]}, "box[1] = 10.5: must be an integer"),
    ({"walls": "slit", "box": [10, 1, 10]}, "box[1] = 1: must be >= 2"),  # a slit thinner than 2 cells
    ({"walls": "slits"}, "walls = 'slits': must be one of 'none', 'slit' (did you mean 'slit'?)"),
    ({"fluid.density": 0.5}, "fluid.density = 0.5: must be >= 1"),
    ({"fluid.density": -10}, "fluid.density = -10: must be >= 1"),
    ({"fluid.collision": "srd-a"}, "fluid.collision = 'srd-a': must be one of 'srd', 'srd+a'"),
    ({"fluid.angle": 190}, "fluid.angle = 190: must lie in (0, 180) degrees"),
    ({"fluid.angle": 0}, "fluid.angle = 0: must lie in (0, 180) degrees"),
    ({"fluid.angle": 180.0}, "fluid.angle = 180.0: must lie in (0, 180) degrees"),
    ({"fluid.dt": 0}, "fluid.dt = 0: must be > 0"),
    ({"fluid.dt": -0.02}, "fluid.dt = -0.02: must be > 0"),
    ({"fluid.dt": "fast"}, "fluid.dt = 'fast': must be a number"),
    ({"fluid.kT": 0.0}, "fluid.kT = 0.0: must be > 0"),
    ({"fluid.thermostat": "berendsen"}, "fluid.thermostat = 'berendsen': must be one of 'mbs', 'none'"),
    ({"fluid.force": [1, 2]}, "fluid.force = [1, 2]: must have 3 entries"),
    ({"fluid.dt": float("nan")}, "fluid.dt = nan: must be a finite number"),
    ({"fluid.force": [0, float("-inf"), 0]}, "fluid.force[1] = -inf: must be a finite number"),
    ({"walls": "slit", "fluid.force": [0, 0.01, 0]},
     "fluid.force = [0.0, 0.01, 0.0] with walls: slit: the walls are normal to y"),
    ({"fluid.density": float("inf")}, "fluid.density = inf: must be a finite number"),
    ({"run.steps": 0}, "run.steps = 0: must be >= 1"),
    ({"run.steps": True}, "run.steps = True: must be an integer"),
    ({"run.seed": -1}, "run.seed = -1: must lie in [0, 4294967295]"),
    ({"run.seed": 2**32}, "run.seed = 4294967296: must lie in [0, 4294967295]"),
    ({"run.sample_every": 0}, "run.sample_every = 0: must be >= 1"),
    ({"run.sample_every": 101}, "run.sample_every = 101: must lie in [1, run.steps = 100]"),
    ({"run.steps": 50}, "run.sample_every = 100 (the default; set run.sample_every): must lie in [1, run.steps = 50]"),
    ({"run.record": ["fluids"]}, "run.record[0] = 'fluids': must be one of 'fluid', 'bodies', 'kinetic_temperature', 'shear_wave', 'displacement' (did you mean 'fluid'?)"),
    ({"run.record": []}, "run.record = []: must have at least 1 entry"),
    ({"run.record": ["fluid", "fluid"]}, "run.record = [\"fluid\", \"fluid\"]: names an entry twice"),
    ({"run.record": ["bodies"]}, "run.record = [\"bodies\"]: the scene has no bodies to record"),
    ({"steric.safety_distance": 0}, "steric.safety_distance = 0: must be > 0"),
    ({"steric.walls": "yes"}, "steric.walls = 'yes': must be true or false"),
    ({"bodies": {"bz": 1}}, "bodies = {\"bz\": 1}: must be a list or empty"),
]


@pytest.mark.parametrize("changes, message", ERRORS, ids=[m.split(":")[0] for _, m in ERRORS])
def test_bad_scene_raises_naming_key_and_value(changes, message):
    with pytest.raises(SceneError) as err:
        scene_from_dict(with_changes(MINIMAL, **changes))
    assert message in str(err.value)
    assert isinstance(err.value, ValueError)


def test_missing_required_keys():
    with pytest.raises(SceneError, match=r"missing required key 'box'"):
        scene_from_dict({"run": {"steps": 1}})
    with pytest.raises(SceneError, match=r"missing required key 'run.steps'"):
        scene_from_dict({"box": [4, 4, 4], "run": {}})


def test_all_problems_are_reported_at_once():
    with pytest.raises(SceneError) as err:
        scene_from_dict(with_changes(MINIMAL, **{"fluid.angle": 190, "fluid.dt": 0, "fluid.densty": 1}))
    text = str(err.value)
    assert "3 problems" in text and "fluid.angle = 190" in text and "fluid.dt = 0" in text and "densty" in text


def test_a_scene_must_be_a_mapping():
    with pytest.raises(SceneError, match="must be a mapping"):
        scene_from_dict([1, 2, 3])


BODY_ERRORS = [
    ({"bodies.1.bz": 2}, "bodies[1].bz = 2 < bx = 3"),
    ({"bodies.0.bx": 0}, "bodies[0].bx = 0: must be > 0"),
    ({"bodies.0.bx": -3}, "bodies[0].bx = -3: must be > 0"),
    ({"bodies.0.bz": 0}, "bodies[0].bz = 0: must be > 0"),
    ({"bodies.0.orientation": [0, 0, 0]}, "bodies[0].orientation = [0, 0, 0]: the zero vector has no direction"),
    ({"bodies.0.radius": 3}, "unknown key 'bodies[0].radius'"),
    ({"bodies.0.position": [36, 3.5]}, "bodies[0].position = [36, 3.5]: must have 3 entries"),
    ({"bodies.1.position": [54, 3.5, float("nan")]}, "bodies[1].position[2] = nan: must be a finite number"),
    # outside [0, L): the upper end is open
    ({"bodies.0.position": [90, 3.5, 45]}, "bodies[0].position[0] = 90.0: outside the box, must lie in [0, Lx = 90)"),
    ({"bodies.0.position": [36, 3.5, -0.5]}, "bodies[0].position[2] = -0.5: outside the box, must lie in [0, Lz = 90)"),
    # tilted into y, e = (0, 1, 1)/sqrt2: half-height sqrt(9 + 27/2) = 4.74 > 3.5 - 0.05
    ({"bodies.0.orientation": [0, 1, 1]}, "bodies[0] does not fit between the walls: y = 3.5 with half-height sqrt((A^-1)_yy) = 4.74"),
    # e in the xz plane: half-height bx = 3, and 3.0 - 3 - 0.05 < 0
    ({"bodies.0.position": [36, 3.0, 45]}, "bodies[0] does not fit between the walls: y = 3.0 with half-height"),
    ({"box": [24, 7, 90]}, "bodies[0]: steric diameter 2 (bz + dv) + LJ range = 12.1122 exceeds half the box side Lx/2 = 12"),
    ({"box": [90, 7, 24]}, "bodies[1]: steric diameter 2 (bz + dv) + LJ range = 12.1122 exceeds half the box side Lz/2 = 12"),
]


@pytest.mark.parametrize("changes, message", BODY_ERRORS)
def test_bad_body_raises_naming_it(changes, message):
    with pytest.raises(SceneError) as err:
        scene_from_dict(with_changes(PAPER_PAIR, **changes))
    assert message in str(err.value)


def test_wall_fit_uses_the_safety_distance():
    """Axis along x: half-height bx = 3. y = 3.06 fits (3.06 - 3 - 0.05 > 0), y = 3.04 does not."""
    one_body = {
        "box": [90, 10, 90],
        "walls": "slit",
        "run": {"steps": 100},
        "bodies": [{"bz": 6, "bx": 3, "position": [36, 5, 45], "orientation": [1, 0, 0]}],
    }
    for y in (3.06, 10 - 3.06):
        quiet(with_changes(one_body, **{"bodies.0.position": [36, y, 45]}))
    for y in (3.04, 10 - 3.04):
        with pytest.raises(SceneError, match="does not fit between the walls"):
            scene_from_dict(with_changes(one_body, **{"bodies.0.position": [36, y, 45]}))


def test_wall_potential_without_walls_also_requires_the_fit():
    data = with_changes(PAPER_PAIR, walls="none", **{"steric.walls": True, "bodies.0.orientation": [0, 1, 1]})
    with pytest.raises(SceneError, match="does not fit between the walls"):
        scene_from_dict(data)
    # and with the potential off, y is periodic and too small for minimum image
    with pytest.raises(SceneError, match="periodic y direction"):
        scene_from_dict(with_changes(PAPER_PAIR, walls="none", **{"steric.walls": False}))
    quiet(with_changes(PAPER_PAIR, walls="none", **{"steric.walls": True}))


def test_force_along_y_in_a_slit_is_refused_as_the_engine_would():
    """The scene refuses what Simulation would refuse later with a plain traceback."""
    from engine.simulation import Simulation

    slit = with_changes(MINIMAL, walls="slit")
    with pytest.raises(SceneError, match=r"fluid.force = \[0.0, -0.5, 0.0\] with walls: slit: .*fluid.force\[1\] must be 0"):
        scene_from_dict(with_changes(slit, **{"fluid.force": [0, -0.5, 0]}))
    # what the check stands for: the engine refuses the same force when it gets past the scene
    valid = quiet(with_changes(slit, **{"fluid.force": [0.01, 0, 0.01]}))
    bypassed = dataclasses.replace(valid, fluid=dataclasses.replace(valid.fluid, force=(0.01, -0.5, 0.0)))
    with pytest.raises(ValueError, match="force along y"):
        Simulation(bypassed)
    # along y without walls: accepted (it warns that nothing balances it)
    assert any("accelerates" in m for m in warned(with_changes(MINIMAL, **{"fluid.force": [0, 0.01, 0]})))


def lone_body(box, bz=6.0, bx=3.0, **body):
    position = [n / 2 for n in box]
    return {"box": list(box), "run": {"steps": 100},
            "bodies": [{"bz": bz, "bx": bx, "B1": 0.05, "beta": 4, "position": position, **body}]}


def test_a_lone_body_needs_only_room_for_itself():
    """One body has no steric partner: the box need not be twice its steric diameter."""
    for box in ((24, 24, 24), (13, 13, 13), (13, 40, 40)):
        s = with_warnings_ignored(lone_body(box))
        assert len(s.bodies) == 1
    with_warnings_ignored(with_changes(lone_body((24, 7, 24)), walls="slit"))  # in the slit


@pytest.mark.parametrize("box, message", [
    ((12, 24, 24), "bodies[0]: steric diameter 2 (bz + dv) + LJ range = 12.1122 exceeds the box side Lx = 12 "
                   "in the periodic x direction (the body would meet its own periodic image)"),
    ((24, 24, 12), "exceeds the box side Lz = 12 in the periodic z direction (the body would meet its own"),
])
def test_a_lone_body_that_meets_its_own_image_is_refused(box, message):
    with pytest.raises(SceneError) as err:
        scene_from_dict(lone_body(box))
    assert message in str(err.value)


def test_a_lone_body_whose_ends_share_a_cell_is_refused():
    """bz = 6.8 in Lx = 14: the steric shape (13.71) fits, but 2 bz + 1 = 14.6 > 14, so a cell
    would hold both ends of the body, which the coupling's nearest image cannot tell apart."""
    with pytest.raises(SceneError, match=r"bodies\[0\]: diameter 2 bz \+ 1 cell = 14.6 exceeds the box side Lx = 14"):
        scene_from_dict(lone_body((14, 40, 40), bz=6.8))
    with_warnings_ignored(lone_body((15, 40, 40), bz=6.8))


def test_minimum_image_still_binds_pairs():
    two = lone_body((24, 24, 24))
    two["bodies"] = [dict(two["bodies"][0], position=[6, 12, 12]), dict(two["bodies"][0], position=[18, 12, 12])]
    with pytest.raises(SceneError) as err:
        scene_from_dict(two)
    text = str(err.value)
    assert "6 problems" in text  # both bodies, in x, y and z
    assert "bodies[0]: steric diameter 2 (bz + dv) + LJ range = 12.1122 exceeds half the box side Lx/2 = 12" in text
    assert "minimum image would break" in text
    # the pair's own reach counts: a sphere of radius 1 beside the bz = 6 body interacts within
    # 6.05 + 1.05 + LJ range = 7.11 < 12, so minimum image holds
    small = copy.deepcopy(two)
    small["bodies"][1].update(bz=1, bx=1)
    with_warnings_ignored(small)
    # bz = 6 and 5 in Lx = 22: 6.05 + 5.05 + 0.0122 = 11.11 > 11
    unequal = with_changes(two, box=[22, 40, 40], **{"bodies.1.bz": 5})
    with pytest.raises(SceneError) as err:
        scene_from_dict(unequal)
    text = str(err.value)
    assert "bodies[0] with bodies[1]: steric reach (bz + dv) of both + LJ range = 11.1122 exceeds half the box side Lx/2 = 11" in text
    assert "bodies[1] with bodies[0]: steric reach" in text


def with_warnings_ignored(data):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MPCWarning)
        return scene_from_dict(data)


# ------------------------------------------------------------------ many bodies


def random_bodies(n, box, rng):
    bodies = []
    for _ in range(n):
        bz = rng.uniform(0.3, 4.0)
        axis = rng.standard_normal(3)
        position = rng.uniform(0, 1, 3) * box
        # a few exactly on the faces, where the periodic images meet
        if rng.uniform() < 0.1:
            position[rng.integers(3)] = 0.0
        bodies.append(scene_module.Body(bz=bz, bx=bz * rng.uniform(0.3, 1.0), B1=0.0, beta=0.0,
                                        position=tuple(float(x) for x in position),
                                        orientation=scene_loading._unit_vector(axis)))
    return tuple(bodies)


@pytest.mark.parametrize("tree", [True, False], ids=["k-d tree", "all pairs"])
@pytest.mark.parametrize("walls, steric_walls", [("none", False), ("slit", True), ("none", True)])
def test_candidate_pairs_give_the_verdicts_of_every_pair(walls, steric_walls, tree, monkeypatch):
    """The candidates are exactly the pairs within bz_i + bz_j + 2 dv (minimum image where
    bodies see images), and the overlaps found are those of the check of every pair."""
    monkeypatch.setattr(scene_checks, "_TREE_FROM_BODIES", 2 if tree else 10**9)
    rng = np.random.default_rng(3)
    box = np.array([40, 16, 40])
    base = quiet(with_changes(MINIMAL, box=box.tolist(), walls=walls, **{"steric.walls": steric_walls}))
    scene = dataclasses.replace(base, bodies=random_bodies(200, box, rng))
    bodies, dv = scene.bodies, scene.steric.safety_distance
    # every pair: minimum image where bodies see images (x and z; y unless walls or the wall
    # potential keep them inside); _contact_function says "apart" unsolved beyond the bound
    centres = np.array([b.position for b in bodies])
    bz = np.array([b.bz for b in bodies])
    r = centres[None, :, :] - centres[:, None, :]
    periodic = [0, 2] if walls == "slit" or steric_walls else [0, 1, 2]
    r[:, :, periodic] -= box[periodic] * np.round(r[:, :, periodic] / box[periodic])
    within = np.linalg.norm(r, axis=2) <= bz[:, None] + bz[None, :] + 2 * dv
    near = [(i, j) for i, j in zip(*np.nonzero(np.triu(within, 1)))]
    overlapping = []
    for i, j in near:
        contact = scene_checks._contact_function(scene, bodies[i], bodies[j])
        if contact < 1.0:
            overlapping.append(f"bodies[{i}] and bodies[{j}] overlap: Perram-Wertheim contact function "
                               f"max F = {contact:.6g} < 1")
    assert scene_checks._candidate_pairs(scene).tolist() == [[int(i), int(j)] for i, j in near]
    found = scene_checks._overlap_problems(scene)
    assert [m.split(" for the steric")[0] for m in found] == overlapping
    assert 20 < len(overlapping) < len(near)  # some overlaps, and near pairs that are apart


def lattice_of_spheres(n, radius=3.0, spacing=10.0, seed=1):
    """n spheres, one per lattice site with a jitter that keeps them apart, in a periodic box."""
    side = math.ceil(n ** (1 / 3))
    rng = np.random.default_rng(seed)
    sites = np.stack(np.unravel_index(np.arange(n), (side,) * 3), axis=1)
    jitter = (spacing - 2 * (radius + 0.05) - 0.1) / 2
    centres = (sites + 0.5) * spacing + rng.uniform(-jitter, jitter, (n, 3))
    return {"box": [int(side * spacing)] * 3, "run": {"steps": 100},
            "bodies": [{"bz": radius, "bx": radius, "position": c.tolist()} for c in centres]}


def test_the_body_cap_is_the_engines_and_is_enforced():
    """The ghost particles' random-number counters hold MAX_BODIES bodies (engine.coupling)."""
    from engine.coupling import MAX_BODIES

    assert scene_schema()["properties"]["bodies"]["maxItems"] == MAX_BODIES
    at_cap = lattice_of_spheres(MAX_BODIES)
    assert len(quiet(at_cap).bodies) == MAX_BODIES  # also: thousands of bodies are checked quickly
    over = {**at_cap, "bodies": at_cap["bodies"] + at_cap["bodies"][-1:]}
    with pytest.raises(SceneError) as err:
        scene_from_dict(over)
    assert str(err.value) == f"bodies has {MAX_BODIES + 1} entries: at most {MAX_BODIES} allowed"


# ------------------------------------------------------------------ overlap (Perram-Wertheim)


def spheres(x1, x2, radius=3.0, box=(60, 60, 60)):
    return {
        "box": list(box),
        "run": {"steps": 100},
        "bodies": [
            {"bz": radius, "bx": radius, "position": [x1, 30, 30]},
            {"bz": radius, "bx": radius, "position": [x2, 30, 30]},
        ],
    }


def test_overlap_of_spheres_at_the_exact_contact_distance():
    """Steric spheres of radius R + dv touch at a centre distance 2 (R + dv) = 6.1."""
    quiet(spheres(20, 26.1 + 1e-6))
    with pytest.raises(SceneError, match=r"bodies\[0\] and bodies\[1\] overlap"):
        scene_from_dict(spheres(20, 26.1 - 1e-6))


@pytest.mark.parametrize("axis, contact", [(0, 2 * 3.05), (2, 2 * 6.05)])
def test_overlap_of_parallel_spheroids(axis, contact):
    """Parallel equal spheroids (axis z) touch side by side at 2 (bx + dv), end to end at 2 (bz + dv)."""
    def pair(distance):
        second = [30.0, 30.0, 30.0]
        second[axis] += distance
        return {
            "box": [60, 60, 60],
            "run": {"steps": 100},
            "bodies": [
                {"bz": 6, "bx": 3, "position": [30, 30, 30]},
                {"bz": 6, "bx": 3, "position": second},
            ],
        }

    quiet(pair(contact + 1e-5))
    with pytest.raises(SceneError, match="overlap"):
        scene_from_dict(pair(contact - 1e-5))


def test_crossed_spheroids_overlap_where_the_geometry_says():
    """Body 1 along z at the origin, body 2 along x at distance d along x: contact at d = (6 + 3) + 2 dv."""
    def pair(d):
        return {
            "box": [60, 60, 60],
            "run": {"steps": 100},
            "bodies": [
                {"bz": 6, "bx": 3, "position": [20, 30, 30], "orientation": [0, 0, 1]},
                {"bz": 6, "bx": 3, "position": [20 + d, 30, 30], "orientation": [1, 0, 0]},
            ],
        }

    quiet(pair(9.1 + 1e-5))
    with pytest.raises(SceneError, match="overlap"):
        scene_from_dict(pair(9.1 - 1e-5))


def test_overlap_through_the_periodic_boundary():
    with pytest.raises(SceneError, match="overlap"):
        scene_from_dict(spheres(1.0, 58.0))  # image distance 3 < 6.1
    quiet(spheres(3.2, 57.0))  # image distance 6.2 > 6.1: apart


# ------------------------------------------------------------------ reading YAML


def test_yaml_nan_is_rejected(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text("box: [10, 10, 10]\nrun: {steps: 10, sample_every: 10}\nfluid: {kT: .nan}\n")
    with pytest.raises(SceneError, match=r"fluid.kT = nan: must be a finite number"):
        load_scene(path)


def test_duplicate_yaml_key_is_an_error(tmp_path):
    path = tmp_path / "dup.yaml"
    path.write_text("box: [10, 10, 10]\nrun: {steps: 10, sample_every: 10}\nfluid:\n  dt: 0.02\n  dt: 0.05\n")
    with pytest.raises(SceneError, match=r"dup.yaml: duplicate key 'dt' \(line 5\)"):
        load_scene(path)


def test_yaml_syntax_error_and_missing_file_name_the_file(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("box: [10, 10\n")
    with pytest.raises(SceneError, match="bad.yaml: not valid YAML"):
        load_scene(bad)
    with pytest.raises(SceneError, match="nothere.yaml: cannot read scene file"):
        load_scene(tmp_path / "nothere.yaml")
    with pytest.raises(SceneError, match=r"bad2.yaml: fluid.angle = 190"):
        (tmp_path / "bad2.yaml").write_text("box: [4, 4, 4]\nrun: {steps: 100}\nfluid: {angle: 190}\n")
        load_scene(tmp_path / "bad2.yaml")


def test_yaml_anchors_and_aliases_still_work(tmp_path):
    path = tmp_path / "anchors.yaml"
    path.write_text(
        "box: [90, 7, 90]\nwalls: slit\nrun: {steps: 1000}\n"
        "bodies:\n"
        "  - &puller {bz: 6, bx: 3, B1: 0.05, beta: 4, position: &centre [36, 3.5, 45], orientation: [1, 0, 1]}\n"
        "  - <<: *puller\n    position: [54, 3.5, 45]\n    orientation: [-1, 0, 1]\n"
        "fluid: {force: &no_force [0, 0, 0]}\n"
    )
    s = load_scene(path)
    assert s == quiet(PAPER_PAIR) and s.bodies[0].position == (36.0, 3.5, 45.0)


def test_yaml_alias_bomb_is_refused_at_once(tmp_path):
    """Levels of ten aliases each: a few hundred bytes stand for 10^levels values ("billion laughs")."""
    def laughs(levels):
        lines = ["box: [10, 10, 10]", "run: {steps: 100}", "a0: &a0 [lol, lol, lol, lol, lol, lol, lol, lol, lol, lol]"]
        lines += [f"a{k}: &a{k} [" + ", ".join([f"*a{k - 1}"] * 10) + "]" for k in range(1, levels)]
        path = tmp_path / f"laughs{levels}.yaml"
        path.write_text("\n".join(lines) + "\n")
        return path

    # 10^6 first (without the bound it would be built, slowly, and refused for its unknown keys),
    # then 10^9, which without the bound would never finish
    for levels, digits in ((6, 7), (9, 10)):
        start = time.perf_counter()
        with pytest.raises(SceneError, match=rf"laughs{levels}.yaml: aliases expand the document to \d{{{digits}}} "
                                             r"values, more than any scene can hold"):
            load_scene(laughs(levels))
        assert time.perf_counter() - start < 1.0


def test_yaml_alias_to_itself_and_deep_nesting_are_refused(tmp_path):
    path = tmp_path / "loop.yaml"
    path.write_text("box: [10, 10, 10]\nrun: {steps: 100}\nbodies: &b [*b]\n")
    with pytest.raises(SceneError, match=r"loop.yaml: line 3: the value anchored here contains an alias to itself"):
        load_scene(path)
    deep = tmp_path / "deep.yaml"
    levels = sys.getrecursionlimit()  # the composer recurses at least once a level
    deep.write_text("box: " + "[" * levels + "]" * levels + "\nrun: {steps: 100}\n")
    with pytest.raises(SceneError, match=r"deep.yaml: not a scene: lists or mappings nested too deeply"):
        load_scene(deep)


def test_alias_bound_admits_the_largest_valid_scene():
    """Every key written out, MAX_BODIES bodies: still under the bound on expanded values."""
    def values(node):  # what the YAML composer makes nodes of: keys, values and containers
        if isinstance(node, dict):
            return 1 + sum(1 + values(v) for v in node.values())
        if isinstance(node, list):
            return 1 + sum(values(v) for v in node)
        return 1

    largest = quiet(with_changes(PAPER_PAIR, **{"fluid.kolmogorov": {"amplitude": 0.01}, "walls": "none",
                                                "box": [90, 40, 90]})).to_dict()
    largest["bodies"] = largest["bodies"][:1] * scene_schema()["properties"]["bodies"]["maxItems"]
    assert values(largest) <= scene_loading._max_yaml_values()


def test_non_utf8_scene_file_names_the_file(tmp_path):
    path = tmp_path / "latin1.yaml"
    path.write_bytes(b"box: [10, 10, 10]\nrun: {steps: 100}\n# caf\xe9\n")
    with pytest.raises(SceneError, match=r"latin1.yaml: not UTF-8 text: byte 0xe9 at line 3, column 6"):
        load_scene(path)
    # UTF-8 is read as UTF-8 whatever the locale
    good = tmp_path / "utf8.yaml"
    good.write_bytes("box: [10, 10, 10]  # \u03b8, \u00e9\nrun: {steps: 100}\n".encode())
    assert load_scene(good) == quiet(MINIMAL)


# ------------------------------------------------------------------ warnings


def warned(data) -> list[str]:
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        scene_from_dict(data)
    assert all(issubclass(w.category, MPCWarning) for w in caught)
    return [str(w.message) for w in caught]


def test_paper_scenes_do_not_warn():
    assert warned(PAPER_PAIR) == []
    assert warned(MINIMAL) == []


WARNINGS = [
    (MINIMAL, {"fluid.density": 2.5}, ["fluid.density = 2.5 < 3", "ill-conditioned", "near singular"]),
    (MINIMAL, {"fluid.dt": 1.5}, ["mean free path dt*sqrt(kT) = 1.5 > 1 cell"]),
    (MINIMAL, {"fluid.dt": 0.5, "fluid.kT": 9.0}, ["mean free path dt*sqrt(kT) = 1.5 > 1 cell"]),
    (MINIMAL, {"fluid.force": [0.01, 0, 0]}, ["walls: none", "accelerates without bound"]),
    (PAPER_PAIR, {"fluid.thermostat": "none"}, ["thermostat none with 2 bodies", "heats up"]),
    (PAPER_PAIR, {"steric.walls": False}, ["nothing keeps the bodies from entering the walls"]),
    (PAPER_PAIR, {"bodies.1.bx": 2.5}, ["bodies[1].bx = 2.5 < 3 cells", "too few cells"]),
    # Re = 10 * 0.826 B1 * 6 / 17.8 = 2.79 B1: B1 = 0.2 gives 0.557 > 0.5
    (PAPER_PAIR, {"bodies.0.B1": 0.2}, ["bodies[0]: Reynolds number rho U0 bz / eta = 0.557 > 0.5"]),
]


@pytest.mark.parametrize("base, changes, fragments", WARNINGS)
def test_warnings_say_why_and_name_the_number(base, changes, fragments):
    messages = warned(with_changes(base, **changes))
    assert len(messages) == 1, messages
    for fragment in fragments:
        assert fragment in messages[0]


def test_density_warning_is_specific_to_srd_plus_a():
    assert warned(with_changes(MINIMAL, **{"fluid.density": 2.5, "fluid.collision": "srd"})) == []


def test_reynolds_threshold_uses_plain_srd_viscosity_for_srd():
    """For srd, eta = 41.17: B1 = 0.2 gives Re = 0.241 (no warning), B1 = 0.5 gives 0.602."""
    base = with_changes(PAPER_PAIR, **{"fluid.collision": "srd"})

    def reynolds_warnings(scene):  # srd with bodies also warns about angular momentum (regimes.py)
        return [m for m in warned(scene) if "Reynolds" in m]

    assert reynolds_warnings(with_changes(base, **{"bodies.0.B1": 0.2})) == []
    (message,) = reynolds_warnings(with_changes(base, **{"bodies.0.B1": 0.5}))
    assert "= 0.602 > 0.5" in message


# ------------------------------------------------------------------ the private rough estimates


def test_plain_srd_viscosity_matches_the_quoted_values():
    """Plain-SRD formula (docs/theory.md): 41.17 at (10, 130 deg, 0.02); 3.96 at (5, 130 deg, 0.1)."""
    def fluid(density, dt):
        return quiet(with_changes(MINIMAL, **{"fluid.density": density, "fluid.dt": dt})).fluid

    assert regimes.srd_viscosity(fluid(10, 0.02)) == pytest.approx(41.17, abs=0.005)
    assert regimes.srd_viscosity(fluid(5, 0.1)) == pytest.approx(3.96, abs=0.005)
    assert regimes._rough_viscosity(fluid(10, 0.02)) == pytest.approx(17.8, abs=0.005)


@pytest.mark.parametrize("e", [0.0, 1e-8, 1e-3, 0.1, 0.2999, 0.3, 0.5, 0.866, 0.99, 0.999999])
def test_the_reynolds_warning_uses_keller_wu_to_high_precision(e):
    """The warning's U0 is analysis.theory's (Eq. 29), against 60 digits of mpmath."""
    if e == 0.0:
        exact = mpmath.mpf(2) / 3
    else:
        with mpmath.workdps(60):
            tau0 = 1 / mpmath.mpf(e)
            exact = tau0 * (tau0 - (tau0**2 - 1) * mpmath.acoth(tau0))
    bz = 6.0
    bx = bz * math.sqrt(1.0 - e * e)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MPCWarning)  # thin needles warn about their resolution
        scene = scene_from_dict({"box": [40, 40, 40], "run": {"steps": 10, "sample_every": 10},
                                 "bodies": [{"bz": bz, "bx": bx, "B1": 0.05, "position": [20, 20, 20]}]})
    body = scene.bodies[0]
    expected = scene.fluid.density * abs(body.B1) * float(exact) * bz / regimes._rough_viscosity(scene.fluid)
    assert regimes._reynolds(scene, body) == pytest.approx(expected, rel=1e-12)


# ------------------------------------------------------------------ the example scenes


@pytest.mark.parametrize("path", SCENES, ids=[p.name for p in SCENES])
def test_every_example_scene_is_valid(path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MPCWarning)
        s = load_scene(path)
        assert scene_from_dict(yaml.safe_load(s.to_yaml())) == s


@pytest.mark.parametrize("name", OWN_EXAMPLES)
def test_own_examples_exist_and_do_not_warn(name):
    with warnings.catch_warnings():
        warnings.simplefilter("error", MPCWarning)
        s = load_scene(REPO / "config" / "scenes" / name)
    assert s.run.steps >= s.run.sample_every


def test_example_scenes_are_what_their_names_say():
    load = lambda name: load_scene(REPO / "config" / "scenes" / name)  # noqa: E731
    assert not load("periodic_box.yaml").has_walls and load("periodic_box.yaml").fluid.collision == "srd+a"
    slit = load("slit_poiseuille.yaml")
    assert slit.has_walls and slit.fluid.force[0] > 0 and slit.fluid.force[1:] == (0.0, 0.0)
    (passive,) = load("passive_spheroid.yaml").bodies
    assert (passive.bz, passive.bx, passive.is_squirmer) == (6.0, 3.0, False)
    (swimmer,) = load("squirmer.yaml").bodies
    assert (swimmer.B1, swimmer.beta) == (0.05, 0.0)


def test_schema_defaults_match_the_docs():
    """docs/scene.md has a table row per key whose default cell is the schema's default."""
    rows = {}
    for line in (REPO / "docs" / "scene.md").read_text().splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 4 and cells[0].startswith("`") and cells[0].endswith("`"):
            rows[cells[0].strip("`")] = cells[1]
    sections = {"": (), "fluid.": ("fluid",), "run.": ("run",), "run.flow_field.": ("run", "flow_field"),
                "steric.": ("steric",), "bodies[i].": ("body",)}
    checked = 0
    for prefix, where in sections.items():
        properties = scene_loading._defaults(*where)
        for key, default in properties.items():
            if isinstance(default, dict) or (prefix == "" and key == "bodies"):
                continue  # whole sections
            cell = rows[prefix + key]
            assert cell.startswith("`") and yaml.safe_load(cell.strip("`")) == default, (prefix + key, cell)
            checked += 1
    assert checked == 20
    assert rows["box"] == rows["run.steps"] == rows["bodies[i].bz"] == "required"
