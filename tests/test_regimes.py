"""Warnings for known-bad regimes (engine/regimes.py), each at its threshold."""

import warnings
from pathlib import Path

import yaml
import pytest

from engine.scene import MPCWarning, scene_from_dict


def _messages(d):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        scene_from_dict(d)
    return [str(w.message) for w in caught if issubclass(w.category, MPCWarning)]


@pytest.fixture
def squirmer_scene():
    with open(Path(__file__).parents[1] / "config" / "scenes" / "squirmer.yaml") as f:
        return yaml.safe_load(f)


def test_plain_srd_with_bodies_warns(squirmer_scene):
    squirmer_scene["fluid"]["collision"] = "srd"
    assert any("fluid.collision = srd with 1 bodies" in m for m in _messages(squirmer_scene))


def test_srd_plus_a_with_bodies_does_not_warn_about_angular_momentum(squirmer_scene):
    squirmer_scene["fluid"]["collision"] = "srd+a"
    assert not any("angular momentum" in m for m in _messages(squirmer_scene))


# ------------------------------------------------------------ surface Mach number


def _squirmer(scene, B1, beta=0.0):
    scene["bodies"][0]["B1"] = B1
    scene["bodies"][0]["beta"] = beta
    return scene


def test_max_surface_speed_against_closed_forms():
    from engine.regimes import max_surface_speed
    from engine.scene import Body

    def body(bz, bx, B1, beta):
        return Body(bz=bz, bx=bx, B1=B1, beta=beta, position=(0, 0, 0), orientation=(0, 0, 1))

    # beta = 0: |u_sq| = B1 at the equator and less elsewhere, for any aspect ratio
    assert max_surface_speed(body(6, 3, 0.05, 0.0)) == pytest.approx(0.05, rel=1e-12)
    assert max_surface_speed(body(3, 3, -0.2, 0.0)) == pytest.approx(0.2, rel=1e-12)
    # sphere, beta = 3: max of sin t (1 + 3 cos t) at cos t = (sqrt(73) - 1)/12
    c = (73**0.5 - 1) / 12
    assert max_surface_speed(body(3, 3, 1.0, 3.0)) == pytest.approx((1 - c * c) ** 0.5 * (1 + 3 * c), rel=1e-6)


def test_mach_warning_at_its_threshold(squirmer_scene):
    from engine.regimes import MACH_MAX, sound_speed

    b1_star = MACH_MAX * sound_speed(1.0)  # beta = 0: max |u_sq| = B1
    assert not any("Mach" in m for m in _messages(_squirmer(squirmer_scene, 0.98 * b1_star)))
    (message,) = [m for m in _messages(_squirmer(squirmer_scene, 1.02 * b1_star)) if "Mach" in m]
    assert f"bodies[0]: surface Mach number max|u_sq| / sqrt(5kT/3) = {1.02 * MACH_MAX:.3g} > {MACH_MAX:g}" in message


def test_paper_squirmer_is_far_below_the_mach_threshold(squirmer_scene):
    # B1 = 0.05 (Ma = 0.039) and the paper's strongest pusher/puller, beta = -4 / +4
    for beta in (-4.0, 0.0, 4.0):
        assert not any("Mach" in m for m in _messages(_squirmer(squirmer_scene, 0.05, beta)))


# ------------------------------------------------------------ Schmidt number


def _fluid(dt, collision="srd", density=10.0, angle=130.0):
    return {"box": [8, 8, 8], "fluid": {"density": density, "collision": collision, "angle": angle, "dt": dt},
            "run": {"steps": 100}}


def test_schmidt_number_at_the_papers_parameters():
    """eta = 41.17 and D = 0.0103 (docs/theory.md): plain-SRD Sc = 400 at rho 10, 130°, h 0.02."""
    from engine.regimes import schmidt_number
    from engine.scene import scene_from_dict

    assert schmidt_number(scene_from_dict(_fluid(0.02)).fluid) == pytest.approx(41.17 / (10 * 0.01029), rel=2e-3)


def _threshold_dt(collision):
    """The time step at which the scene's Schmidt estimate equals SCHMIDT_MIN (it falls with dt)."""
    from scipy.optimize import brentq

    from engine.regimes import SCHMIDT_MIN, schmidt_number
    from engine.scene import scene_from_dict

    return brentq(lambda dt: schmidt_number(scene_from_dict(_fluid(dt, collision)).fluid) - SCHMIDT_MIN, 0.02, 1.0)


@pytest.mark.parametrize("collision", ["srd", "srd+a"])
def test_schmidt_warning_at_its_threshold(collision):
    from engine.regimes import SCHMIDT_MIN

    dt = _threshold_dt(collision)
    assert not any("Schmidt" in m for m in _messages(_fluid(0.98 * dt, collision)))
    (message,) = [m for m in _messages(_fluid(1.02 * dt, collision)) if "Schmidt" in m]
    assert "Schmidt number" in message and f"< {SCHMIDT_MIN:g}" in message and "gas-like" in message


def test_schmidt_warning_leaves_long_free_paths_to_the_mean_free_path_warning():
    messages = _messages(_fluid(1.5))
    assert any("mean free path" in m for m in messages)
    assert not any("Schmidt" in m for m in messages)


def test_papers_fluid_does_not_warn_about_schmidt():
    for collision in ("srd", "srd+a"):
        assert not any("Schmidt" in m for m in _messages(_fluid(0.02, collision)))


# ------------------------------------------------------------ theory accuracy for needles


def _needle(aspect):
    """A passive needle of bz = 12 in a box where it fits, with the aspect ratio bz/bx."""
    return {"box": [64, 64, 64], "fluid": {"density": 10, "collision": "srd+a", "angle": 130, "dt": 0.02},
            "run": {"steps": 10, "sample_every": 10},
            "bodies": [{"bz": 12.0, "bx": 12.0 / aspect, "B1": 0.0, "beta": 0.0, "position": [32, 32, 32],
                        "orientation": [0, 0, 1]}]}


def test_one_minus_eccentricity_is_accurate_for_needles():
    from engine.regimes import one_minus_eccentricity
    from engine.scene import Body

    import mpmath as mp

    for aspect in (2.0, 1e3, 1e6):
        body = Body(bz=12.0, bx=12.0 / aspect, B1=0, beta=0, position=(0, 0, 0), orientation=(0, 0, 1))
        with mp.workdps(40):
            exact = 1 - mp.sqrt(1 - (mp.mpf(body.bx) / body.bz) ** 2)
        assert one_minus_eccentricity(body) == pytest.approx(float(exact), rel=1e-14)


def test_needle_theory_warning_at_its_threshold():
    from engine.regimes import THEORY_ONE_MINUS_E_MIN

    aspect_star = 1.0 / (2.0 * THEORY_ONE_MINUS_E_MIN) ** 0.5  # 1 - e ~ (bx/bz)^2 / 2
    assert not any("analysis.theory" in m for m in _messages(_needle(0.98 * aspect_star)))
    (message,) = [m for m in _messages(_needle(1.02 * aspect_star)) if "analysis.theory" in m]
    assert message.startswith("bodies[0]: 1 - e = ") and f"< {THEORY_ONE_MINUS_E_MIN:g}" in message


def test_papers_shapes_do_not_warn_about_theory_accuracy(squirmer_scene):
    for bx in (1.0, 2.0, 3.0, 6.0):  # bz/bx = 6 ... 1
        squirmer_scene["bodies"][0]["bx"] = bx
        assert not any("analysis.theory" in m for m in _messages(squirmer_scene))


# ------------------------------------------------------------ periodic box around a swimmer


def _swimmer_in_box(squirmer_scene, side, B1=0.05, walls="none"):
    scene = {**squirmer_scene, "box": [side, side, side], "walls": walls}
    scene["bodies"] = [{**squirmer_scene["bodies"][0], "B1": B1, "position": [side / 2] * 3}]
    return scene


def test_small_periodic_box_warning_at_its_threshold(squirmer_scene):
    from engine.regimes import SWIMMER_BOX_MIN_OVER_BZ

    bz = squirmer_scene["bodies"][0]["bz"]
    at = int(SWIMMER_BOX_MIN_OVER_BZ * bz)  # 36 for bz = 6
    assert not any("periodic box" in m for m in _messages(_swimmer_in_box(squirmer_scene, at)))
    (message,) = [m for m in _messages(_swimmer_in_box(squirmer_scene, at - 1)) if "periodic box" in m]
    assert message.startswith(f"periodic box of (volume)^(1/3) = {at - 1} = {(at - 1) / bz:.3g} bz "
                              f"< {SWIMMER_BOX_MIN_OVER_BZ:g} bz")
    assert "5.6 % below U0" in message
    # a flat box is judged by its volume: 30 x 30 x 48 has the volume of a cube of 35.1
    flat = _swimmer_in_box(squirmer_scene, 30)
    flat["box"] = [30, 30, 48]
    assert any("periodic box" in m for m in _messages(flat))
    flat["box"] = [30, 30, 52]  # a cube of 36.04
    assert not any("periodic box" in m for m in _messages(flat))


def test_small_box_warning_is_for_swimmers_in_periodic_boxes_only(squirmer_scene):
    # a passive body was not measured, and a slit's walls set its own finite-size effects
    assert not any("periodic box" in m for m in _messages(_swimmer_in_box(squirmer_scene, 30, B1=0.0)))
    slit = _swimmer_in_box(squirmer_scene, 30, walls="slit")
    slit["box"] = [30, 12, 30]
    slit["bodies"][0]["position"] = [15, 6, 15]
    slit["bodies"][0]["orientation"] = [1, 0, 0]
    assert not any("periodic box" in m for m in _messages(slit))


@pytest.mark.parametrize("walls, warned", [("slit", True), ("none", False)])
def test_densities_beyond_the_poisson_inversion_warn_where_ghosts_are_drawn(walls, warned):
    """Ghost counts (walls, bodies) come from a Poisson inversion that starts at exp(-mean):
    past engine.rng.POISSON_MEAN_MAX the scene warns; a periodic fluid draws no ghosts."""
    d = {"box": [4, 4, 4], "walls": walls, "fluid": {"density": 800},
         "run": {"steps": 1, "sample_every": 1}}
    assert any("Poisson" in m for m in _messages(d)) == warned
    d["fluid"]["density"] = 600
    assert not any("Poisson" in m for m in _messages(d))
