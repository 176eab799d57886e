"""Known-bad regimes: the scenes a method handles poorly, and the warnings that say why.

Each check takes a validated Scene and returns messages that name the offending number;
`engine.scene` issues them as MPCWarning before any work starts. Thresholds come from
measurements (docs/stability.md), not from taste; each is covered by a test.
"""

from __future__ import annotations


def regime_warnings(scene) -> list[str]:
    """Messages for every known-bad regime the scene is in (empty: none)."""
    out = []
    out += _plain_srd_with_bodies(scene)
    return out


def _plain_srd_with_bodies(scene) -> list[str]:
    # Plain SRD does not conserve angular momentum: the fluid exerts a spurious torque on
    # a rotating body and its rotational friction is wrong (Goetze, Noguchi & Gompper,
    # PRE 76, 046705 (2007)); the paper uses SRD+a for this reason.
    if scene.has_bodies and scene.fluid.collision == "srd":
        return [f"fluid.collision = srd with {len(scene.bodies)} bodies: plain SRD does not conserve "
                "angular momentum, so the torques on the bodies and their rotational friction are "
                "wrong; use srd+a (as the paper does)"]
    return []
