"""Diamond robot description: the Appendix-B tables and model options (García Gálvez 2008, Appendix B).

# code           thesis     meaning                                              unit   shape
# x1             x_1        half the distance between the actuated pivots          m      ()
# x2, x4         x_2, x_4   proximal (actuated) bar lengths                        m      ()
# x3, x5         x_3, x_5   distal (passive) bar lengths                           m      ()
# x2g..x5g       x'_Gk      CG of bar k from its proximal pivot                    m      ()
# x6             x_6        half the horizontal distance of the end-effector joints m     ()
# y6             y_6        end-effector joints above the end-effector centre      m      ()
# yp             y_p        end-effector centre above the tool point               m      ()
# m2..m9         m_k        body masses (body 6 = end effector, 7/8/9 auxiliary)   kg     ()
# Ig2..Ig9       I_Gk       tabulated moments of inertia ("about the CG", see inertia_about) kg m²  ()
# g              g          gravity magnitude, acting along −y                     m/s²   ()
# branch         ±          signs of arccos in (T3.8), (T3.13), (T3.19), (T3.24)   1      (4,)
# F_e            F_e        external force on the end effector, base frame         N      (2,)
# singular_margin           lower bound on |sin| of type I/II singularities         1     ()

Bars 7 and 9 copy bars 3 and 2 (lengths and CG offsets, thesis (T4.19), (T4.22)); their CG offsets
are therefore not fields (``x7g == x3g``, ``x9g == x2g``).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from closed_chain_sim.core.errors import ParameterError

__all__ = ['ACTUATED_JOINT_NAMES', 'APPENDIX_B', 'JOINT_NAMES', 'DiamondParams', 'params_from_dict']

JOINT_NAMES: tuple[str, str, str, str] = ('theta2', 'theta3', 'theta4', 'theta5')
ACTUATED_JOINT_NAMES: tuple[str, str] = ('theta2', 'theta4')

_LENGTHS = ('x1', 'x2', 'x2g', 'x3', 'x3g', 'x4', 'x4g', 'x5', 'x5g', 'x6', 'y6', 'yp')
_MASSES = ('m2', 'm3', 'm4', 'm5', 'm6', 'm7', 'm8', 'm9')
_INERTIAS = ('Ig2', 'Ig3', 'Ig4', 'Ig5', 'Ig6', 'Ig7', 'Ig8', 'Ig9')
_INERTIA_ABOUT = ('cg', 'pivot')


@dataclass(frozen=True, slots=True, kw_only=True)
class DiamondParams:
    """Diamond robot description: the Appendix-B table of the thesis and options
    (docs/decisions/diamond-appendix-b-parameters.md).

    Defaults are the thesis values verbatim (Appendix B, decimal commas converted). Build variants
    with ``dataclasses.replace`` or :func:`params_from_dict`; never mutate.
    """

    # Link dimensions [m], Appendix B [T]
    x1: float = 0.030    # half the distance between the actuated pivots
    x2: float = 0.122    # bar 2 length (left proximal, actuated)
    x2g: float = 0.061   # CG of bar 2 from its base pivot (x'_G2); also bar 9
    x3: float = 0.254    # bar 3 length (left distal, passive); also bar 7
    x3g: float = 0.127   # CG of bar 3 from the left elbow (x'_G3); also bar 7
    x4: float = 0.122    # bar 4 length (right proximal, actuated)
    x4g: float = 0.061   # CG of bar 4 from its base pivot
    x5: float = 0.254    # bar 5 length (right distal, passive)
    x5g: float = 0.127   # CG of bar 5 from the right elbow
    x6: float = 0.00625  # half the horizontal distance between the end-effector joints
    y6: float = 0.025    # end-effector joints above the end-effector centre
    yp: float = 0.01     # end-effector centre above the tool point
    # Masses [kg] and tabulated inertias [kg m²], Appendix B [T]
    m2: float = 0.03586
    m3: float = 0.06317
    m4: float = 0.07172
    m5: float = 0.12634
    m6: float = 0.05834
    m7: float = 0.06317
    m8: float = 0.02157
    m9: float = 0.03586
    Ig2: float = 198.8e-6
    Ig3: float = 1.417e-3
    Ig4: float = 397.6e-6
    Ig5: float = 2.834e-3
    Ig6: float = 0.0  # body 6 translates: its inertia never enters the model
    Ig7: float = 1.417e-3
    Ig8: float = 0.0  # body 8 translates
    Ig9: float = 198.8e-6
    g: float = 9.81  # [T] after (T4.4); gravity is (0, −g)
    # Options [A]
    branch: tuple[int, int, int, int] = (+1, -1, -1, +1)  # diamond mode (docs/decisions/diamond-assembly-branch.md)
    # 'cg': table is centroidal (thesis); 'pivot': I_G = I_tab − m x'_G² (docs/decisions/diamond-inertia-about.md)
    inertia_about: str = 'cg'
    # external end-effector force [N], base frame (docs/decisions/diamond-payload-and-external-force.md)
    F_e: tuple[float, float] = (0.0, 0.0)
    # rigid payload at the tool, added to m6 (docs/decisions/diamond-payload-and-external-force.md) [kg]
    payload_mass: float = 0.0
    # min |sin Δ| accepted by check_configuration (docs/decisions/diamond-singularity-margin.md) [1]
    singular_margin: float = 0.05

    def __post_init__(self) -> None:
        """Coerce numbers to float/tuples and validate every field (ParameterError names it)."""
        for name in (*_LENGTHS, *_MASSES, *_INERTIAS, 'g', 'payload_mass', 'singular_margin'):
            object.__setattr__(self, name, _real(name, getattr(self, name)))
        for name in _LENGTHS:
            if not getattr(self, name) > 0.0:
                msg = f'{name}: expected > 0 m, got {getattr(self, name)!r}'
                raise ParameterError(msg)
        for name in ('x2g', 'x3g', 'x4g', 'x5g'):
            bar = 'x' + name[1]
            if getattr(self, name) > getattr(self, bar):
                msg = (f'{name}: expected <= {bar} = {getattr(self, bar)!r} m (CG on the bar), '
                       f'got {getattr(self, name)!r}')
                raise ParameterError(msg)
        for name in (*_MASSES, *_INERTIAS, 'payload_mass'):
            if getattr(self, name) < 0.0:
                msg = f'{name}: expected >= 0, got {getattr(self, name)!r}'
                raise ParameterError(msg)
        if self.g < 0.0:
            msg = f'g: expected >= 0 m/s^2 (gravity acts along -y), got {self.g!r}'
            raise ParameterError(msg)
        if not 0.0 < self.singular_margin < 1.0:
            msg = f'singular_margin: expected in (0, 1) (a |sin| bound), got {self.singular_margin!r}'
            raise ParameterError(msg)
        branch = tuple(self.branch) if isinstance(self.branch, (tuple, list)) else ()
        if len(branch) != 4 or any(b not in (-1, 1) or isinstance(b, bool) for b in branch):
            msg = f'branch: expected 4 signs, each +1 or -1, got {self.branch!r}'
            raise ParameterError(msg)
        object.__setattr__(self, 'branch', tuple(int(b) for b in branch))
        if self.inertia_about not in _INERTIA_ABOUT:
            msg = f'inertia_about: expected one of {_INERTIA_ABOUT}, got {self.inertia_about!r}'
            raise ParameterError(msg)
        F_e = tuple(self.F_e) if isinstance(self.F_e, (tuple, list)) else ()
        if len(F_e) != 2:
            msg = f'F_e: expected 2 components (Fx, Fy) [N], got {self.F_e!r}'
            raise ParameterError(msg)
        object.__setattr__(self, 'F_e', (_real('F_e[0]', F_e[0]), _real('F_e[1]', F_e[1])))
        if self.inertia_about == 'pivot':
            for k, (ig, m, xg) in self.tabulated_bodies().items():
                if ig - m * xg**2 < 0.0:
                    msg = (f'inertia_about: "pivot" gives a negative centroidal inertia for body {k}: '
                           f'Ig{k} - m{k} x\'G{k}^2 = {ig - m * xg**2:.6g} < 0')
                    raise ParameterError(msg)

    # ---- derived quantities -----------------------------------------------------------------
    def tabulated_bodies(self) -> dict[int, tuple[float, float, float]]:
        """Rotating bodies ``k -> (Ig_tab, m, x'_Gk)`` (bars 7, 9 copy bars 3, 2: (T4.19), (T4.22))."""
        return {2: (self.Ig2, self.m2, self.x2g), 3: (self.Ig3, self.m3, self.x3g),
                4: (self.Ig4, self.m4, self.x4g), 5: (self.Ig5, self.m5, self.x5g),
                7: (self.Ig7, self.m7, self.x3g), 9: (self.Ig9, self.m9, self.x2g)}

    def centroidal_inertias(self) -> dict[int, float]:
        """Centroidal inertias ``I_Gk`` of bodies 2..9 per ``inertia_about`` (docs/decisions/diamond-inertia-about.md)
        [kg m²].

        'cg': the table verbatim (reproduces the thesis). 'pivot': ``I_tab − m x'_G²``.
        Bodies 6 and 8 translate; their entries are returned as tabulated (never used).
        """
        out = {6: self.Ig6, 8: self.Ig8}
        for k, (ig, m, xg) in self.tabulated_bodies().items():
            out[k] = ig if self.inertia_about == 'cg' else ig - m * xg**2
        return dict(sorted(out.items()))

    @property
    def m6_total(self) -> float:
        """End-effector mass including the rigid payload (docs/decisions/diamond-payload-and-external-force.md) [kg]."""
        return self.m6 + self.payload_mass

    @property
    def reach_left(self) -> tuple[float, float]:
        """Bounds ``(|x2 − x3|, x2 + x3)`` on d_L = |P3 − O2| (the reach condition of (T3.8)) [m]."""
        return (abs(self.x2 - self.x3), self.x2 + self.x3)

    @property
    def reach_right(self) -> tuple[float, float]:
        """Bounds ``(|x4 − x5|, x4 + x5)`` on d_R = |P5 − O4| [m]."""
        return (abs(self.x4 - self.x5), self.x4 + self.x5)


def _real(name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        try:
            import numpy as np  # numpy scalars are fine

            if isinstance(value, np.generic) and np.isrealobj(value) and not isinstance(value, np.bool_):
                value = float(value)
            else:
                raise TypeError
        except TypeError:
            msg = f'{name}: expected a real number, got {value!r} ({type(value).__name__})'
            raise ParameterError(msg) from None
    number = float(value)
    if not math.isfinite(number):
        msg = f'{name}: expected a finite number, got {value!r}'
        raise ParameterError(msg)
    return number


APPENDIX_B = DiamondParams()
"""The thesis robot (Appendix B) with the default options."""


def params_from_dict(d: Mapping[str, Any], base: DiamondParams = APPENDIX_B) -> DiamondParams:
    """Override fields of ``base`` from a mapping (node parameters, YAML).

    Lists are accepted for ``branch`` and ``F_e``.

    Raises:
        ParameterError: an unknown key (the valid ones are listed) or an invalid value.
    """
    valid = tuple(f.name for f in dataclasses.fields(DiamondParams))
    unknown = sorted(set(d) - set(valid))
    if unknown:
        msg = f'unknown DiamondParams field(s) {unknown}; valid: {", ".join(valid)}'
        raise ParameterError(msg)
    changes: dict[str, Any] = {k: (tuple(v) if k in ('branch', 'F_e') and isinstance(v, (list, tuple)) else v)
                               for k, v in d.items()}
    return dataclasses.replace(base, **changes)
