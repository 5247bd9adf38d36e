"""A small URDF writer: links with inertials and simple visuals, joints (with mimic), one XML text.

Numpy only (no rclpy, no rosbags). The robots' generators (``diamond_ros.visuals.urdf``,
``octopod_ros.visuals.urdf``) build a :class:`Robot` from their description objects; the text is
deterministic (floats as Python's shortest round-trip ``repr``), so the committed files under
``urdf/`` can be compared byte for byte with a fresh generation (docs/decisions/visuals-urdf-generated.md).

URDF conventions (ROS wiki "urdf/XML"): a joint's child frame is ``T_parent · T_origin ·
motion(axis, q)``; ``rpy`` is roll–pitch–yaw, ``R = Rz(yaw) Ry(pitch) Rx(roll)``; an inertial
is the mass, the CG in the link frame and the 3 × 3 tensor about the CG in the link axes.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from closed_chain_sim.core.types import F64

Vec3 = tuple[float, float, float]
ZERO: Vec3 = (0.0, 0.0, 0.0)


def vec3(v: ArrayLike) -> Vec3:
    """Three floats of a length-3 array (−0.0 normalised to 0.0)."""
    a = np.asarray(v, dtype=np.float64).reshape(3)
    return (float(a[0]) + 0.0, float(a[1]) + 0.0, float(a[2]) + 0.0)


@dataclass(frozen=True)
class Origin:
    """``<origin xyz rpy>``: translation [m] and roll–pitch–yaw [rad]."""

    xyz: Vec3 = ZERO
    rpy: Vec3 = ZERO


@dataclass(frozen=True)
class Inertial:
    """Mass [kg], CG in the link frame [m], inertia about the CG in the link axes [kg m²]."""

    mass: float
    com: Vec3
    inertia: tuple[Vec3, Vec3, Vec3]

    @classmethod
    def of(cls, mass: float, com: ArrayLike, inertia: ArrayLike) -> Inertial:
        """From arrays (the tensor is symmetrised exactly from its upper triangle)."""
        I = np.asarray(inertia, dtype=np.float64).reshape(3, 3)
        rows = (vec3(I[0]), (float(I[0, 1]), float(I[1, 1]), float(I[1, 2])),
                (float(I[0, 2]), float(I[1, 2]), float(I[2, 2])))
        return cls(float(mass), vec3(com), rows)


@dataclass(frozen=True)
class Visual:
    """One ``<visual>``: ``shape`` 'cylinder' (radius, length), 'box' (x, y, z) or 'sphere' (radius,)."""

    shape: str
    size: tuple[float, ...]
    origin: Origin = Origin()
    material: str = 'grey'


@dataclass(frozen=True)
class Link:
    """A link; ``inertial`` None for a massless frame (a cut or a tool point)."""

    name: str
    inertial: Inertial | None = None
    visuals: tuple[Visual, ...] = ()


@dataclass(frozen=True)
class Mimic:
    """``<mimic joint multiplier offset>``: q = multiplier · q_joint + offset."""

    joint: str
    multiplier: float = 1.0
    offset: float = 0.0


@dataclass(frozen=True)
class Joint:
    """A joint: ``kind`` 'revolute', 'continuous' or 'fixed'; ``axis`` in the joint frame."""

    name: str
    kind: str
    parent: str
    child: str
    origin: Origin = Origin()
    axis: Vec3 = (0.0, 0.0, 1.0)
    mimic: Mimic | None = None


@dataclass(frozen=True)
class Robot:
    """A whole URDF: links, joints, materials (name → RGBA), and a comment put at the top."""

    name: str
    links: tuple[Link, ...]
    joints: tuple[Joint, ...]
    materials: dict[str, tuple[float, float, float, float]] = field(default_factory=dict)
    comment: str = ''

    def joint(self, name: str) -> Joint:
        """The joint called ``name``.

        Raises:
            KeyError: no such joint (the valid names are listed).
        """
        for j in self.joints:
            if j.name == name:
                return j
        msg = f'no joint {name!r}; joints: {[j.name for j in self.joints]}'
        raise KeyError(msg)


def _num(x: float) -> str:
    return repr(float(x) + 0.0)


def _nums(xs: Sequence[float]) -> str:
    return ' '.join(_num(x) for x in xs)


def _origin(parent: ET.Element, o: Origin) -> None:
    ET.SubElement(parent, 'origin', xyz=_nums(o.xyz), rpy=_nums(o.rpy))


def to_xml(robot: Robot) -> str:
    """The URDF text (UTF-8, two-space indented, one trailing newline)."""
    root = ET.Element('robot', name=robot.name)
    for name, rgba in robot.materials.items():
        mat = ET.SubElement(root, 'material', name=name)
        ET.SubElement(mat, 'color', rgba=_nums(rgba))
    for link in robot.links:
        el = ET.SubElement(root, 'link', name=link.name)
        if link.inertial is not None:
            inertial = ET.SubElement(el, 'inertial')
            ET.SubElement(inertial, 'origin', xyz=_nums(link.inertial.com), rpy='0 0 0')
            ET.SubElement(inertial, 'mass', value=_num(link.inertial.mass))
            I = link.inertial.inertia
            ET.SubElement(inertial, 'inertia', ixx=_num(I[0][0]), ixy=_num(I[0][1]), ixz=_num(I[0][2]),
                          iyy=_num(I[1][1]), iyz=_num(I[1][2]), izz=_num(I[2][2]))
        for vis in link.visuals:
            v = ET.SubElement(el, 'visual')
            _origin(v, vis.origin)
            geom = ET.SubElement(v, 'geometry')
            if vis.shape == 'cylinder':
                ET.SubElement(geom, 'cylinder', radius=_num(vis.size[0]), length=_num(vis.size[1]))
            elif vis.shape == 'box':
                ET.SubElement(geom, 'box', size=_nums(vis.size))
            elif vis.shape == 'sphere':
                ET.SubElement(geom, 'sphere', radius=_num(vis.size[0]))
            else:
                msg = f'visual of {link.name}: unknown shape {vis.shape!r} (cylinder, box, sphere)'
                raise ValueError(msg)
            ET.SubElement(v, 'material', name=vis.material)
    for j in robot.joints:
        el = ET.SubElement(root, 'joint', name=j.name, type=j.kind)
        _origin(el, j.origin)
        ET.SubElement(el, 'parent', link=j.parent)
        ET.SubElement(el, 'child', link=j.child)
        if j.kind != 'fixed':
            ET.SubElement(el, 'axis', xyz=_nums(j.axis))
        if j.kind == 'revolute':  # URDF requires limits on revolute joints: the full turn, unwrapped
            ET.SubElement(el, 'limit', lower=_num(-1e3), upper=_num(1e3), effort='0', velocity='0')
        if j.mimic is not None:
            ET.SubElement(el, 'mimic', joint=j.mimic.joint, multiplier=_num(j.mimic.multiplier),
                          offset=_num(j.mimic.offset))
    ET.indent(root, space='  ')
    header = '<?xml version="1.0" encoding="utf-8"?>\n'
    comment = ''.join(f'<!-- {line} -->\n' for line in robot.comment.splitlines())
    return header + comment + ET.tostring(root, encoding='unicode') + '\n'


# ---------------------------------------------------------------------------------------------
# geometry helpers
# ---------------------------------------------------------------------------------------------
def rpy_z_to(direction: ArrayLike) -> Vec3:
    """Roll–pitch–yaw of a rotation taking +z to ``direction`` (roll 0: pitch, then yaw)."""
    u = np.asarray(direction, dtype=np.float64)
    u = u / np.linalg.norm(u)
    pitch = math.acos(max(-1.0, min(1.0, float(u[2]))))
    yaw = math.atan2(float(u[1]), float(u[0])) if math.hypot(float(u[0]), float(u[1])) > 1e-15 else 0.0
    return (0.0, pitch, yaw)


def cylinder_between(a: ArrayLike, b: ArrayLike, radius: float, material: str = 'grey') -> Visual:
    """A cylinder visual from point ``a`` to point ``b`` of the link frame [m]."""
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    length = float(np.linalg.norm(b - a))
    return Visual('cylinder', (radius, length), Origin(vec3(0.5 * (a + b)), rpy_z_to(b - a)), material)


def sphere_at(p: ArrayLike, radius: float, material: str = 'grey') -> Visual:
    """A sphere visual centred at ``p`` of the link frame [m]."""
    return Visual('sphere', (radius,), Origin(vec3(p)), material)


def rod_inertia(izz: float, iyy: float, mass: float, radius: float) -> F64:
    """A planar bar's tensor about its CG (bar along x): the thesis' in-plane I about z, the same
    about y (slender bar), a solid cylinder of the drawn radius about its axis x (m r² / 2)."""
    return np.diag([0.5 * mass * radius**2, iyy, izz])
