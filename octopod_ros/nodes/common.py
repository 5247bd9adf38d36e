"""Core builders and message conversions shared by the octopod nodes.

The walk plan of the plan and gait parameters (trajectory, gait and visuals nodes), the robot
description of its parameters (every node that models the robot; the declarations are in
:mod:`octopod_ros.specs`), and the message <-> array conversions (BodyReferences
of the two modules, FootTargets of the eight feet). Frames: everything in ``world`` (REP-103, z up),
module orientations as quaternions (x, y, z, w) of ``R_cj^0`` (scipy ``Rotation``). Legs are
``leg1``..``leg8`` in topics and messages, 0..7 in arrays.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Callable, Mapping, Sequence
from typing import Literal, NamedTuple, TypeVar, cast

import numpy as np
from geometry_msgs.msg import PoseStamped
from numpy.typing import ArrayLike
from scipy.spatial.transform import Rotation

from closed_chain_sim.core.errors import ParameterError, ShapeError
from closed_chain_sim.core.spatial import quaternions
from closed_chain_sim.core.validate import check_names
from closed_chain_sim.runtime.clock.ticks import stamp
from closed_chain_sim.runtime.nodes.sim_node import SimNode
from closed_chain_sim.runtime.wire.messages import float64_array, float64_seq, header
from closed_chain_sim.spec.param import ParamValue, ParamValues, validate_values
from closed_chain_sim_msgs.msg import BodyReferences, FootTargets
from octopod_ros import specs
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
from octopod_ros.core.planning.styles import gait_style
from octopod_ros.topics import LEG_NAMES, MODULE_NAMES

T = TypeVar('T')

#: built-in tracking curves (parameter ``curve`` = one name of ``specs.CURVE_NAMES``); γ is arc
#: length for 'line' and the angle for 'circle' (the thesis walk is a 3 m line, Silva Rico 2009;
#: circle of radius 1.5 m as in test_plan)
CURVES: dict[str, Callable[[], Curve]] = {'line': line, 'circle': lambda: circle(1.5)}
#: the parameters of a walk plan: the plan's and the gait's
WALK_PARAMS = (*specs.PLAN_PARAMS, *specs.GAIT_PARAMS)


def _named(name: str, value: object, build: Callable[[], T]) -> T:
    """``build()`` with a ParameterError re-raised naming the parameter."""
    try:
        return build()
    except ParameterError as err:
        msg = f'parameter {name} = {value!r}: {err}'
        raise ParameterError(msg) from err


def curve_from_param(value: str | Sequence[str]) -> Curve:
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
    x, y, z = items
    return _named('curve', items, lambda: Curve(x, y, z))


def gait_from_params(values: ParamValues) -> GaitParams:
    """Gait parameters of the gait style (defaults where the node has no gait parameters); the
    balanced style keeps its own swing height unless ``h_sw`` is set to another value than the
    thesis' default (docs/octopod-balance.md); ``foot_center`` '' keeps the style's foothold centre."""
    style = gait_style(values.get(specs.GAIT_STYLE)).gait
    h_sw = values.get(specs.H_SW)
    center = values.get(specs.FOOT_CENTER) or style.center  # '': the style's
    return dataclasses.replace(style, stride=values.get(specs.STRIDE), beta=values.get(specs.BETA),
                               h_sw=style.h_sw if h_sw == specs.H_SW.default else h_sw,
                               center=cast(Literal['module', 'gravity'], center))


def walk_config(values: ParamValues) -> WalkConfig:
    """The :class:`WalkConfig` of the plan (and gait) parameters.

    Raises:
        ParameterError: a bad surface or curve expression, or a duration that is not a whole
            number of ticks (the parameter named).
    """
    surface_text = values.get(specs.SURFACE)
    surface = _named('surface', surface_text, lambda: Surface(surface_text))
    curve = curve_from_param(values.get(specs.CURVE))
    robot = default_params(L_s=values.get(specs.L_S), body_height=values.get(specs.BODY_HEIGHT))
    return _named('duration', values.get(specs.DURATION), lambda: WalkConfig(
        surface=surface, curve=curve, gamma_f=values.get(specs.GAMMA_F), duration=values.get(specs.DURATION),
        rate_hz=values.get(specs.RATE_HZ), robot=robot, gait=gait_from_params(values),
        timing=gait_style(values.get(specs.GAIT_STYLE)).timing))


def walk_plan(values: ParamValues) -> Plan:
    """The whole-walk plan of the node parameters (built once at start-up).

    The nodes of one process that plan the same walk (trajectory, gait, visuals, and the runner's
    parameter check before them) share one plan: it is a function of the plan and gait values
    alone, and read-only (docs/decisions/speed-plan-once-per-process.md).

    Raises:
        ParameterError: a bad parameter (named) or a geometry the planner refuses.
        SingularityError: module 2 tangent to the joint sphere, or pitch ±90°.
    """
    return _plan_of(tuple((s.name, values.get(s)) for s in WALK_PARAMS))


def plan_of(parameters: Mapping[str, object]) -> Plan:
    """The plan of node parameters given by name (e.g. a graph node's; the others at their
    defaults): what the trajectory and gait nodes plan with them.

    Raises:
        ParameterError: a bad parameter (named) or a geometry the planner refuses.
    """
    names = {s.name for s in WALK_PARAMS}
    return walk_plan(validate_values(WALK_PARAMS, {k: v for k, v in parameters.items() if k in names}))


@functools.lru_cache(maxsize=4)
def _plan_of(key: tuple[tuple[str, ParamValue], ...]) -> Plan:
    return plan_walk(walk_config(ParamValues(dict(key))))


def robot_params(values: ParamValues) -> OctopodParams:
    """The robot description of the node parameters (``L_s`` overrides the file's)."""
    L_s = values[specs.L_S]
    path = values[specs.ROBOT_DESCRIPTION]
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


def plan_tick_or_report(node: SimNode[Plan], plan: Plan, t_ns: int, who: str) -> int | None:
    """:func:`plan_tick`, reporting an off-plan tick on ``node``'s diagnostics (None then)."""
    k = plan_tick(plan, t_ns)
    if k is None:
        node.diagnostics.error(f'{who}: tick t = {t_ns * 1e-9:.3f} s is off the plan '
                               f'(dt = {plan.config.dt_ns} ns, {plan.n} samples): '
                               f'rate_hz must equal the clock rate', stamp(t_ns))
    return k


def run_name_of(values: ParamValues) -> str:
    """Label of the walk in messages, e.g. ``'line_z'``."""
    curve = values[specs.CURVE]
    return f"{curve[0] if len(curve) == 1 else 'curve'}_{values[specs.SURFACE]}"


# --------------------------------------------------------------------- conversions
def quat_xyzw(R: ArrayLike) -> np.ndarray:
    """Unit quaternion (x, y, z, w) of a rotation matrix, or of a stack of them (..., 3, 3)."""
    return quaternions(R)


def module_references_msg(t_ns: int, x: ArrayLike, quat: ArrayLike, v: ArrayLike, omega: ArrayLike, a: ArrayLike,
                          alpha: ArrayLike,
                          s: tuple[float, float, float], name: str) -> BodyReferences:
    """Both module CG references of one tick: positions x (2, 3), orientations as quaternions
    x, y, z, w of R (2, 4), twists (v, ω) and accelerations (a, α) (2, 3), world axes."""
    return BodyReferences(header=header(t_ns), body_name=list(MODULE_NAMES), position=float64_seq(x),
                          orientation=float64_seq(quat), linear_velocity=float64_seq(v),
                          angular_velocity=float64_seq(omega), linear_acceleration=float64_seq(a),
                          angular_acceleration=float64_seq(alpha), s=float(s[0]), s_dot=float(s[1]),
                          s_ddot=float(s[2]), trajectory=name)


def foot_targets_msg(t_ns: int, p: ArrayLike, v: ArrayLike, a: ArrayLike) -> FootTargets:
    """The eight foot-tip targets of one tick: positions, velocities, accelerations (8, 3), world axes."""
    return FootTargets(header=header(t_ns), leg_name=list(LEG_NAMES), position=float64_seq(p),
                       velocity=float64_seq(v), acceleration=float64_seq(a))


UNIT_TOL = 1e-6  # |‖q‖ − 1| accepted for a received orientation quaternion


class ModuleArrays(NamedTuple):
    """Both modules of one tick as core arrays (world axes)."""

    x: np.ndarray  # (2, 3)
    R: np.ndarray  # (2, 3, 3)
    v: np.ndarray
    omega: np.ndarray
    a: np.ndarray
    alpha: np.ndarray


def module_arrays(msg: BodyReferences) -> ModuleArrays:
    """Module references -> arrays (rotations from the quaternions).

    Raises:
        ShapeError: the bodies are not module1, module2 in order, a field has the wrong length, or an
            orientation is not a unit quaternion (within :data:`UNIT_TOL`).
    """
    return ModuleArrays(*(a[0] for a in module_arrays_many([msg])))


def module_arrays_many(msgs: list[BodyReferences]) -> ModuleArrays:
    """The module references of several ticks -> arrays with a leading tick axis (one rotation call
    for all; each tick's rotations the same bits as alone).

    Raises:
        ShapeError: as :func:`module_arrays`, for the first bad message.
    """
    n = len(MODULE_NAMES)
    fields = ('position', 'orientation', 'linear_velocity', 'angular_velocity', 'linear_acceleration',
              'angular_acceleration')
    for msg in msgs:
        check_names('module_references', msg.body_name, MODULE_NAMES)
        sizes = [len(getattr(msg, f)) for f in fields]
        if sizes != [3 * n, 4 * n, 3 * n, 3 * n, 3 * n, 3 * n]:
            text = (f'module_references: {dict(zip(fields, sizes, strict=True))} values, expected 3 per module '
                    f'(4 for the orientation)')
            raise ShapeError(text)
    x, quat, v, omega, a, alpha = (np.stack([float64_array(getattr(msg, f), (n, 4 if f == 'orientation' else 3))
                                             for msg in msgs]) for f in fields)
    norm = np.linalg.norm(quat, axis=-1)
    for row in norm:
        if not np.all(np.abs(row - 1.0) <= UNIT_TOL):
            text = f'module_references: orientation norms {row.tolist()}: expected unit quaternions (x, y, z, w)'
            raise ShapeError(text)
    R = Rotation.from_quat(quat.reshape(-1, 4)).as_matrix().reshape(len(msgs), n, 3, 3)
    return ModuleArrays(x=x, R=R, v=v, omega=omega, a=a, alpha=alpha)


def pose_quaternions(msgs: Sequence[PoseStamped]) -> tuple[np.ndarray, np.ndarray]:
    """``PoseStamped`` messages -> positions (n, 3) and quaternions x, y, z, w (n, 4)."""
    x = np.array([[m.pose.position.x, m.pose.position.y, m.pose.position.z] for m in msgs])
    q = np.array([[m.pose.orientation.x, m.pose.orientation.y, m.pose.orientation.z, m.pose.orientation.w]
                  for m in msgs])
    return x, q


def pose_arrays(msgs: Sequence[PoseStamped]) -> tuple[np.ndarray, np.ndarray]:
    """``PoseStamped`` messages -> positions (n, 3) and rotation matrices (n, 3, 3)."""
    x, q = pose_quaternions(msgs)
    return x, Rotation.from_quat(q).as_matrix()


def foot_arrays(msg: FootTargets) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Foot targets -> positions, velocities, accelerations (8, 3).

    Raises:
        ShapeError: the legs are not leg1..leg8 in order, or an array is not 3 values per leg.
    """
    check_names('foot_targets', msg.leg_name, LEG_NAMES)
    sizes = [len(msg.position), len(msg.velocity), len(msg.acceleration)]
    if sizes != [3 * len(LEG_NAMES)] * 3:
        text = (f'foot_targets: position, velocity, acceleration have {sizes} values, expected '
                f'{3 * len(LEG_NAMES)} each (x, y, z per leg)')
        raise ShapeError(text)
    shape = (len(LEG_NAMES), 3)
    return (float64_array(msg.position, shape), float64_array(msg.velocity, shape),
            float64_array(msg.acceleration, shape))
