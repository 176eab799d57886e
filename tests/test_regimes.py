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
