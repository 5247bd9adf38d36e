"""The thesis robot: Table 2.1 and the mass properties of section 3.3.2, verbatim.

Silva Rico 2009, Table 2.1 (columns = legs 1..8) and section 3.3.2 (after eq. 3.68): two leg sizes,
the body-6i mirror rule for even legs, and the two modules (docs/decisions/octopod-kinematics-description-tables.md).
:func:`default_params` adds the defaults of docs/decisions/octopod-kinematics-*.md for what the
thesis omits; ``config/octopod.yaml`` is its YAML form.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .description import BodyMass, LegParams, OctopodParams, as_mat3
from .names import LONG_LEGS, N_LEGS

# Table 2.1 of the thesis, verbatim, columns = legs 1..8.
# fmt: off
_TABLE_2_1: dict[str, tuple[float, ...]] = {
    'd_x': (.025, .025, -.155, -.155, .155, .155, -.025, -.025),
    'd_y': (.135, -.135, .115, -.115, .115, -.115, .135, -.135),
    'd_z': (-.013,) * 8,
    'd3':  (.02,) * 8,
    'd4':  (.08,) * 8,
    'd5':  (-.028, .028) * 4,
    'd7':  (.1, .1, .06, .06, .06, .06, .1, .1),
    'd8':  (-.01, .01) * 4,
    'd10': (.15, .15, .075, .075, .075, .075, .15, .15),
    'd11': (-.02, .02) * 4,
    'd13': (.15, .15, .09, .09, .09, .09, .15, .15),
    'd14': (.2, .2, .143, .143, .143, .143, .2, .2),
    'd18': (.04,) * 8,
    'd20': (.15, .15, .075, .075, .075, .075, .15, .15),
    'd22': (-.01, .01) * 4,
}

# Section 3.3.2 of the thesis (after eq. 3.68), verbatim.
_M_MODULE = 13.441031938177
_I_MODULE_1 = ((0.124665708746, 0.0, -0.002103764270),
               (0.0, 0.271545504640, 0.0),
               (-0.002103764270, 0.0, 0.275362886725))
_I_MODULE_2 = ((0.124665708746, 0.0, 0.002103764270),
               (0.0, 0.271545504640, 0.0),
               (0.002103764270, 0.0, 0.275362886725))
_BODY3 = BodyMass(
    m=0.490708384705, c=(0.072100118881, 0.000000002661, 0.008188947328),
    I=((0.0003716876055, -0.0000000000894, -0.000384966884),
       (-0.0000000000894, 0.00361641087543, 0.00000000030528),
       (-0.000384966884, 0.00000000030528, 0.00325296997918)))
_LONG = (
    BodyMass(m=0.216930111435, c=(0.049036068400, 0.0, -0.003383555386),
             I=((0.000015646823, 0.0, 0.000036699752), (0.0, 0.000781885531, 0.0),
                (0.000036699752, 0.0, 0.000769854210))),
    BodyMass(m=0.269373817811, c=(0.080607797746, 0.0, -0.001782311452),
             I=((0.000014001024, 0.0, 0.000029936993), (0.0, 0.002491717886, 0.0),
                (0.000029936993, 0.0, 0.002482206425))),
    BodyMass(m=0.284763385173, c=(0.093497856154, 0.001727798051, -0.000565383259),
             I=((0.000018471535, -0.000073802043, 0.000013763187),
                (-0.000073802043, 0.003351578722, 0.0),
                (0.000013763187, 0.0, 0.003347693516))),
    BodyMass(m=1.390304111065, c=(0.147373970727, 0.0, 0.014823823566),
             I=((0.000790125961, 0.0, -0.003665510610), (0.0, 0.041771801288, 0.0),
                (-0.003665510610, 0.0, 0.041004847062))),
)
_SHORT = (
    BodyMass(m=0.121481629969, c=(0.024139352224, 0.0, -0.000743132082),
             I=((0.000006821726, 0.0, 0.000002256922), (0.0, 0.000123415071, 0.0),
                (0.000002256922, 0.0, 0.000118618039))),
    BodyMass(m=0.157795954752, c=(0.040826977656, 0.0, 0.001622890285),
             I=((0.000008855288, 0.0, -0.000009477654), (0.0, 0.000408132983, 0.0),
                (-0.000009477654, 0.0, 0.000401907627))),
    BodyMass(m=0.198140921778, c=(0.050628105002, 0.002483149960, -0.000552164761),
             I=((0.000016225982, -0.000036901021645, 0.000004763094),
                (-0.000036901021645, 0.000686965487, 0.0),
                (0.000004763094, 0.0, 0.000683882127))),
    BodyMass(m=0.739822421504, c=(0.096437658710, 0.0, 0.010257842960),
             I=((0.000230051856, 0.0, -0.000892269351), (0.0, 0.009901448442, 0.0),
                (-0.000892269351, 0.0, 0.009683726960))),
)
# fmt: on


def mirror_body6(body: BodyMass) -> BodyMass:
    """Even-leg mirror of body 6i: y of the CG and I_xy change sign (section 3.3.2) [T]."""
    c = (body.c[0], -body.c[1], body.c[2])
    inertia = np.array(body.I)
    inertia[0, 1] = -inertia[0, 1]
    inertia[1, 0] = -inertia[1, 0]
    return BodyMass(m=body.m, c=c, I=as_mat3(inertia, 'I'))


def thesis_legs() -> tuple[LegParams, ...]:
    """The 8 legs of Table 2.1 with the §3.3.2 masses and the body-6i mirror for legs 2, 4, 6, 8."""
    legs = []
    for k in range(N_LEGS):
        b4, b5, b6, b7 = _LONG if (k + 1) in LONG_LEGS else _SHORT
        if (k + 1) % 2 == 0:
            b6 = mirror_body6(b6)
        geometry = {name: float(col[k]) for name, col in _TABLE_2_1.items()}
        legs.append(LegParams(**geometry, bodies=(_BODY3, b4, b5, b6, b7)))
    return tuple(legs)


def default_params(**overrides: Any) -> OctopodParams:
    """The thesis robot with the defaults of docs/decisions/octopod-kinematics-*.md for what it omits
    (config/octopod.yaml).

    Args:
        **overrides: any :class:`OctopodParams` field, e.g. ``theta6_mode=-1``.

    Raises:
        ParameterError: an override is invalid.
    """
    modules = (BodyMass(m=_M_MODULE, c=(0.0, 0.0, 0.0), I=_I_MODULE_1),
               BodyMass(m=_M_MODULE, c=(0.0, 0.0, 0.0), I=_I_MODULE_2))
    return OctopodParams(legs=thesis_legs(), modules=modules, **overrides)
