"""The trajectory node's ``cmdvel`` drive: the online planner's configuration from the node
parameters, and where its commands come from (docs/live.md).

Commands arrive on ``/octopod/cmd_vel`` as ``geometry_msgs/Twist`` (or ``TwistStamped`` with
``twist_stamped``): (linear.x, linear.y, angular.z) = (vx, vy, wz), the body twist in module 1's
tangent frame. A ``Twist`` has no stamp: it is stamped with the last tick the node planned (its
sim time on arrival), so it moves the planned acceleration from the next tick on. A
``TwistStamped`` keeps its own stamp (0: stamped as a ``Twist``).

Every command is republished as applied on ``/octopod/body_command`` (``TwistStamped`` stamped at
the tick it took effect, the values as given, NaN included): the recorded command stream. The
parameter ``commands`` replays such a stream instead of listening (a bag: its
``/octopod/body_command``; a YAML file: a list of ``{t, vx, vy, wz}`` with t in s), which plans
every tick exactly as the run that recorded it did.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import yaml

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.runtime.bags.bag_paths import BagPathError
from closed_chain_sim.runtime.bags.bag_reader import READ_ERRORS, check_bag, read_bag
from closed_chain_sim.spec.param import ParamValues
from octopod_ros import specs
from octopod_ros.core import default_params
from octopod_ros.core.planning import BodyCommand, CommandLimits, OnlineConfig, OnlineGaitParams
from octopod_ros.topics import BODY_COMMAND

from .common import gait_from_params

#: keys of one command of a YAML command script
SCRIPT_KEYS = ('t', 'vx', 'vy', 'wz')


def online_config(values: ParamValues) -> OnlineConfig:
    """The online planner's configuration of the node parameters.

    Raises:
        ParameterError: a bad surface, limit or timeout (the parameter named).
    """
    robot = default_params(L_s=values.get(specs.L_S), body_height=values.get(specs.BODY_HEIGHT))
    timeout = values.get(specs.COMMAND_TIMEOUT)
    try:
        return OnlineConfig(
            surface=values.get(specs.SURFACE), robot=robot, gait=OnlineGaitParams(gait=gait_from_params(values)),
            limits=CommandLimits(max_speed=_axes(values.get(specs.MAX_SPEED)),
                                 max_accel=_axes(values.get(specs.MAX_ACCEL)),
                                 max_jerk=_axes(values.get(specs.MAX_JERK))),
            rate_hz=values.get(specs.RATE_HZ), command_timeout=timeout if timeout > 0.0 else None)
    except ParameterError as err:
        msg = f'octopod_trajectory (drive cmdvel) parameters: {err}'
        raise ParameterError(msg) from err


def _axes(value: tuple[float, ...]) -> tuple[float, float, float]:
    """A (vx, vy, wz) limit of a three-element parameter (its length checked by its spec)."""
    vx, vy, wz = value
    return (float(vx), float(vy), float(wz))


def read_commands(path_text: str, dt_ns: int) -> tuple[BodyCommand, ...]:
    """The command stream of parameter ``commands`` ('' : none), stamps on the tick grid.

    Raises:
        ParameterError: no such file, not a bag with ``/octopod/body_command`` nor a YAML script,
            or a bad entry (its index named).
    """
    if not path_text:
        return ()
    path = Path(path_text)
    if path.suffix in ('.yaml', '.yml'):
        return _read_script(path, dt_ns)
    try:
        topics = check_bag(path)
        if BODY_COMMAND not in topics:
            msg = f'parameter commands = {path_text!r}: the bag has no {BODY_COMMAND} (topics: {sorted(topics)})'
            raise ParameterError(msg)
        return tuple(BodyCommand(_stamp_ns(r.msg.header.stamp), r.msg.twist.linear.x, r.msg.twist.linear.y,
                                 r.msg.twist.angular.z) for r in read_bag(path, [BODY_COMMAND]))
    except (BagPathError, *READ_ERRORS) as err:
        if isinstance(err, ParameterError):
            raise
        msg = f'parameter commands = {path_text!r}: not a readable bag nor a .yaml command script: {err}'
        raise ParameterError(msg) from err


def _stamp_ns(stamp: Any) -> int:
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def _read_script(path: Path, dt_ns: int) -> tuple[BodyCommand, ...]:
    """A YAML list of ``{t: s, vx: m/s, vy: m/s, wz: rad/s}`` (missing speeds 0), t on the tick grid."""
    where = f'parameter commands = {str(path)!r}'
    try:
        data = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as err:
        msg = f'{where}: cannot read the command script: {err}'
        raise ParameterError(msg) from err
    if not isinstance(data, list):
        msg = f'{where}: expected a list of {{t, vx, vy, wz}} entries, got {type(data).__name__}'
        raise ParameterError(msg)
    out = []
    for i, entry in enumerate(data):
        if not isinstance(entry, dict) or 't' not in entry or set(entry) - set(SCRIPT_KEYS):
            msg = f'{where}: entry {i} = {entry!r}: expected keys t (required), vx, vy, wz'
            raise ParameterError(msg)
        values = [entry.get(k, 0.0) for k in SCRIPT_KEYS]
        if not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values):
            msg = f'{where}: entry {i} = {entry!r}: expected numbers'
            raise ParameterError(msg)
        t = float(values[0])
        if not math.isfinite(t) or t < 0.0:
            msg = f'{where}: entry {i}: t = {t!r}: expected a finite time >= 0 s'
            raise ParameterError(msg)
        ticks = round(t * 1e9 / dt_ns)
        out.append(BodyCommand(ticks * dt_ns, float(values[1]), float(values[2]), float(values[3])))
    return tuple(out)


def write_script(path: Path, commands: list[tuple[float, float, float, float]]) -> Path:
    """Write a YAML command script of ``(t, vx, vy, wz)`` rows (the demo's and the tests' runs)."""
    path.write_text(yaml.safe_dump([dict(zip(SCRIPT_KEYS, map(float, row), strict=True)) for row in commands]))
    return path
