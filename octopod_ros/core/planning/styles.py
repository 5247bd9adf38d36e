"""Named gait styles: the thesis' gait and a balanced one that needs little friction.

Both walk the same path in the same time with the same stride (λ = 0.10 m); they differ in which
legs swing together, where the feet are put, how a swing moves and how the body is timed along
its path. The balanced style is an extension of the thesis, measured with the least friction
coefficient each tick needs (:func:`octopod_ros.core.dynamics.required_mu.required_mu`); the
reasons and numbers are in docs/decisions/octopod-planning-balanced-gait.md.

* ``'thesis'``: swing pairs (3, 5) (1, 7) (4, 6) (2, 8); footholds R1 (the reference pose); parabolic swing,
  h_sw = 0.04 m; the quintic time law (Appendix B). Plan μ* 1.60 on the plane, feet up to 35.6 m/s².
* ``'balanced'``: swing pairs (3, 8) (1, 6) (4, 7) (2, 5); R1's footholds moved along the module
  x axes (legs 1, 2 by +0.04 m, 3, 4 by −0.04 m, 7, 8 by −0.08 m) and centred on the CG's plumb
  point; the ``'bump'`` swing, h_sw = 0.025 m; the cruise time law with 5 s ramps. Plan μ* 0.15 on
  the plane (0.26 on z = 0.1 x, 0.45 on z = 0.3 x), feet up to 8.2 m/s².

Why each change (measured on the thesis walk, pyramid cone):

* pairs and footholds — the statics: the spherical joint carries no moment, so each module must
  balance its weight on its three stance feet plus a joint *force*; with the thesis' footholds the
  CG of module 2 lies on the line of its rear feet and swinging leg 1 or 2 needs a joint force no
  module-2 support can give, so even at rest the thesis gait needs μ = 0.52 (0.002 with these
  pairs and footholds);
* swing and timing — the dynamics: the swing legs' inertia (2.65 kg long legs at 35 m/s²) take the
  rest (removing it brings the thesis walk from 1.60 back to its static 0.52); a swing lasts a
  quarter step, so at the quintic's peak speed (0.141 m/s) a rest-to-rest stride of 0.10 m cannot
  accelerate less than 4 λ/T² = 12.6 m/s² (bang-bang) — the body's peak speed must drop, which the
  cruise law does at 0.086 m/s;
* the plumb-point centring keeps the support around where the ground reaction must pass on a slope
  (h tan α downhill: 6 cm on z = 0.3 x): μ* there 1.21 → 0.45.
"""

from __future__ import annotations

from typing import NamedTuple

from closed_chain_sim.core.validate import check_choice

from .gait import R1_FOOTHOLDS, GaitParams, wave_contact
from .timing import BodyTiming

__all__ = ['BALANCED_FOOTHOLDS', 'BALANCED_ORDER', 'GAIT_STYLES', 'GaitStyle', 'gait_style']

GAIT_STYLES = ('thesis', 'balanced')
"""Named gait styles (module docstring)."""

BALANCED_ORDER: tuple[tuple[int, ...], ...] = ((3, 8), (1, 6), (4, 7), (2, 5))
"""Swing pairs of the balanced style, phase by phase (module-1 leg, module-2 leg)."""

_SHIFT_X = (0.04, 0.04, -0.04, -0.04, 0.0, 0.0, -0.08, -0.08)  # [m] along each module's x axis
BALANCED_FOOTHOLDS: tuple[tuple[float, float, float], ...] = tuple(
    (float(x + dx), float(y), float(z)) for (x, y, z), dx in zip(R1_FOOTHOLDS, _SHIFT_X, strict=True))
"""Nominal footholds of the balanced style in the module frames (R1's moved along x) [m]."""


class GaitStyle(NamedTuple):
    """The two parts of a style a :class:`~octopod_ros.core.planning.plan.WalkConfig` takes."""

    gait: GaitParams
    timing: BodyTiming


def gait_style(name: str) -> GaitStyle:
    """The gait and body timing of style ``name`` (:data:`GAIT_STYLES`), e.g.
    ``WalkConfig(**gait_style('balanced')._asdict())``.

    Raises:
        ParameterError: an unknown name (the valid ones listed).
    """
    check_choice('gait style', name, GAIT_STYLES)
    if name == 'thesis':
        return GaitStyle(gait=GaitParams(), timing=BodyTiming())
    gait = GaitParams(contact=wave_contact(BALANCED_ORDER), footholds=BALANCED_FOOTHOLDS, h_sw=0.025,
                      swing='bump', center='gravity')
    return GaitStyle(gait=gait, timing=BodyTiming(law='cruise', ramp=5.0))

