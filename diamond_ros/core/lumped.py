"""Lumped inertia and mass-moment coefficients of the diamond's two open chains [D].

The joint-space assembly: docs/decisions/diamond-dynamics-joint-space-assembly.md.

Constants of the robot only (García Gálvez 2008, Appendix B; bars 7, 8, 9 lumped on bars 3 and 2
by (T4.19)–(T4.22), (T4.50)–(T4.52)); computed once per robot description.
"""

from __future__ import annotations

from functools import lru_cache
from typing import NamedTuple

from .params import DiamondParams

__all__ = ['LumpedInertia', 'lumped_inertia']


class LumpedInertia(NamedTuple):
    """Constant lumped coefficients of the joint-space assembly [D]."""

    mu22: float  # (m2 + m9) x'G2² + I_G2 + I_G9 + (m3 + m7 + m8) x2²  [kg m²]
    mu33: float  # (m3 + m7) x'G3² + I_G3 + I_G7
    beta23: float  # (m3 + m7) x2 x'G3
    mu44: float  # m4 x'G4² + I_G4 + m5 x4²
    mu55: float  # m5 x'G5² + I_G5
    beta45: float  # m5 x4 x'G5
    gam2: float  # (m2 + m9) x'G2 + (m3 + m7 + m8) x2  [kg m]
    gam3: float  # (m3 + m7) x'G3
    gam4: float  # m4 x'G4 + m5 x4
    gam5: float  # m5 x'G5
    m6t: float  # m6 + payload_mass [kg]


@lru_cache(maxsize=64)
def lumped_inertia(p: DiamondParams) -> LumpedInertia:
    """Lumped coefficients from the Appendix-B table and the options of ``p``.

    ``inertia_about='pivot'`` uses I_G = I_tab − m x'_G² (docs/decisions/diamond-inertia-about.md), ``payload_mass``
    is added to m6 (a payload held rigidly by the translating end effector,
    docs/decisions/diamond-payload-and-external-force.md).
    """
    I = p.centroidal_inertias()
    m2, m3, m4, m5, m7, m8, m9 = p.m2, p.m3, p.m4, p.m5, p.m7, p.m8, p.m9
    return LumpedInertia(
        mu22=(m2 + m9) * p.x2g**2 + I[2] + I[9] + (m3 + m7 + m8) * p.x2**2,
        mu33=(m3 + m7) * p.x3g**2 + I[3] + I[7],
        beta23=(m3 + m7) * p.x2 * p.x3g,
        mu44=m4 * p.x4g**2 + I[4] + m5 * p.x4**2,
        mu55=m5 * p.x5g**2 + I[5],
        beta45=m5 * p.x4 * p.x5g,
        gam2=(m2 + m9) * p.x2g + (m3 + m7 + m8) * p.x2,
        gam3=(m3 + m7) * p.x3g,
        gam4=m4 * p.x4g + m5 * p.x4,
        gam5=m5 * p.x5g,
        m6t=p.m6_total,
    )
