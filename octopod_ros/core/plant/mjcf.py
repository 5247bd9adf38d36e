"""MJCF text of the octopod, generated from the robot description (never a hand-typed copy).

Everything comes from :class:`~octopod_ros.core.OctopodParams` (Table 2.1 lengths, §3.3.2 masses,
CG positions and inertia tensors about the CG, ``L_s``), the ground plane and the plant settings.
The tree is the one of the Pinocchio oracle of the dynamics tests (bodies carry the thesis' body
frames, Silva Rico 2009 §3.2):

* ``module1``: free joint, body frame = c1 (origin at its CG); ``module2``: ball joint at the
  spherical joint (−L_s, 0, 0) of c1, body frame at the joint with the axes of c2, CG at
  (−L_s, 0, 0) of that frame (site ``module2_cg``);
* per leg i (``leg<i>_``): hinge z ``theta2`` at r_h (body b3, frame 2i) → hinge y ``theta6`` at
  (d4, d5, d3) (b4, 6i) → hinge y ``theta9`` at (d7, d8, 0) (b6, 9i) → hinge y ``theta12`` at
  (d10, −d11, 0) (b7, 12i); and hinge y ``theta19`` at (d4, d5, d3 − d18) of 2i (b5, 19i);
* five-bar loop: ``<connect site1= site2=>`` of joint 21 on b7, (d13, d22, 0) in 12i, and on b5,
  (d20, 0, 0) in 19i (θ21 is the relative angle there, no body of its own); the connect's
  component along the leg-plane normal y_2i is identically satisfied (all five-bar axes are
  parallel);
* foot: site ``leg<i>_foot`` and a contact sphere centred at the tip (d13 + d14, 0, 0) of 12i;
  the sphere cannot transmit a moment (condim 3), like the thesis' spherical foot joint 17i;
* 24 drives ``leg<i>_theta{2,6,19}``: affine-bias actuators τ = ctrl − Kp q − Kd q̇, so that
  ctrl = τ_ff + Kp q* + Kd q̇* gives the PD law of :class:`~.settings.DriveGains` (Kp = Kd = 0:
  a plain torque motor);
* ground (:func:`ground_xml`): a plane with normal n lowered by the foot radius r along n, a
  sphere of radius ρ − r, or a height field sampling the surface lowered by r (its heights in
  the ``<hfield elevation>`` attribute, so the text alone is the whole model).
* payload (``PlantSettings.payload``): a point mass in a body welded to module 1 (no joint).

Joint, body, site and actuator names are the project's (``leg3_theta19``…), so the MJCF reads
next to the thesis and the ROS messages. Only the feet and the ground collide.
"""

from __future__ import annotations

import numpy as np

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.core.types import F64
from octopod_ros.core import LEG_MODULE, OctopodParams

from .ground import Ground, GroundPlane, GroundSphere
from .heightfield import GroundHeightField
from .settings import DriveGains, PlantSettings

__all__ = ['ACTUATED_TREE', 'HFIELD_BASE', 'TREE_JOINTS', 'ground_xml', 'octopod_mjcf']

TREE_JOINTS: tuple[str, ...] = ('theta2', 'theta6', 'theta19', 'theta9', 'theta12')
"""The hinge joints of a leg in the MuJoCo tree; the first three are the actuated ones."""
ACTUATED_TREE = 3
"""``TREE_JOINTS[:3]`` = ``ACTUATED`` (θ2, θ6, θ19), torque order τ1i, τ2i, τ3i."""
HFIELD_BASE = 0.1
"""Depth of a height field's base below its lowest sample [m] (MuJoCo's hfield ``size[3]``)."""
GROUND_ATTRS = 'contype="0" conaffinity="1" condim="3"'
GROUND_RGBA = 'rgba="0.8 0.8 0.75 1"'


def _v(*xs: float) -> str:
    """Numbers as MJCF text, exact (repr round-trips a float64)."""
    return ' '.join(repr(float(x)) for x in xs)


def _inertial(c: F64, m: float, I: F64) -> str:
    """``<inertial>`` of a body: CG ``c`` in the body frame, full tensor ``I`` about the CG."""
    full = _v(I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2])
    return f'<inertial pos="{_v(*c)}" mass="{float(m)!r}" fullinertia="{full}"/>'


def _leg(params: OctopodParams, i: int, offset: F64) -> str:
    """The bodies of leg ``i`` (0-based), hip at ``offset + r_h`` in its module's body frame."""
    g = params.geom
    n = f'leg{i + 1}'

    def body(k: int) -> str:
        return _inertial(g.c[i, k], g.m[i, k], g.I_cg[i, k])

    tip = _v(g.d13[i] + g.d14[i], 0.0, 0.0)
    return f"""
      <body name="{n}_b3" pos="{_v(*(offset + g.r_h[i]))}">
        <joint name="{n}_theta2" axis="0 0 1"/>{body(0)}
        <geom class="link" fromto="0 0 0 {_v(*g.r_5[i])}"/>
        <body name="{n}_b4" pos="{_v(*g.r_5[i])}">
          <joint name="{n}_theta6" axis="0 1 0"/>{body(1)}
          <geom class="link" fromto="0 0 0 {_v(g.d7[i], g.d8[i], 0.0)}"/>
          <body name="{n}_b6" pos="{_v(g.d7[i], g.d8[i], 0.0)}">
            <joint name="{n}_theta9" axis="0 1 0"/>{body(3)}
            <geom class="link" fromto="0 0 0 {_v(g.d10[i], -g.d11[i], 0.0)}"/>
            <body name="{n}_b7" pos="{_v(g.d10[i], -g.d11[i], 0.0)}">
              <joint name="{n}_theta12" axis="0 1 0"/>{body(4)}
              <geom class="link" fromto="0 0 0 {tip}"/>
              <site name="{n}_j21_on_b7" pos="{_v(g.d13[i], g.d22[i], 0.0)}"/>
              <site name="{n}_foot" pos="{tip}"/>
              <geom name="{n}_foot" class="foot" pos="{tip}"/>
            </body>
          </body>
        </body>
        <body name="{n}_b5" pos="{_v(*g.r_19[i])}">
          <joint name="{n}_theta19" axis="0 1 0"/>{body(2)}
          <geom class="link" fromto="0 0 0 {_v(g.d20[i], 0.0, 0.0)}"/>
          <site name="{n}_j21_on_b5" pos="{_v(g.d20[i], 0.0, 0.0)}"/>
        </body>
      </body>"""


def _payload(settings: PlantSettings) -> str:
    """A body welded to module 1 that carries the payload's mass (no geom: it does not collide)."""
    load = settings.payload
    if load is None:
        return ''
    small = 1e-6 * load.mass  # a point mass; MuJoCo needs a positive inertia
    return (f'\n      <body name="payload" pos="{_v(*load.offset)}">'
            f'<inertial pos="0 0 0" mass="{float(load.mass)!r}" diaginertia="{_v(small, small, small)}"/></body>')


def ground_xml(ground: Ground, foot_radius: float, contact: str) -> tuple[str, str]:
    """The ``<asset>`` entries and the ``<geom name="ground">`` of a ground, lowered by the foot radius.

    Args:
        ground: a plane, a sphere or a height field (:func:`~.ground.plant_ground`).
        foot_radius: r [m]; a height field must have been sampled for the same r.
        contact: the contact attributes (friction, solref, solimp) of the feet and the ground.

    Raises:
        ParameterError: a height field sampled for another foot radius.
    """
    if isinstance(ground, GroundPlane):
        pos = ground.origin - foot_radius * ground.normal
        return '', (f'<geom name="ground" type="plane" size="0 0 0.05" pos="{_v(*pos)}" zaxis="{_v(*ground.normal)}" '
                    f'{GROUND_ATTRS} {contact} {GROUND_RGBA}/>')
    if isinstance(ground, GroundSphere):
        return '', (f'<geom name="ground" type="sphere" size="{float(ground.radius - foot_radius)!r}" '
                    f'pos="{_v(*ground.centre)}" {GROUND_ATTRS} {contact} {GROUND_RGBA}/>')
    if not isinstance(ground, GroundHeightField):
        msg = f'ground: expected a plane, a sphere or a height field, got {type(ground).__name__}'
        raise ParameterError(msg)
    if ground.foot_radius != foot_radius:
        msg = (f'ground: the height field was sampled for a foot radius of {ground.foot_radius!r} m, the plant '
               f'uses {foot_radius!r} m: build it with plant_ground(..., foot_radius=settings.foot_radius)')
        raise ParameterError(msg)
    e = ground.elevation
    ny, nx = e.shape
    lo, hi = float(e.min()), float(e.max())
    r = ground.region
    (lx, ly) = r.size
    # MJCF lists the rows from +y down (the first row is the far edge) and normalises the values to
    # [0, 1]; the geom's z is the lowest sample and size[2] the range, so every sample is restored.
    values = ' '.join(repr(float(v)) for v in e[::-1].ravel())
    asset = (f'<hfield name="ground" nrow="{ny}" ncol="{nx}" '
             f'size="{_v(0.5 * lx, 0.5 * ly, max(hi - lo, 1e-9), HFIELD_BASE)}" elevation="{values}"/>')
    at = _v(0.5 * (r.x_min + r.x_max), 0.5 * (r.y_min + r.y_max), lo)
    geom = f'<geom name="ground" type="hfield" hfield="ground" pos="{at}" {GROUND_ATTRS} {contact} {GROUND_RGBA}/>'
    return asset, geom


def octopod_mjcf(params: OctopodParams, ground: Ground, settings: PlantSettings | None = None,
                 gains: DriveGains | None = None) -> str:
    """The MJCF model of the octopod on ``ground`` (see the module docstring for the tree).

    Args:
        params: robot description (the same object the IK and the dynamics use).
        ground: the walking surface as a plane, a sphere or a height field (:func:`~.ground.plant_ground`).
        settings: MuJoCo options, contacts, loop closures (default :class:`PlantSettings`).
        gains: drive gains written into the actuators (default :class:`DriveGains`).

    Returns:
        The MJCF text (``mujoco.MjModel.from_xml_string`` compiles it). The default pose (qpos0)
        is module 1 at height ``params.body_height`` with every joint at zero; the plant sets the
        planned initial configuration itself.
    """
    s = PlantSettings() if settings is None else settings
    dg = DriveGains() if gains is None else gains
    legs: dict[int, list[str]] = {0: [], 1: []}
    for i in range(8):
        offset = np.zeros(3) if LEG_MODULE[i] == 0 else -params.r_s[1]
        legs[LEG_MODULE[i]].append(_leg(params, i, offset))
    m_mod, I_mod = params.module_mass(), params.module_inertia()
    r = s.foot_radius
    contact = (f'friction="{_v(s.friction, 0.0, 0.0)}" solref="{_v(*s.contact_solref)}" '
               f'solimp="{_v(*s.contact_solimp)}"')
    asset, ground_geom = ground_xml(ground, r, contact)
    loops = '\n'.join(
        f'    <connect name="leg{i + 1}_loop" site1="leg{i + 1}_j21_on_b7" site2="leg{i + 1}_j21_on_b5" '
        f'solref="{_v(*s.loop_solref)}" solimp="{_v(*s.loop_solimp)}"/>' for i in range(8))
    limit = '' if dg.effort_limit is None else f' forcerange="{_v(-dg.effort_limit, dg.effort_limit)}"'
    kp, kd = dg.kp_per_type, dg.kd_per_type
    drives = '\n'.join(
        f'    <general name="leg{i + 1}_{j}" joint="leg{i + 1}_{j}" gainprm="1" biastype="affine" '
        f'biasprm="{_v(0.0, -kp[k], -kd[k])}"{limit}/>'
        for i in range(8) for k, j in enumerate(TREE_JOINTS[:ACTUATED_TREE]))
    return f"""<mujoco model="octopod">
  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>
  <option timestep="{s.timestep!r}" gravity="{_v(0.0, 0.0, -params.g)}" integrator="{s.integrator}"
          cone="{s.cone}" impratio="{float(s.impratio)!r}" solver="Newton"
          iterations="{s.solver_iterations}" tolerance="{float(s.solver_tolerance)!r}"
          noslip_iterations="{s.noslip_iterations}"/>
  <default>
    <joint type="hinge" damping="0" armature="0"/>
    <geom contype="0" conaffinity="0"/>
    <default class="link">
      <geom type="capsule" size="0.006" rgba="0.55 0.6 0.7 1" group="1"/>
    </default>
    <default class="foot">
      <geom type="sphere" size="{r!r}" contype="1" conaffinity="0" condim="3" {contact} rgba="0.2 0.2 0.2 1"/>
    </default>
  </default>
  <asset>
    {asset}
  </asset>
  <worldbody>
    {ground_geom}
    <body name="module1" pos="{_v(0.0, 0.0, params.body_height)}">
      <freejoint name="module1"/>{_inertial(np.zeros(3), m_mod[0], I_mod[0])}
      <geom type="box" size="0.12 0.1 0.02" rgba="0.3 0.45 0.7 0.6" group="1"/>
      <site name="module1_cg"/>{_payload(s)}{''.join(legs[0])}
      <body name="module2" pos="{_v(*params.r_s[0])}">
        <joint name="module2" type="ball"/>{_inertial(-params.r_s[1], m_mod[1], I_mod[1])}
        <geom type="box" size="0.12 0.1 0.02" pos="{_v(*-params.r_s[1])}" rgba="0.7 0.45 0.3 0.6" group="1"/>
        <site name="module2_cg" pos="{_v(*-params.r_s[1])}"/>{''.join(legs[1])}
      </body>
    </body>
  </worldbody>
  <equality>
{loops}
  </equality>
  <actuator>
{drives}
  </actuator>
</mujoco>
"""
