"""Parameters, topics and message conversions shared by the octopod nodes.

One parameter tuple and one builder for the walk plan (trajectory and gait nodes), one for the
robot description (IK and dynamics nodes), and the ReferencePoint <-> array conversions. Frames:
everything in ``world`` (REP-103, z up), module orientations as quaternions (x, y, z, w) of
``R_cj^0`` (scipy ``Rotation``). Legs are ``leg1``..``leg8`` in topics and messages, 0..7 in arrays.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np
from scipy.spatial.transform import Rotation

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.runtime.messages import header, pose_stamped, vector3
from closed_chain_sim.runtime.sim_node import ParamSpec
from closed_chain_sim.runtime.ticks import stamp
from closed_chain_sim_msgs.msg import ReferencePoint
from octopod_ros.core import (
    Curve,
    GaitParams,
    OctopodParams,
    Plan,
    Surface,
    WalkConfig,
    circle,
    default_params,
    line,
    load_params,
    plan_walk,
)

#: built-in tracking curves (parameter ``curve`` = one name); γ is arc length for 'line' and the
#: angle for 'circle' (spec §5.9; circle of radius 1.5 m as in test_plan)
CURVES = {'line': line, 'circle': lambda: circle(1.5)}

L_S = ParamSpec('L_s', 0.22, 'CG <-> spherical joint distance (the plan and the robot description)', unit='m',
                gt=0.0)
PLAN_PARAMS = (
    ParamSpec('surface', 'z', 'Walking surface F(x, y, z) = 0 as an expression (default: the plane z = 0)'),
    ParamSpec('curve', ['line'], "Tracked curve: one built-in name ('line': the thesis 3 m line, "
                                 "'circle') or three expressions [x, y, z] in gamma"),
    ParamSpec('gamma_f', 3.0, 'End value of the curve parameter gamma (starts at 0)', gt=0.0),
    ParamSpec('duration', 40.0, 'Walk duration t_f, a whole number of ticks', unit='s', gt=0.0),
    ParamSpec('body_height', 0.2, 'CG height above the surface along the normal', unit='m', gt=0.0),
    L_S,
    ParamSpec('rate_hz', 100.0, 'Tick rate; must equal the clock rate', unit='Hz', gt=0.0),
)
GAIT_PARAMS = (
    ParamSpec('stride', 0.10, 'Body arc length per step (shrunk to a whole number of steps)', unit='m', gt=0.0),
    ParamSpec('h_sw', 0.04, 'Swing apex height above the chord', unit='m', ge=0.0),
    ParamSpec('beta', 0.0, 'Tilt of the swing plane about the chord', unit='rad', gt=-math.pi / 2, lt=math.pi / 2,
              constraint='|beta| < pi/2'),
)
ROBOT_PARAMS = (
    L_S,
    ParamSpec('robot_description', '', 'Robot description YAML (load_params); empty: default_params()'),
)


def _named(name: str, value: Any, build: Any) -> Any:
    """``build()`` with a ParameterError re-raised naming the parameter."""
    try:
        return build()
    except ParameterError as err:
        msg = f'parameter {name} = {value!r}: {err}'
        raise ParameterError(msg) from err


def curve_from_param(value: Any) -> Curve:
    """The curve of parameter ``curve``: ``[name]`` of :data:`CURVES` or ``[x, y, z]`` in gamma.

    Raises:
        ParameterError: unknown name (valid ones listed), wrong length or a bad expression.
    """
    items = [value] if isinstance(value, str) else list(value)
    if len(items) == 1:
        if items[0] not in CURVES:
            msg = f'parameter curve = {items!r}: unknown built-in curve {items[0]!r}; valid: {sorted(CURVES)}'
            raise ParameterError(msg)
        return CURVES[items[0]]()
    if len(items) != 3 or not all(isinstance(c, str) for c in items):
        msg = f'parameter curve = {items!r}: expected one built-in name or three expressions [x, y, z]'
        raise ParameterError(msg)
    return _named('curve', items, lambda: Curve(*items))


def gait_from_params(values: dict[str, Any]) -> GaitParams:
    """Gait parameters (defaults where the node has no gait parameters)."""
    d = GaitParams()
    return GaitParams(stride=values.get('stride', d.stride), h_sw=values.get('h_sw', d.h_sw),
                      beta=values.get('beta', d.beta))


def walk_config(values: dict[str, Any]) -> WalkConfig:
    """The :class:`WalkConfig` of the plan (and gait) parameters, checked against their specs.

    Raises:
        ParameterError: a value outside its spec, a bad surface or curve expression, or a duration
            that is not a whole number of ticks (the parameter named).
    """
    specs = (*PLAN_PARAMS, *GAIT_PARAMS)
    values = {**values, **{s.name: s.validate(values[s.name]) for s in specs if s.name in values}}
    surface = _named('surface', values['surface'], lambda: Surface(values['surface']))
    curve = curve_from_param(values['curve'])
    return _named('duration', values['duration'], lambda: WalkConfig(
        surface=surface, curve=curve, gamma_f=values['gamma_f'], duration=values['duration'],
        rate_hz=values['rate_hz'], robot=default_params(L_s=values['L_s'], body_height=values['body_height']),
        gait=gait_from_params(values)))


def walk_plan(values: dict[str, Any]) -> Plan:
    """The whole-walk plan of the node parameters (built once at start-up).

    Raises:
        ParameterError: a bad parameter (named) or a geometry the planner refuses.
        SingularityError: module 2 tangent to the joint sphere, or pitch ±90°.
    """
    return plan_walk(walk_config(values))


def robot_params(values: dict[str, Any]) -> OctopodParams:
    """The robot description of the node parameters (``L_s`` overrides the file's)."""
    L_s = values['L_s']
    path = values['robot_description']
    if not path:
        return default_params(L_s=L_s)
    from octopod_ros.core.params import replace

    try:
        p = _named('robot_description', path, lambda: load_params(path))
    except OSError as err:  # missing or unreadable file: a user error naming the parameter
        msg = f'parameter robot_description = {path!r}: cannot read it: {err.strerror or err}'
        raise ParameterError(msg) from err
    return replace(p, L_s=L_s)


def plan_tick(plan: Plan, t_ns: int) -> int | None:
    """Index of the plan sample at tick ``t_ns``, or None past the end / off the grid."""
    dt = plan.config.dt_ns
    if t_ns % dt:
        return None
    k = t_ns // dt
    return k if 0 <= k < plan.n else None


def plan_tick_or_report(node: Any, plan: Plan, t_ns: int, who: str) -> int | None:
    """:func:`plan_tick`, reporting an off-plan tick on ``node``'s diagnostics (None then)."""
    k = plan_tick(plan, t_ns)
    if k is None:
        node.diagnostics.error(f'{who}: tick t = {t_ns * 1e-9:.3f} s is off the plan '
                               f'(dt = {plan.config.dt_ns} ns, {plan.n} samples): '
                               f'rate_hz must equal the clock rate', stamp(t_ns))
    return k


def run_name_of(values: dict[str, Any]) -> str:
    """Label of the walk in messages, e.g. ``'line_z'``."""
    curve = values['curve']
    curve = curve[0] if len(curve) == 1 else 'curve'
    return f"{curve}_{values['surface']}"


# --------------------------------------------------------------------- conversions
def quat_xyzw(R: Any) -> np.ndarray:
    """Unit quaternion (x, y, z, w) of a rotation matrix."""
    return Rotation.from_matrix(np.asarray(R)).as_quat()


def module_point_msg(t_ns: int, x: Any, R: Any, v: Any, omega: Any, a: Any, alpha: Any,
                     s: tuple[float, float, float], name: str) -> ReferencePoint:
    """A module CG reference: pose (x, R), twist (v, ω), acceleration (a, α), world axes."""
    msg = ReferencePoint(header=header(t_ns), trajectory=name, s=float(s[0]), s_dot=float(s[1]),
                         s_ddot=float(s[2]))
    msg.pose = pose_stamped(t_ns, x, quat_xyzw(R)).pose
    msg.velocity.linear, msg.velocity.angular = vector3(v), vector3(omega)
    msg.acceleration.linear, msg.acceleration.angular = vector3(a), vector3(alpha)
    return msg


def foot_point_msg(t_ns: int, p: Any, v: Any, a: Any, s: tuple[float, float, float], name: str
                   ) -> ReferencePoint:
    """A foot-tip target: position, linear velocity and acceleration (identity orientation)."""
    msg = ReferencePoint(header=header(t_ns), trajectory=name, s=float(s[0]), s_dot=float(s[1]),
                         s_ddot=float(s[2]))
    msg.pose = pose_stamped(t_ns, p).pose
    msg.velocity.linear = vector3(v)
    msg.acceleration.linear = vector3(a)
    return msg


def _xyz(v: Any) -> list[float]:
    return [v.x, v.y, v.z]


class ModuleArrays(NamedTuple):
    """Both modules of one tick as core arrays (world axes)."""

    x: np.ndarray  # (2, 3)
    R: np.ndarray  # (2, 3, 3)
    v: np.ndarray
    omega: np.ndarray
    a: np.ndarray
    alpha: np.ndarray


def module_arrays(msgs: list[ReferencePoint]) -> ModuleArrays:
    """(module 1, module 2) reference points -> arrays."""
    q = np.array([[m.pose.orientation.x, m.pose.orientation.y, m.pose.orientation.z, m.pose.orientation.w]
                  for m in msgs])
    return ModuleArrays(
        x=np.array([[m.pose.position.x, m.pose.position.y, m.pose.position.z] for m in msgs]),
        R=Rotation.from_quat(q).as_matrix(),
        v=np.array([_xyz(m.velocity.linear) for m in msgs]),
        omega=np.array([_xyz(m.velocity.angular) for m in msgs]),
        a=np.array([_xyz(m.acceleration.linear) for m in msgs]),
        alpha=np.array([_xyz(m.acceleration.angular) for m in msgs]))


def pose_arrays(msgs: list[Any]) -> tuple[np.ndarray, np.ndarray]:
    """``PoseStamped`` messages -> positions (n, 3) and rotation matrices (n, 3, 3)."""
    x = np.array([[m.pose.position.x, m.pose.position.y, m.pose.position.z] for m in msgs])
    q = np.array([[m.pose.orientation.x, m.pose.orientation.y, m.pose.orientation.z, m.pose.orientation.w]
                  for m in msgs])
    return x, Rotation.from_quat(q).as_matrix()


def foot_arrays(msgs: list[ReferencePoint]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Eight foot targets -> positions, velocities, accelerations (8, 3)."""
    return (np.array([[m.pose.position.x, m.pose.position.y, m.pose.position.z] for m in msgs]),
            np.array([_xyz(m.velocity.linear) for m in msgs]),
            np.array([_xyz(m.acceleration.linear) for m in msgs]))

