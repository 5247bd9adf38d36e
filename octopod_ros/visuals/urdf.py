"""URDF of the octopod, generated from :class:`~octopod_ros.core.OctopodParams` (numpy only).

Tree (Silva Rico 2009, eqs. 2.8–2.17; bodies of §3.2), module 1 the root link; ``world →
module1`` comes from ``/tf`` (or a floating root joint in tools that take one, e.g. Pinocchio's
free-flyer), docs/decisions/visuals-closed-chains-as-trees.md:

    module1 (c1, CG) ─ leg<i>_theta2 (z) ── leg<i>_hip (2i, body 3i)
        ├─ leg<i>_theta6 (y) ── leg<i>_upper_arm (6i, 4i) ─ leg<i>_theta9 (y) ── leg<i>_coupler (9i, 6i)
        │                         └─ leg<i>_theta12 (y) ── leg<i>_theta12_closure   ┄ cut: lands on J12
        └─ leg<i>_theta19 (y) ── leg<i>_lower_arm (19i, 5i) ─ leg<i>_theta21 (y) ── leg<i>_foot_link (21i, 7i)
              └─ leg<i>_theta15 (x) ─ leg<i>_theta16 (y) ─ leg<i>_theta17 (z) ── leg<i>_foot (17i, world axes)
    module1 ─ spherical12_x ─ spherical12_y ─ spherical12_z ── module2_spherical ─fixed─ module2 (c2) ─ legs 5–8

Every name of ``/octopod/joint_states`` (``leg<i>_theta<k>``) is a joint driven by its recorded
value. The five-bar loop of each leg is cut at joint 12: the coupler's closure link lands on the
foot link's J12 point with the foot link's axes when the recorded angles close the loop (tested).
The foot link (body 7i) hangs from joint 21, so its frame is the thesis' 21i (origin on the
joint-21 axis, axes of 12i); its CG is shifted by J12 − J21 = (−d13, −d22, 0). The feet (17i) end
parallel to the world when θ15..θ17 are the IK's (the ground closes the legs: not a joint). The
inter-module spherical joint (not in the joint states) is three revolute joints x–y′–z″ whose
angles are :func:`module_joint_positions` of the module poses.

Inertials: modules (m, CG at the c_j origin, I about it), leg bodies (m, ``geom.c``, ``geom.I_cg``
in the thesis body frames). Visuals: boxes, cylinders, spheres sized from Table 2.1.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from closed_chain_sim.core.types import F64
from closed_chain_sim.visuals.urdf import (
    Inertial,
    Joint,
    Link,
    Origin,
    Robot,
    Visual,
    cylinder_between,
    sphere_at,
    to_xml,
    vec3,
)
from octopod_ros.core import (
    IK_ORDER,
    JOINT_NAMES,
    MODULE_LEGS,
    OctopodParams,
    Rx,
    Ry,
    Rz,
    default_params,
    module_euler,
)

__all__ = ['LEG_LINKS', 'LINK_RADIUS', 'SPHERICAL_JOINTS', 'module_box', 'module_joint_positions', 'octopod_robot',
           'octopod_urdf', 'tf_chain', 'urdf_joint_positions']

LINK_RADIUS = 0.008  # drawn radius of the leg links [m] (cosmetic)
FOOT_RADIUS = 0.015  # drawn radius of a foot [m] (cosmetic)
MODULE_MARGIN = 0.03  # module box beyond the outermost hip axes, along x [m] (cosmetic)
MODULE_THICKNESS = 0.04  # module box height [m] (cosmetic)
SPHERICAL_JOINTS = ('spherical12_x', 'spherical12_y', 'spherical12_z')
"""The inter-module spherical joint as x–y′–z″ revolute joints (Rx Ry Rz = R_c1ᵀ R_c2)."""
LEG_LINKS = ('hip', 'upper_arm', 'lower_arm', 'coupler', 'foot_link')
"""Link names of bodies 3i..7i (BODY_NAMES order): ``leg<i>_<name>``."""
MATERIALS = {'module': (0.30, 0.32, 0.36, 1.0), 'hip': (0.55, 0.57, 0.62, 1.0),
             'actuated': (0.85, 0.33, 0.10, 1.0), 'passive': (0.20, 0.45, 0.80, 1.0),
             'foot': (0.10, 0.10, 0.10, 1.0)}
_X, _Y, _Z = (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)


def module_box(p: OctopodParams, j: int) -> tuple[F64, F64]:
    """Centre and size (3,) of module ``j``'s drawn box in c_j, spanning its hip axes [m]."""
    hips = p.geom.r_h[list(MODULE_LEGS[j])]
    lo, hi = hips.min(axis=0), hips.max(axis=0)
    centre = np.array([0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), float(hips[:, 2].mean())])
    size = np.array([hi[0] - lo[0] + 2 * MODULE_MARGIN, hi[1] - lo[1], MODULE_THICKNESS])
    return centre, size


def _leg(p: OctopodParams, k: int, module: str) -> tuple[list[Link], list[Joint]]:
    """Links and joints of leg ``k`` (0-based) hanging from ``module``."""
    g = p.geom
    i = k + 1
    n = {name: f'leg{i}_{name}' for name in LEG_LINKS}
    q = {angle: f'leg{i}_{angle}' for angle in IK_ORDER}
    r5, r19 = g.r_5[k], g.r_19[k]
    j9 = np.array([g.d7[k], g.d8[k], 0.0])  # in 6i
    j12 = np.array([g.d10[k], -g.d11[k], 0.0])  # in 9i
    j12_21 = np.array([-g.d13[k], -g.d22[k], 0.0])  # J12 - J21 in 21i (= 12i axes)
    foot = np.array([g.d14[k], -g.d22[k], 0.0])  # foot tip - J21 in 21i
    origin = np.zeros(3)

    def inertial(b: int, shift: F64 = origin) -> Inertial:
        return Inertial.of(g.m[k, b], g.c[k, b] + shift, g.I_cg[k, b])

    links = [
        Link(n['hip'], inertial(0), (sphere_at(origin, 1.5 * LINK_RADIUS, 'actuated'),
                                     cylinder_between(origin, r5, LINK_RADIUS, 'hip'),
                                     cylinder_between(r5, r19, LINK_RADIUS, 'hip'))),
        Link(n['upper_arm'], inertial(1), (cylinder_between(origin, j9, LINK_RADIUS, 'actuated'),
                                           sphere_at(origin, 1.2 * LINK_RADIUS, 'actuated'))),
        Link(n['lower_arm'], inertial(2), (cylinder_between(origin, (g.d20[k], 0.0, 0.0), LINK_RADIUS, 'actuated'),
                                           sphere_at(origin, 1.2 * LINK_RADIUS, 'actuated'))),
        Link(n['coupler'], inertial(3), (cylinder_between(origin, j12, LINK_RADIUS, 'passive'),
                                         sphere_at(origin, LINK_RADIUS, 'passive'))),
        Link(n['foot_link'], inertial(4, j12_21), (
            cylinder_between(origin, (0.0, -g.d22[k], 0.0), LINK_RADIUS, 'passive'),
            cylinder_between(j12_21, foot, LINK_RADIUS, 'passive'), sphere_at(origin, LINK_RADIUS, 'passive'))),
        Link(f'leg{i}_theta12_closure'),
        Link(f'leg{i}_foot_x'),
        Link(f'leg{i}_foot_y'),
        Link(f'leg{i}_foot', None, (sphere_at(origin, FOOT_RADIUS, 'foot'),)),
    ]

    def rev(name: str, parent: str, child: str, xyz: ArrayLike, axis: tuple[float, float, float]) -> Joint:
        return Joint(name, 'revolute', parent, child, Origin(vec3(xyz)), axis)

    joints = [
        rev(q['theta2'], module, n['hip'], g.r_h[k], _Z),
        rev(q['theta6'], n['hip'], n['upper_arm'], r5, _Y),
        rev(q['theta19'], n['hip'], n['lower_arm'], r19, _Y),
        rev(q['theta9'], n['upper_arm'], n['coupler'], j9, _Y),
        rev(q['theta12'], n['coupler'], f'leg{i}_theta12_closure', j12, _Y),
        rev(q['theta21'], n['lower_arm'], n['foot_link'], (g.d20[k], 0.0, 0.0), _Y),
        rev(q['theta15'], n['foot_link'], f'leg{i}_foot_x', foot, _X),
        rev(q['theta16'], f'leg{i}_foot_x', f'leg{i}_foot_y', origin, _Y),
        rev(q['theta17'], f'leg{i}_foot_y', f'leg{i}_foot', origin, _Z),
    ]
    return links, joints


def _module(p: OctopodParams, j: int) -> Link:
    body = p.modules[j]
    centre, size = module_box(p, j)
    return Link(f'module{j + 1}', Inertial.of(body.m, body.c, body.I), (
        Visual('box', vec3(size), Origin(vec3(centre)), 'module'),
        cylinder_between(np.zeros(3), p.r_s[j], 2 * LINK_RADIUS, 'module'),
        sphere_at(p.r_s[j], 2.5 * LINK_RADIUS, 'module')))


def octopod_robot(p: OctopodParams | None = None) -> Robot:
    """The URDF model of ``p`` (default: ``default_params()``); see the module docstring."""
    p = default_params() if p is None else p
    sx, sy, sz = SPHERICAL_JOINTS
    links = [_module(p, 0), Link('spherical12_link_x'), Link('spherical12_link_y'), Link('module2_spherical'),
             _module(p, 1)]
    joints = [Joint(sx, 'revolute', 'module1', 'spherical12_link_x', Origin(vec3(p.r_s[0])), _X),
              Joint(sy, 'revolute', 'spherical12_link_x', 'spherical12_link_y', Origin(), _Y),
              Joint(sz, 'revolute', 'spherical12_link_y', 'module2_spherical', Origin(), _Z),
              Joint('module2_spherical_to_module2', 'fixed', 'module2_spherical', 'module2',
                    Origin(vec3(-p.r_s[1])))]
    for j, legs in enumerate(MODULE_LEGS):
        for k in legs:
            leg_links, leg_joints = _leg(p, k, f'module{j + 1}')
            links += leg_links
            joints += leg_joints
    comment = ('Octopod walker (Silva Rico, UNAM 2009): GENERATED by octopod_ros.visuals.urdf from\n'
               'octopod_ros.core.OctopodParams; do not edit. Regenerate: python -m closed_chain_sim.visuals.generate\n'
               'Root link module1 (world -> module1 from /tf); five-bar loops cut at joint 12\n'
               '(leg<i>_theta12_closure).')
    return Robot('octopod', tuple(links), tuple(joints), MATERIALS, comment)


def octopod_urdf(p: OctopodParams | None = None) -> str:
    """The URDF text of ``p`` (what ``urdf/octopod.urdf`` holds for ``default_params()``)."""
    return to_xml(octopod_robot(p))


def module_joint_positions(R: ArrayLike) -> F64:
    """(..., 3) angles of :data:`SPHERICAL_JOINTS` from module rotations R (..., 2, 3, 3):
    Rx(a) Ry(b) Rz(c) = R_c1ᵀ R_c2 (the thesis' x–y′–z″ module convention, eq. 2.8) [rad]."""
    R = np.asarray(R, dtype=np.float64)
    return module_euler(np.swapaxes(R[..., 0, :, :], -1, -2) @ R[..., 1, :, :])


def urdf_joint_positions(theta: ArrayLike, R: ArrayLike) -> dict[str, F64]:
    """Every movable URDF joint's value: the 72 joint-state angles θ (..., 8, 9) in IK order and the
    spherical-joint angles of the module rotations R (..., 2, 3, 3) [rad]."""
    theta = np.asarray(theta, dtype=np.float64)
    flat = theta.reshape(*theta.shape[:-2], 72)
    out = {name: flat[..., n] for n, name in enumerate(JOINT_NAMES)}
    sph = module_joint_positions(R)
    out.update({name: sph[..., n] for n, name in enumerate(SPHERICAL_JOINTS)})
    return out


def tf_chain(p: OctopodParams, x: ArrayLike, R: ArrayLike) -> list[tuple[str, str, F64, F64]]:
    """The ``/tf`` transforms robot_state_publisher cannot derive from the joint states, for module
    CG positions x (2, 3) and rotations R (2, 3, 3): world → module1 and the spherical-joint chain
    module1 → module2_spherical. Each (parent, child, translation (3,), rotation (3, 3))."""
    x, R = np.asarray(x, dtype=np.float64), np.asarray(R, dtype=np.float64)
    a, b, c = module_joint_positions(R)
    zero = np.zeros(3)
    return [('world', 'module1', x[0], R[0]), ('module1', 'spherical12_link_x', p.r_s[0], Rx(a)),
            ('spherical12_link_x', 'spherical12_link_y', zero, Ry(b)),
            ('spherical12_link_y', 'module2_spherical', zero, Rz(c))]
