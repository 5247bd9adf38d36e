"""Parameters, topics and message conversions shared by the octopod nodes.

One parameter tuple and one builder for the walk plan (trajectory and gait nodes), one for the
robot description (IK and dynamics nodes), and the ReferencePoint <-> array conversions. Frames:
everything in ``world`` (REP-103, z up), module orientations as quaternions (x, y, z, w) of
``R_cj^0`` (scipy ``Rotation``). Legs are ``leg1``..``leg8`` in topics and messages, 0..7 in arrays.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
from scipy.spatial.transform import Rotation

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.runtime.messages import header, pose_stamped, vector3
from closed_chain_sim.runtime.sim_node import ParamSpec
from closed_chain_sim.runtime.ticks import stamp, stamp_ns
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

NS = '/octopod'
N_LEGS = 8
LEG_NAMES = tuple(f'leg{i}' for i in range(1, N_LEGS + 1))
MODULE_NAMES = ('module1', 'module2')
TOPICS = {
    'module1_pose': f'{NS}/module1/pose',
    'module2_pose': f'{NS}/module2/pose',
    'module1_reference_point': f'{NS}/module1/reference_point',
    'module2_reference_point': f'{NS}/module2/reference_point',
    'gait_phase': f'{NS}/gait_phase',
    **{f'{leg}_foot_target': f'{NS}/{leg}/foot_target' for leg in LEG_NAMES},
    'joint_states': f'{NS}/joint_states',
    'joint_kinematics': f'{NS}/joint_kinematics',
    'torque_command': f'{NS}/torque_command',
    'dynamics': f'{NS}/dynamics',
    # the simulated plant (issue 14)
    'measured_joint_states': f'{NS}/measured_joint_states',
    'module1_measured_pose': f'{NS}/module1/measured_pose',
    'module2_measured_pose': f'{NS}/module2/measured_pose',
    'contacts': f'{NS}/contacts',
    'tracking_error': f'{NS}/tracking_error',
}
MODULE_POINT_TOPICS = tuple(TOPICS[f'{m}_reference_point'] for m in MODULE_NAMES)
FOOT_TARGET_TOPICS = tuple(TOPICS[f'{leg}_foot_target'] for leg in LEG_NAMES)

#: built-in tracking curves (parameter ``curve`` = one name); γ is arc length for 'line' and the
#: angle for 'circle' (spec §5.9; circle of radius 1.5 m as in test_plan)
CURVES = {'line': line, 'circle': lambda: circle(1.5)}

PLAN_PARAMS = (
    ParamSpec('surface', 'z', 'Walking surface F(x, y, z) = 0 as an expression (default: the plane z = 0)'),
    ParamSpec('curve', ['line'], "Tracked curve: one built-in name ('line': the thesis 3 m line, "
                                 "'circle') or three expressions [x, y, z] in gamma"),
    ParamSpec('gamma_f', 3.0, 'End value of the curve parameter gamma (starts at 0)'),
    ParamSpec('duration', 40.0, 'Walk duration t_f [s], > 0, a whole number of ticks'),
    ParamSpec('body_height', 0.2, 'CG height above the surface along the normal [m], > 0'),
    ParamSpec('L_s', 0.22, 'CG <-> spherical joint distance [m], > 0 (also the robot description)'),
    ParamSpec('rate_hz', 100.0, 'Tick rate [Hz]; must equal the clock rate'),
)
GAIT_PARAMS = (
    ParamSpec('stride', 0.10, 'Body arc length per step [m], > 0 (shrunk to a whole number of steps)'),
    ParamSpec('h_sw', 0.04, 'Swing apex height above the chord [m], >= 0'),
    ParamSpec('beta', 0.0, 'Tilt of the swing plane about the chord [rad], |beta| < pi/2'),
)
ROBOT_PARAMS = (
    ParamSpec('L_s', 0.22, 'CG <-> spherical joint distance [m], > 0 (must match the plan)'),
    ParamSpec('robot_description', '', 'Robot description YAML (load_params); empty: default_params()'),
)


def _number(values: dict[str, Any], name: str, *, lower: float | None = None, strict: bool = True) -> float:
    """``values[name]`` as a finite float, optionally ``> lower`` (``>= lower`` if not strict)."""
    value = values[name]
    ok = not isinstance(value, bool) and isinstance(value, (int, float)) and math.isfinite(value)
    if ok and lower is not None:
        ok = value > lower if strict else value >= lower
    if not ok:
        bound = 'finite' if lower is None else f"{'>' if strict else '>='} {lower!r}"
        msg = f'parameter {name} = {value!r}: must be {bound}'
        raise ParameterError(msg)
    return float(value)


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
    stride = _number(values, 'stride', lower=0.0) if 'stride' in values else d.stride
    h_sw = _number(values, 'h_sw', lower=0.0, strict=False) if 'h_sw' in values else d.h_sw
    beta = _number(values, 'beta') if 'beta' in values else d.beta
    if not abs(beta) < math.pi / 2.0:
        msg = f'parameter beta = {beta!r}: must satisfy |beta| < pi/2'
        raise ParameterError(msg)
    return GaitParams(stride=stride, h_sw=h_sw, beta=beta)


def walk_config(values: dict[str, Any]) -> WalkConfig:
    """The validated :class:`WalkConfig` of the plan (and gait) parameters.

    Raises:
        ParameterError: naming the parameter and its bound.
    """
    surface = _named('surface', values['surface'], lambda: Surface(str(values['surface'])))
    curve = curve_from_param(values['curve'])
    duration = _number(values, 'duration', lower=0.0)
    rate_hz = _number(values, 'rate_hz', lower=0.0)
    gamma_f = _number(values, 'gamma_f', lower=0.0)
    body_height = _number(values, 'body_height', lower=0.0)
    L_s = _number(values, 'L_s', lower=0.0)
    gait = gait_from_params(values)
    return _named('duration', duration, lambda: WalkConfig(
        surface=surface, curve=curve, gamma_f=gamma_f, duration=duration, rate_hz=rate_hz,
        body_height=body_height, L_s=L_s, gait=gait))


def walk_plan(values: dict[str, Any]) -> Plan:
    """The whole-walk plan of the node parameters (built once at start-up).

    Raises:
        ParameterError: a bad parameter (named) or a geometry the planner refuses.
        SingularityError: module 2 tangent to the joint sphere, or pitch ±90°.
    """
    return plan_walk(walk_config(values))


def robot_params(values: dict[str, Any]) -> OctopodParams:
    """The robot description of the node parameters (``L_s`` overrides the file's)."""
    L_s = _number(values, 'L_s', lower=0.0)
    path = str(values['robot_description'])
    if not path:
        return default_params(L_s=L_s)
    from octopod_ros.core.params import replace

    p = _named('robot_description', path, lambda: load_params(path))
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


def foot_arrays(msgs: list[ReferencePoint]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Eight foot targets -> positions, velocities, accelerations (8, 3)."""
    return (np.array([[m.pose.position.x, m.pose.position.y, m.pose.position.z] for m in msgs]),
            np.array([_xyz(m.velocity.linear) for m in msgs]),
            np.array([_xyz(m.acceleration.linear) for m in msgs]))


@dataclass
class StampCollector:
    """Pairs the messages of one tick from several topics by header stamp.

    ``add(topic, msg)`` returns ``(t_ns, {topic: msg})`` once every topic has the stamp, else None.
    Ticks whose set never completes (an upstream node reported a failure) are dropped oldest first
    beyond ``max_pending`` stamps, so memory stays bounded without dropping late-but-valid ticks.
    """

    topics: tuple[str, ...]
    max_pending: int = 256

    def __post_init__(self) -> None:
        self.pending: dict[int, dict[str, Any]] = {}

    def add(self, topic: str, msg: Any) -> tuple[int, dict[str, Any]] | None:
        """Store ``msg``; the complete set of its tick, if it now is."""
        t_ns = stamp_ns(msg.header.stamp)
        group = self.pending.setdefault(t_ns, {})
        group[topic] = msg
        if len(group) == len(self.topics):
            return t_ns, self.pending.pop(t_ns)
        while len(self.pending) > self.max_pending:
            del self.pending[min(self.pending)]
        return None
