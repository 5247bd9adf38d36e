"""URDF of the diamond robot, generated from :class:`~diamond_ros.core.DiamondParams` (numpy only).

The closed chains (García Gálvez 2008, §2.1: the five-bar 2–3–6–5–4 and the two parallelograms
2–8–9 and 3–6–7 that keep the end effector level) become a tree cut at one joint per loop
(docs/decisions/visuals-closed-chains-as-trees.md):

    world ─fixed─ base_link (thesis base frame: x right, y up, z out of the plane)
      ├─ theta2 ── bar2 ─ bar2_to_body8 (mimic −θ2) ── body8 (level, at the left elbow E_L)
      │                      ├─ theta3 ── bar3 ─ bar3_to_body6 (mimic −θ3) ── body6 ─fixed─ tool
      │                      └─ body8_to_bar7 (mimic θ3) ── bar7 ─┄ cut P7 ┄ body6
      ├─ base_to_bar9 (mimic θ2) ── bar9 ─┄ cut E9 ┄ body8
      └─ theta4 ── bar4 ─ bar4_to_elbow_R (mimic −θ4) ── elbow_R (level) ─ theta5 ── bar5 ─┄ cut P5 ┄ body6

θ2..θ5 are the thesis' absolute bar angles (from +x, CCW): bar 3 and bar 5 hang from level frames,
so the values of ``/diamond/joint_states`` drive the joints unchanged. Each cut keeps its joint as
a mimic joint to a massless ``*_closure`` link, which lands on the body it closes on when the
recorded angles satisfy the loop (tested). Bar frames: origin on the proximal pivot, x along the
bar; the mechanism lies in z = 0 of base_link, which sits in the world x–z plane (thesis (x, y) ↦
world (x, 0, y), docs/decisions/runtime-diamond-plane-in-world-xz.md).

Inertials: bars 2, 3, 4, 5, 7, 9 have m_k, the CG x'_Gk along the bar (bars 7, 9 copy bars 3, 2,
thesis (T4.19), (T4.22)) and the centroidal I_Gk of ``p.centroidal_inertias()`` about z (and y);
bodies 6 and 8 translate, so their tensors (a solid sphere) never enter the model; body 6 carries
the payload at the tool point (docs/decisions/diamond-payload-and-external-force.md); body 8's CG is at the elbow (R'_G8
= 0,
docs/decisions/diamond-drawing-offsets.md).
"""

from __future__ import annotations

import math

import numpy as np

from closed_chain_sim.visuals.urdf import (
    Inertial,
    Joint,
    Link,
    Mimic,
    Origin,
    Robot,
    Visual,
    cylinder_between,
    rod_inertia,
    sphere_at,
    to_xml,
    vec3,
)
from diamond_ros.core import APPENDIX_B, JOINT_NAMES, DiamondParams, ik_position, joint_points

__all__ = ['BAR_RADIUS', 'CLOSURES', 'JOINT_RADIUS', 'diamond_robot', 'diamond_urdf', 'fixed_offsets']

BAR_RADIUS = 0.004  # drawn radius of the bars [m] (cosmetic; also the markers' line width / 2)
JOINT_RADIUS = 0.007  # drawn radius of the pivots [m] (cosmetic)
_Q_REF = (0.0, -0.25)  # a reachable tool point where the fixed offsets are read off joint_points [m]
_AXIS = (0.0, 0.0, 1.0)
MATERIALS = {'base': (0.35, 0.35, 0.38, 1.0), 'actuated': (0.85, 0.33, 0.10, 1.0),
             'passive': (0.20, 0.45, 0.80, 1.0), 'auxiliary': (0.55, 0.60, 0.65, 1.0),
             'effector': (0.15, 0.65, 0.30, 1.0)}
CLOSURES: dict[str, tuple[str, str]] = {
    # closure link: (link it lands on, offset key of fixed_offsets from that link's origin)
    'body6_closure_p5': ('body6', 'P5'),
    'body8_closure_e9': ('body8', 'E9'),
    'body6_closure_p7': ('body6', 'P7'),
}
"""Each cut's closure link, the link it must coincide with and the offset (in that link's frame)."""


def fixed_offsets(p: DiamondParams) -> dict[str, np.ndarray]:
    """Configuration-independent offsets of the drawing points, from the core's ``joint_points``.

    'O2', 'O4', 'O9' in the base frame; 'E9', 'E7' from the left elbow (body 8); 'P5', 'P7', 'P6',
    'tool' from P3 (body 6). Each (3,) in the thesis plane, z = 0 [m].
    """
    pts = joint_points(p, ik_position(p, np.array(_Q_REF)))

    def rel(key: str, base: str | None = None) -> np.ndarray:
        d = pts[key] - (pts[base] if base else 0.0)
        return np.array([d[0], d[1], 0.0])

    return {'O2': rel('O2'), 'O4': rel('O4'), 'O9': rel('O9'), 'E9': rel('E9', 'E_L'), 'E7': rel('E7', 'E_L'),
            'P5': rel('P5', 'P3'), 'P7': rel('P7', 'P3'), 'P6': rel('P6', 'P3'), 'tool': rel('tool', 'P3')}


def _bar(name: str, length: float, mass: float, xg: float, I_G: float, material: str) -> Link:
    end = np.array([length, 0.0, 0.0])
    return Link(name, Inertial.of(mass, (xg, 0.0, 0.0), rod_inertia(I_G, I_G, mass, BAR_RADIUS)),
                (cylinder_between(np.zeros(3), end, BAR_RADIUS, material), sphere_at(end, JOINT_RADIUS, material)))


def _sphere_inertia(mass: float, radius: float) -> np.ndarray:
    return np.eye(3) * (0.4 * mass * radius**2)


def _joint(name: str, parent: str, child: str, xyz: object = (0.0, 0.0, 0.0),
           mimic: Mimic | None = None) -> Joint:
    return Joint(name, 'revolute', parent, child, Origin(vec3(xyz)), _AXIS, mimic)  # type: ignore[arg-type]


def diamond_robot(p: DiamondParams = APPENDIX_B) -> Robot:
    """The URDF model of ``p`` (see the module docstring for the tree)."""
    off = fixed_offsets(p)
    I = p.centroidal_inertias()
    t2, t3, t4, t5 = JOINT_NAMES
    x = np.array([1.0, 0.0, 0.0])
    m6 = p.m6_total
    com6 = (p.m6 * off['P6'] + p.payload_mass * off['tool']) / m6 if m6 > 0 else off['P6']
    links = (
        Link('world'),
        Link('base_link', None, (
            Visual('box', (float(off['O4'][0] - off['O2'][0]) + 4 * JOINT_RADIUS, 2 * JOINT_RADIUS, 4 * JOINT_RADIUS),
                   Origin((0.0, JOINT_RADIUS, 0.0)), 'base'),
            sphere_at(off['O2'], JOINT_RADIUS, 'base'), sphere_at(off['O4'], JOINT_RADIUS, 'base'),
            sphere_at(off['O9'], JOINT_RADIUS, 'auxiliary'))),
        _bar('bar2', p.x2, p.m2, p.x2g, I[2], 'actuated'),
        _bar('bar3', p.x3, p.m3, p.x3g, I[3], 'passive'),
        _bar('bar4', p.x4, p.m4, p.x4g, I[4], 'actuated'),
        _bar('bar5', p.x5, p.m5, p.x5g, I[5], 'passive'),
        _bar('bar7', p.x3, p.m7, p.x3g, I[7], 'auxiliary'),
        _bar('bar9', p.x2, p.m9, p.x2g, I[9], 'auxiliary'),
        Link('body8', Inertial.of(p.m8, np.zeros(3), _sphere_inertia(p.m8, float(np.linalg.norm(off['E7'])))), (
            cylinder_between(np.zeros(3), off['E9'], BAR_RADIUS, 'auxiliary'),
            cylinder_between(np.zeros(3), off['E7'], BAR_RADIUS, 'auxiliary'),
            cylinder_between(off['E9'], off['E7'], BAR_RADIUS, 'auxiliary'))),
        Link('body6', Inertial.of(m6, com6, _sphere_inertia(m6, p.y6)), (
            cylinder_between(np.zeros(3), off['P5'], BAR_RADIUS, 'effector'),
            cylinder_between(np.zeros(3), off['P7'], BAR_RADIUS, 'effector'),
            cylinder_between(0.5 * off['P5'], off['tool'], BAR_RADIUS, 'effector'),
            sphere_at(off['P6'], 1.5 * JOINT_RADIUS, 'effector'))),
        Link('elbow_R'),
        Link('tool', None, (sphere_at(np.zeros(3), JOINT_RADIUS, 'effector'),)),
        *(Link(name) for name in CLOSURES),
    )
    joints = (
        Joint('world_to_base', 'fixed', 'world', 'base_link', Origin(rpy=(math.pi / 2, 0.0, 0.0))),
        _joint(t2, 'base_link', 'bar2', off['O2']),
        _joint('bar2_to_body8', 'bar2', 'body8', p.x2 * x, Mimic(t2, -1.0)),
        _joint(t3, 'body8', 'bar3'),
        _joint('body8_to_bar7', 'body8', 'bar7', off['E7'], Mimic(t3)),
        _joint('bar3_to_body6', 'bar3', 'body6', p.x3 * x, Mimic(t3, -1.0)),
        Joint('body6_to_tool', 'fixed', 'body6', 'tool', Origin(vec3(off['tool']))),
        _joint('base_to_bar9', 'base_link', 'bar9', off['O9'], Mimic(t2)),
        _joint(t4, 'base_link', 'bar4', off['O4']),
        _joint('bar4_to_elbow_R', 'bar4', 'elbow_R', p.x4 * x, Mimic(t4, -1.0)),
        _joint(t5, 'elbow_R', 'bar5'),
        _joint('bar5_to_body6_closure', 'bar5', 'body6_closure_p5', p.x5 * x, Mimic(t5, -1.0)),
        _joint('bar9_to_body8_closure', 'bar9', 'body8_closure_e9', p.x2 * x, Mimic(t2, -1.0)),
        _joint('bar7_to_body6_closure', 'bar7', 'body6_closure_p7', p.x3 * x, Mimic(t3, -1.0)),
    )
    comment = ('Diamond robot (Garcia Galvez, UNAM 2008): GENERATED by diamond_ros.visuals.urdf from\n'
               'diamond_ros.core.DiamondParams; do not edit. Regenerate: python -m closed_chain_sim.visuals.generate\n'
               'Closed chains cut at P5, E9, P7 (mimic *_closure links); theta2..theta5 are absolute bar angles.')
    return Robot('diamond', links, joints, MATERIALS, comment)


def diamond_urdf(p: DiamondParams = APPENDIX_B) -> str:
    """The URDF text of ``p`` (what ``urdf/diamond.urdf`` holds for the thesis robot)."""
    return to_xml(diamond_robot(p))
