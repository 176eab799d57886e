"""Analytic theory of the spheroidal squirmer (Theers, Westphal, Gompper & Winkler 2016).

Flow field, swimming speed and far-field strengths of the squirmer (squirmer.py), the
friction coefficients of a spheroid (friction.py), and the transport coefficients of the
SRD fluid with the Reynolds and Péclet numbers (fluid.py). Equations: the paper's Eqs. 12–31,
55–58 and App. B; its misprints, corrected here, and the numerical strategy: docs/theory.md.
"""

from .friction import orientation_correlation, rotational_friction, translational_friction
from .fluid import peclet_number, reynolds_number, sound_speed, srd_self_diffusion, srd_viscosity
from .squirmer import (
    flow_field,
    force_dipole,
    max_surface_speed,
    source_doublet,
    stream_function,
    surface_velocity,
    swim_speed,
)
from .validation import TheoryParameterError

__all__ = [
    "TheoryParameterError",
    "flow_field",
    "force_dipole",
    "max_surface_speed",
    "orientation_correlation",
    "peclet_number",
    "reynolds_number",
    "rotational_friction",
    "sound_speed",
    "source_doublet",
    "srd_self_diffusion",
    "srd_viscosity",
    "stream_function",
    "surface_velocity",
    "swim_speed",
    "translational_friction",
]
