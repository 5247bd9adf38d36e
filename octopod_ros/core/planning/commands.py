"""Body velocity commands and their jerk-limited profile (the online planner's input; an extension
of Silva Rico 2009, ch. IV, whose body speed follows the quintic of Appendix B).

A command is the body twist the user wants, in module 1's tangent frame (REP-103 ``base_link``
style: x forward, y left, z the surface normal): forward speed ``vx``, lateral speed ``vy`` and yaw
rate ``wz``. The planner never hands a command to the dynamics as a step: each new target is
reached by a **time-optimal jerk-limited profile** from the current velocity and acceleration
(the Ruckig library's velocity interface, Berscheid & Kröger, RSS 2021), so the body acceleration is
continuous and bounded by ``max_accel`` and its rate by ``max_jerk``
(docs/decisions/octopod-planning-online-command-profile.md). The three axes are phase
synchronised: from rest (and whenever Ruckig can) their profiles are one profile scaled per axis,
so a constant command ``(v, 0, ω)`` walks an exact arc of radius v/ω even while it accelerates.

Bad commands never reach the profile: a non-finite component refuses the whole command (the
previous target stays), a finite one beyond ``max_speed`` is clamped to it; both say so in a
diagnostic naming the component and bound.

# code      meaning                                                     unit          shape
# target    commanded (vx, vy, wz), clamped                              m/s, rad/s   (3,)
# p         profile "position": (forward distance, lateral distance, heading change)  m, rad  (3,)
# v         (vx, vy, wz) at t                                            m/s, rad/s   (3,)
# a         (ax, ay, αz) = their time derivatives                        m/s², rad/s² (3,)
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from ruckig import ControlInterface, InputParameter, Result, Ruckig, Synchronization, Trajectory

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.core.types import F64

AXES = ('vx', 'vy', 'wz')


@dataclass(frozen=True, slots=True, kw_only=True)
class CommandLimits:
    """Speed, acceleration and jerk limits per axis (vx [m/s], vy [m/s], wz [rad/s] and derivatives).

    The defaults keep the thesis robot's body motion near the thesis walk (peak 0.14 m/s,
    0.011 m/s²; docs/decisions/octopod-planning-online-command-profile.md).
    """

    max_speed: tuple[float, float, float] = (0.15, 0.10, 0.30)
    max_accel: tuple[float, float, float] = (0.10, 0.10, 0.20)
    max_jerk: tuple[float, float, float] = (0.50, 0.50, 1.00)

    def __post_init__(self) -> None:
        for key in ('max_speed', 'max_accel', 'max_jerk'):
            value = getattr(self, key)
            ok = (isinstance(value, tuple) and len(value) == 3
                  and all(isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) and x > 0
                          for x in value))
            if not ok:
                msg = f'{key}: expected three finite numbers > 0 for (vx, vy, wz), got {value!r}'
                raise ParameterError(msg)


class BodyCommand(NamedTuple):
    """One command as given: stamp [ns] and the twist (vx, vy, wz) in module 1's tangent frame."""

    stamp_ns: int
    vx: float
    vy: float
    wz: float


class CommandCheck(NamedTuple):
    """The outcome of checking a command."""

    accepted: bool  # False: refused, the previous target stays
    target: F64  # (3,) the clamped target (the previous one if refused)
    diagnostic: str  # '' when taken as given


def check_command(cmd: BodyCommand, limits: CommandLimits, previous: F64) -> CommandCheck:
    """Clamp a command to ``limits.max_speed`` or refuse it if a component is not finite."""
    values = (cmd.vx, cmd.vy, cmd.wz)
    bad = [f'{name}={value!r}' for name, value in zip(AXES, values, strict=True)
           if not isinstance(value, (int, float)) or isinstance(value, bool) or not math.isfinite(value)]
    if bad:
        msg = (f'command at {cmd.stamp_ns} ns refused: {", ".join(bad)} is not a finite number '
               f'(the previous target {np.round(previous, 6).tolist()} stays)')
        return CommandCheck(False, previous.copy(), msg)
    raw = np.array(values, dtype=np.float64)
    bound = np.array(limits.max_speed)
    target = np.clip(raw, -bound, bound)
    clamped = [f'{name}={raw[i]:.6g} to {target[i]:.6g} (max_speed {bound[i]:g})'
               for i, name in enumerate(AXES) if target[i] != raw[i]]
    msg = f'command at {cmd.stamp_ns} ns clamped: {"; ".join(clamped)}' if clamped else ''
    return CommandCheck(True, target, msg)


class ProfileState(NamedTuple):
    """The profile at one time: integrated 'position', velocity and acceleration per axis."""

    p: F64  # (3,) forward distance [m], lateral distance [m], heading change [rad]
    v: F64  # (3,) vx, vy [m/s], wz [rad/s]
    a: F64  # (3,) [m/s²], [rad/s²]


@dataclass(slots=True)
class _Segment:
    t0_ns: int
    start: ProfileState
    target: F64
    trajectory: Trajectory | None  # None: at rest or cruising at the target from t0


class VelocityProfile:
    """The piecewise jerk-limited velocity profile of a command stream (one segment per target).

    ``set_target(t_ns, target)`` starts a new segment at ``t_ns`` from the state of the profile
    there; ``at(t_ns)`` evaluates the segment in force at ``t_ns``. Segments start in order; the
    ones older than ``forget_before`` are dropped.
    """

    def __init__(self, limits: CommandLimits) -> None:
        self.limits = limits
        self._otg = Ruckig(3)
        zero = np.zeros(3)
        self._segments: list[_Segment] = [_Segment(0, ProfileState(zero, zero, zero), zero, None)]
        self._starts: list[int] = [0]

    @property
    def target(self) -> F64:
        """The target in force after the last segment's start."""
        return self._segments[-1].target.copy()

    def set_target(self, t_ns: int, target: F64) -> None:
        """Reach ``target`` (3,) from the profile's state at ``t_ns`` (≥ the last segment start).

        Raises:
            ParameterError: ``t_ns`` before the last segment's start.
        """
        if t_ns < self._starts[-1]:
            msg = f'profile: a target at {t_ns} ns before the last one at {self._starts[-1]} ns'
            raise ParameterError(msg)
        start = self.at(t_ns)
        target = np.asarray(target, dtype=np.float64).copy()
        traj: Trajectory | None = None
        if np.any(start.v != target) or np.any(start.a != 0.0):
            traj = self._plan(start, target)
        segment = _Segment(t_ns, start, target, traj)
        if t_ns == self._starts[-1]:
            self._segments[-1] = segment
        else:
            self._segments.append(segment)
            self._starts.append(t_ns)

    def _plan(self, start: ProfileState, target: F64) -> Trajectory:
        lim = self.limits
        inp = InputParameter(3)
        inp.control_interface = ControlInterface.Velocity
        inp.current_position, inp.current_velocity, inp.current_acceleration = (
            start.p.tolist(), start.v.tolist(), start.a.tolist())
        inp.target_velocity, inp.target_acceleration = target.tolist(), [0.0, 0.0, 0.0]
        inp.max_velocity = [2.0 * s for s in lim.max_speed]  # not used by the velocity interface
        inp.max_acceleration, inp.max_jerk = list(lim.max_accel), list(lim.max_jerk)
        traj = Trajectory(3)
        for sync in (Synchronization.Phase, Synchronization.Time):  # proportional axes where possible
            inp.synchronization = sync
            if self._otg.calculate(inp, traj) in (Result.Working, Result.Finished):
                return traj
        msg = f'profile: no jerk-limited profile from {start.v.tolist()} to {target.tolist()} (Ruckig)'
        raise ParameterError(msg)

    def at(self, t_ns: int) -> ProfileState:
        """The profile at ``t_ns`` (exactly the target, at zero acceleration, once a segment ends)."""
        seg = self._segments[max(0, bisect.bisect_right(self._starts, t_ns) - 1)]
        dt = (t_ns - seg.t0_ns) * 1e-9
        if seg.trajectory is None:
            return ProfileState(seg.start.p + seg.target * dt, seg.target.copy(), np.zeros(3))
        duration = seg.trajectory.duration
        if dt < duration:
            p, v, a = seg.trajectory.at_time(dt)
            return ProfileState(np.array(p), np.array(v), np.array(a))
        p_end = np.array(seg.trajectory.at_time(duration)[0])
        return ProfileState(p_end + seg.target * (dt - duration), seg.target.copy(), np.zeros(3))

    def at_rest_from(self, t_ns: int) -> bool:
        """True when the profile is at zero velocity and acceleration from ``t_ns`` on (no new target)."""
        seg = self._segments[-1]
        if np.any(seg.target != 0.0):
            return False
        end = seg.t0_ns if seg.trajectory is None else seg.t0_ns + math.ceil(seg.trajectory.duration * 1e9)
        return t_ns >= max(end, seg.t0_ns)

    def forget_before(self, t_ns: int) -> None:
        """Drop segments that ended before ``t_ns`` (the one in force at ``t_ns`` stays)."""
        keep = max(0, bisect.bisect_right(self._starts, t_ns) - 1)
        del self._segments[:keep], self._starts[:keep]
