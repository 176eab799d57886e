"""Known-bad regimes: the scenes a method handles poorly, and the warnings that say why.

Each check takes a validated Scene and returns messages that name the offending number;
`engine.scene_loading` issues them (with `scene_warnings`, at the end of this file) as
MPCWarning before any work starts. Thresholds come from
measurements (docs/records/stability.md, studies/stability_*.py), not from taste; each is covered
by a test just below and just above it (tests/test_regimes.py).

The formulas the checks need (sound speed, surface and swimming speed, plain-SRD transport
coefficients) are analysis.theory's, the one copy of each, imported on first use (numba
makes that package slow to import); the engine imports nothing else of the analysis
(tests/test_import_graph.py). Units: MPC units, m = a = 1.
"""

from __future__ import annotations

import dataclasses
import json
import math

from .rng import POISSON_MEAN_MAX

# Surface Mach number max|u_sq|/c above which the measured swim speed of a neutral spherical
# squirmer leaves its low-speed value by more than 5 % (studies/stability_mach.py: +5 % at
# Ma = 1.64 for R = 3 and 1.82 for R = 2, i.e. at Re = 2.4 and 1.8: Ma, not Re, sets it).
MACH_MAX = 1.6
# Schmidt number eta/(rho D) below which the fluid is gas-like: plain SRD's self-diffusion then
# exceeds its molecular-chaos value by less than 5 %, i.e. the hydrodynamic (collective) part
# of the particles' motion has gone (measured 5 % at Sc = 1.9; studies/stability_timestep.py).
SCHMIDT_MIN = 2.0
# SRD+a has no closed forms for eta and D; its measured Sc over the plain-SRD formula value at
# the same parameters is 0.25 at dt = 0.02 and 0.43 at dt = 0.2, where SRD+a crosses SCHMIDT_MIN
# (density 10, 130 degrees). The factor at the crossing puts the warning where it was measured.
SRDA_SCHMIDT_FACTOR = 0.43
# 1 − e below which analysis.theory's flow field (the comparison the engine's bodies are judged
# by) carries a relative error > 1e-10 in double precision: measured ≈ 3.4e-17/(1 − e) against
# mpmath, i.e. 1e-10 at 1 − e = 3.4e-7, bz/bx ≈ 1200 (studies/stability_theory.py). Towards the
# sphere (e → 0) and for the coefficients (U0, friction) it stays at rounding level.
THEORY_ONE_MINUS_E_MIN = 3.4e-7
# Side of a periodic box, in bz of its largest swimmer, below which the swimmer's lab-frame
# speed is more than a few per cent below Eq. 29: measured 5.6 ± 1.0 % low at L = 4.125 bz for
# every bx from 2 to 6, and 2.7 ± 1.8 % low at 6 bz (bz/bx = 2, SRD+a; docs/records/speed_accuracy.md,
# medium and swim_box grids). Part is the backflow of a box that conserves momentum (the
# body's volume fraction V/L³, 1.5 % at 4.125 bz), the rest the periodic images.
SWIMMER_BOX_MIN_OVER_BZ = 6.0


def regime_warnings(scene) -> list[str]:
    """Messages for every known-bad regime the scene is in (empty: none)."""
    out = []
    out += _plain_srd_with_bodies(scene)
    out += _surface_mach_number(scene)
    out += _schmidt_number(scene)
    out += _needle_theory_accuracy(scene)
    out += _periodic_box_slows_swimmers(scene)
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


# --- Mach number of the squirming surface ------------------------------------------------


def _theory():
    import analysis.theory  # the one copy of each formula (docstring above)

    return analysis.theory


def sound_speed(kT: float) -> float:
    """Adiabatic sound speed of the MPC ideal gas, sqrt(5 kT / 3 m), m = 1."""
    return _theory().sound_speed(kT)


def max_surface_speed(body) -> float:
    """max over the surface of |u_sq| (Eq. 12) of a scene's body (analysis.theory)."""
    return _theory().max_surface_speed(body.bz, body.bx, body.B1, body.beta)


def _surface_mach_number(scene) -> list[str]:
    # The MPC fluid is compressible: its density responds to pressure with c^2 = 5kT/3. The
    # theory is incompressible Stokes flow; the measured swim speed stays within 5 % of its
    # low-speed value up to MACH_MAX and then rises (docs/records/stability.md, "Mach number").
    out = []
    c = sound_speed(scene.fluid.kT)
    for i, body in enumerate(scene.bodies):
        if body.is_squirmer:
            mach = max_surface_speed(body) / c
            if mach > MACH_MAX:
                out.append(
                    f"bodies[{i}]: surface Mach number max|u_sq| / sqrt(5kT/3) = {mach:.3g} > {MACH_MAX:g}: "
                    "the squirming surface moves faster than the fluid can relax its density "
                    "(compressible), so the swim speed exceeds the incompressible theory by more "
                    "than 5 % (measured for a neutral sphere, docs/records/stability.md)")
    return out


# --- Schmidt number of the fluid ---------------------------------------------------------


def srd_viscosity(fluid) -> float:
    """Plain-SRD shear viscosity, kinetic + collisional (Kikuchi et al. 2003), of a scene's fluid."""
    return float(_theory().srd_viscosity(fluid.density, fluid.angle, fluid.dt, fluid.kT))


def srd_self_diffusion(fluid) -> float:
    """Self-diffusion of plain SRD under molecular chaos, of a scene's fluid."""
    return float(_theory().srd_self_diffusion(fluid.density, fluid.angle, fluid.dt, fluid.kT))


def schmidt_number(fluid) -> float:
    """Sc = eta / (rho D): the plain-SRD formulas; for srd+a times SRDA_SCHMIDT_FACTOR (rough)."""
    sc = srd_viscosity(fluid) / (fluid.density * srd_self_diffusion(fluid))
    return sc * SRDA_SCHMIDT_FACTOR if fluid.collision == "srd+a" else sc


def _schmidt_number(scene) -> list[str]:
    # Sc is the ratio of momentum to mass diffusion. For Sc of order one momentum spreads no
    # faster than the particles themselves: the fluid is gas-like ("particle regime",
    # Ripoll et al., PRE 72, 016701 (2005)), hydrodynamic interactions are not established
    # before the particles carrying them have moved away.
    if scene.fluid.mean_free_path > 1.0:
        return []  # scene_warnings already warns about the mean free path, the stronger cause
    sc = schmidt_number(scene.fluid)
    if sc < SCHMIDT_MIN:
        rough = " (rough estimate for srd+a)" if scene.fluid.collision == "srd+a" else ""
        return [f"fluid: Schmidt number eta/(rho D) = {sc:.3g}{rough} < {SCHMIDT_MIN:g} (dt = {scene.fluid.dt}, "
                f"density = {scene.fluid.density}, angle = {scene.fluid.angle}): momentum diffuses hardly "
                "faster than the particles, the fluid is gas-like rather than liquid-like and "
                "hydrodynamic interactions are weak; use a smaller dt (docs/records/stability.md)"]
    return []


# --- accuracy of the analytic theory for needles ------------------------------------------


def one_minus_eccentricity(body) -> float:
    """1 − e = q²/(1 + √(1 − q²)), q = bx/bz: free of the cancellation of 1 − e for needles."""
    q2 = (body.bx / body.bz) ** 2
    return q2 / (1.0 + math.sqrt(1.0 - q2))


def _needle_theory_accuracy(scene) -> list[str]:
    # Near the surface of a needle the theory's reduced functions need 1 − w with w ≈ e², and
    # rounding w costs a relative eps/(1 − e) there (docs/records/stability.md, "Theory near e -> 0, 1").
    out = []
    for i, body in enumerate(scene.bodies):
        one_minus_e = one_minus_eccentricity(body)
        if one_minus_e < THEORY_ONE_MINUS_E_MIN:
            out.append(
                f"bodies[{i}]: 1 - e = {one_minus_e:.3g} < {THEORY_ONE_MINUS_E_MIN:g} (bz/bx = {body.bz / body.bx:.4g}): "
                "the analytic flow field of analysis.theory (Eq. 26) is accurate only to "
                f"~{3.4e-17 / one_minus_e:.1g} relative for so slender a needle (rounding near the "
                "surface, docs/records/stability.md)")
    return out


# --- finite periodic box around a swimmer --------------------------------------------------


def _periodic_box_slows_swimmers(scene) -> list[str]:
    # Only the fully periodic box was measured; a slit's walls dominate its own finite-size effects.
    swimmers = [body for body in scene.bodies if body.is_squirmer]
    if scene.has_walls or not swimmers:
        return []
    # Both parts scale with the body's volume over the box's (the backflow exactly, the images'
    # leading source-dipole term as well), so a box is judged by its volume's cube root: a cube
    # of side L (where it was measured) by L itself.
    bz = max(body.bz for body in swimmers)
    side = math.prod(scene.box) ** (1.0 / 3.0)
    if side >= SWIMMER_BOX_MIN_OVER_BZ * bz * (1.0 - 1e-12):
        return []
    return [f"periodic box of (volume)^(1/3) = {side:.4g} = {side / bz:.3g} bz < {SWIMMER_BOX_MIN_OVER_BZ:g} bz "
            f"of the largest swimmer (bz = {bz:g}): its swimming speed is low, measured 5.6 % below U0 "
            "(Eq. 29) in a cube of 4.125 bz and 2.7 % in one of 6 bz (backflow and periodic images; "
            "docs/records/speed_accuracy.md)"]


# --------------------------------------------------------------------------------------------
# Warnings: rough estimates, only to tell the user that a scene is outside the paper's regime.
# The analysis package has the real theory; these private helpers must not be used for physics.
# --------------------------------------------------------------------------------------------

_SRDA_DENSITY_MIN = 3.0
_REYNOLDS_MAX = 0.5
_BX_MIN_CELLS = 3.0
# Ratio of the paper's SRD+a viscosity (17.8) to the plain-SRD formula (41.17) at the paper's
# parameters (density 10, 130 degrees, h = 0.02). SRD+a has no verified closed form; scaling the
# SRD formula by this ratio elsewhere is a rough estimate, used only to decide on a warning.
_SRDA_OVER_SRD_VISCOSITY = 17.8 / 41.17


def _rough_viscosity(fluid) -> float:
    eta = srd_viscosity(fluid)
    return eta * _SRDA_OVER_SRD_VISCOSITY if fluid.collision == "srd+a" else eta


def _reynolds(scene, body) -> float:
    """Re = rho U0 bz / eta with rho = density (m = 1) and the rough viscosity."""
    u0 = abs(float(_theory().swim_speed(body.bz, body.bx, body.B1)))
    return scene.fluid.density * u0 * body.bz / _rough_viscosity(scene.fluid)


def scene_warnings(scene) -> list[str]:
    """Every warning of a validated scene: the rough-estimate ones below, then regime_warnings."""
    fluid = scene.fluid
    out = []
    if fluid.collision == "srd+a" and fluid.density < _SRDA_DENSITY_MIN:
        out.append(
            f"fluid.density = {fluid.density} < {_SRDA_DENSITY_MIN:g} with collision srd+a: "
            "angular-momentum correction ill-conditioned: cell inertia tensors near singular "
            "(many cells hold one to three particles)"
        )
    if fluid.mean_free_path > 1.0:
        out.append(
            f"mean free path dt*sqrt(kT) = {fluid.mean_free_path:.3g} > 1 cell: particles cross "
            "several cells per step, so collisions no longer exchange momentum locally and walls "
            "and bodies are crossed within a single step"
        )
    if any(fluid.force):
        if not scene.has_walls:
            out.append(
                f"fluid.force = {list(fluid.force)} with walls: none: nothing balances the force, "
                "so the whole fluid accelerates without bound"
            )
        if fluid.thermostat == "none":
            out.append(
                f"fluid.force = {list(fluid.force)} with thermostat none: viscous heating raises "
                "the temperature throughout the run"
            )
    if fluid.kolmogorov is not None and fluid.thermostat == "none":
        out.append(
            f"fluid.kolmogorov = {json.dumps(dataclasses.asdict(fluid.kolmogorov))} with thermostat none: "
            "viscous heating raises the temperature throughout the run"
        )
    if scene.has_bodies and fluid.thermostat == "none":
        out.append(
            f"thermostat none with {len(scene.bodies)} bodies: the body coupling (bounce-back, ghost "
            "particles, squirming) feeds energy into the fluid, which heats up without a thermostat"
        )
    if fluid.density > POISSON_MEAN_MAX and (scene.has_walls or scene.has_bodies):
        out.append(
            f"fluid.density = {fluid.density} > {POISSON_MEAN_MAX:g}: the ghost particles' Poisson counts "
            "(mean up to the density) are drawn by an inversion that starts from exp(-mean), which "
            "underflows near 745: the wall and body ghosts are miscounted"
        )
    if scene.has_bodies and scene.has_walls and not scene.steric.walls:
        out.append("walls: slit with steric.walls: false: nothing keeps the bodies from entering the walls")
    for i, body in enumerate(scene.bodies):
        if body.bx < _BX_MIN_CELLS:
            out.append(
                f"bodies[{i}].bx = {body.bx} < {_BX_MIN_CELLS:g} cells: the body is resolved by too "
                "few cells (equipartition and friction errors grow; the paper uses bx >= 2-4)"
            )
        if body.is_squirmer:
            re_number = _reynolds(scene, body)
            if re_number > _REYNOLDS_MAX:
                out.append(
                    f"bodies[{i}]: Reynolds number rho U0 bz / eta = {re_number:.3g} > {_REYNOLDS_MAX:g} "
                    "(rough estimate of eta): inertia is no longer negligible, the squirmer leaves the "
                    "Stokes regime of the theory (the paper keeps Re <~ 0.1)"
                )
    return out + regime_warnings(scene)
