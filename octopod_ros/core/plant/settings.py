"""Settings of the octopod plant: physics engine and contacts, and the joint drives.

Two frozen, validated descriptions (style §3): :class:`PlantSettings` (MuJoCo step, integrator,
friction cone, solver, contact and loop-closure softness, foot geometry) and :class:`DriveGains`
(the actuator model of legged-robot drives: feedforward torque plus joint PD at the internal rate).
The defaults and their reasons are recorded in docs/decisions/octopod-plant-engine-settings.md and
docs/decisions/octopod-plant-drives.md; every one is a parameter because a user may reasonably want the other choice.

# code            meaning                                                  unit       default
# rate_hz         internal rate: MuJoCo step and PD update                 Hz         1000
# friction        Coulomb coefficient μ of foot–ground contacts            —          1.0 (DEFAULT_MU)
# foot_radius     radius of the contact sphere centred on the foot tip      m          0.002
# contact_solref  (time constant, damping ratio) of foot contacts           s, —       (0.004, 1)
# loop_solref     the same for the five-bar loop closures (connect)         s, —       (0.004, 1)
# kp, kd          PD gains per actuator type (θ2, θ6, θ19)                  N m/rad…   200, 5
# noslip_iterations  MuJoCo no-slip post-solver iterations                 —          2
# pushes          external forces on a module's CG over a window (Push)     N, s       none
# payload         a mass welded to module 1 (Payload)                       kg, m      none
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal, cast

from closed_chain_sim.core.errors import ParameterError

from ..dynamics.contact_qp import DEFAULT_MU

__all__ = ['CONES', 'INTEGRATORS', 'TARGETS', 'DriveGains', 'Payload', 'PlantSettings', 'Push']

INTEGRATORS = ('implicitfast', 'implicit', 'Euler')
"""MuJoCo integrators the plant accepts (RK4 is not: the plant splits its first step into
``mj_step1``/``mj_step2``, which MuJoCo supports for these three)."""
CONES = ('elliptic', 'pyramidal')
"""MuJoCo friction cones (``mjtCone``)."""
TARGETS = ('linear', 'hold')
"""How the PD target moves between two commands: 'linear' (q* + q̇* (t − t_k)) or 'hold' (q*)."""


def _positive(value: object, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not (math.isfinite(value) and value > 0):
        msg = f'{name}: expected a finite number > 0, got {value!r}'
        raise ParameterError(msg)
    return float(value)


def _nonnegative(value: object, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not (math.isfinite(value) and value >= 0):
        msg = f'{name}: expected a finite number >= 0, got {value!r}'
        raise ParameterError(msg)
    return float(value)


def _finite(value: object, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        msg = f'{name}: expected a finite number, got {value!r}'
        raise ParameterError(msg)
    return float(value)


def _choice(value: object, name: str, choices: tuple[str, ...]) -> None:
    if value not in choices:
        msg = f'{name}: expected one of {list(choices)}, got {value!r}'
        raise ParameterError(msg)


def _solref(value: tuple[float, float], name: str, dt: float) -> None:
    if len(value) != 2:
        msg = f'{name}: expected (time constant [s], damping ratio), got {value!r}'
        raise ParameterError(msg)
    timeconst = _positive(value[0], f'{name}[0] (time constant)')
    _positive(value[1], f'{name}[1] (damping ratio)')
    if timeconst < 2.0 * dt:  # MuJoCo would silently raise it to 2 dt (mjENBL_REFSAFE)
        msg = (f'{name}[0] = {timeconst!r} s: the constraint time constant must be >= 2 timesteps '
               f'(2/rate_hz = {2.0 * dt!r} s); raise rate_hz or the time constant')
        raise ParameterError(msg)


def _solimp(value: tuple[float, float, float], name: str) -> None:
    if len(value) != 3:
        msg = f'{name}: expected (dmin, dmax, width [m]), got {value!r}'
        raise ParameterError(msg)
    dmin, dmax = (_positive(v, f'{name}[{k}]') for k, v in enumerate(value[:2]))
    _positive(value[2], f'{name}[2] (width)')
    if not (dmin <= dmax < 1.0):
        msg = f'{name}: expected 0 < dmin <= dmax < 1, got dmin = {dmin!r}, dmax = {dmax!r}'
        raise ParameterError(msg)


@dataclass(frozen=True, slots=True, kw_only=True)
class Push:
    """An external force on a module's CG over a time window: a disturbance the controller is not told of.

    Attributes:
        module: 1 or 2.
        force: (3,) world-axes force [N], constant over the window.
        start: when it starts [s] (sim time).
        duration: how long it lasts [s]; the impulse is ``force · duration`` [N s].

    Raises:
        ParameterError: a value outside its bound (named).
    """

    module: int = 1
    force: tuple[float, float, float] = (0.0, 50.0, 0.0)
    start: float = 10.0
    duration: float = 0.1

    def __post_init__(self) -> None:
        if self.module not in (1, 2) or isinstance(self.module, bool):
            msg = f'push module = {self.module!r}: expected 1 or 2'
            raise ParameterError(msg)
        if len(self.force) != 3:
            msg = f'push force = {self.force!r}: expected three numbers (world x, y, z) [N]'
            raise ParameterError(msg)
        object.__setattr__(self, 'force', tuple(_finite(f, f'push force[{k}]') for k, f in enumerate(self.force)))
        object.__setattr__(self, 'start', _nonnegative(self.start, 'push start'))
        object.__setattr__(self, 'duration', _positive(self.duration, 'push duration'))

    @property
    def impulse(self) -> tuple[float, float, float]:
        """force · duration [N s]."""
        f = self.force
        return (f[0] * self.duration, f[1] * self.duration, f[2] * self.duration)


@dataclass(frozen=True, slots=True, kw_only=True)
class Payload:
    """A mass fixed to module 1 (welded, no joint): a model mismatch the controller is not told of.

    Attributes:
        mass: [kg].
        offset: (3,) its CG in module 1's frame c1 [m] (default: 5 cm above the module's CG).

    Raises:
        ParameterError: a value outside its bound (named).
    """

    mass: float = 5.0
    offset: tuple[float, float, float] = (0.0, 0.0, 0.05)

    def __post_init__(self) -> None:
        object.__setattr__(self, 'mass', _positive(self.mass, 'payload mass'))
        if len(self.offset) != 3:
            msg = f'payload offset = {self.offset!r}: expected three numbers (x, y, z in frame c1) [m]'
            raise ParameterError(msg)
        object.__setattr__(self, 'offset', tuple(_finite(v, f'payload offset[{k}]') for k, v in enumerate(self.offset)))


@dataclass(frozen=True, slots=True, kw_only=True)
class PlantSettings:
    """MuJoCo options, contacts and loop closures of the plant (validated on construction).

    Attributes:
        rate_hz: internal rate [Hz]: the MuJoCo timestep is 1/rate_hz and the PD law is evaluated
            at every step; the graph's tick (100 Hz) must be a whole number of steps.
        integrator: MuJoCo integrator (:data:`INTEGRATORS`); 'implicitfast' integrates the
            drives' damping implicitly.
        cone: friction cone (:data:`CONES`).
        impratio: ratio of frictional to normal constraint impedance (elliptic cones).
        friction: Coulomb friction coefficient μ of the foot–ground contacts (default: the contact
            QP's :data:`~octopod_ros.core.dynamics.contact_qp.DEFAULT_MU`, one value for both).
        foot_radius: radius of the contact sphere centred on each foot tip [m]; the ground plane
            is lowered by it along its normal, so a sphere touches exactly when its tip lies on
            the walking surface.
        contact_solref, contact_solimp: MuJoCo solref (time constant [s], damping ratio) and
            solimp (dmin, dmax, width [m]) of the foot contacts.
        loop_solref, loop_solimp: the same for the eight five-bar loop closures.
        solver_iterations, solver_tolerance: MuJoCo Newton solver limits.
        noslip_iterations: iterations of MuJoCo's no-slip post-solver (0: off), which removes the
            creep that soft frictional constraints allow while the force is inside the cone.
        pushes: external forces on the modules (:class:`Push`), unknown to any controller.
        payload: a mass welded to module 1 (:class:`Payload`), or None.
    """

    rate_hz: float = 1000.0
    integrator: Literal['implicitfast', 'implicit', 'Euler'] = 'implicitfast'
    cone: Literal['elliptic', 'pyramidal'] = 'elliptic'
    impratio: float = 10.0
    friction: float = DEFAULT_MU
    foot_radius: float = 0.002
    contact_solref: tuple[float, float] = (0.004, 1.0)
    contact_solimp: tuple[float, float, float] = (0.9, 0.95, 0.001)
    loop_solref: tuple[float, float] = (0.004, 1.0)
    loop_solimp: tuple[float, float, float] = (0.9, 0.95, 0.001)
    solver_iterations: int = 100
    solver_tolerance: float = 1e-8
    noslip_iterations: int = 2
    pushes: tuple[Push, ...] = ()
    payload: Payload | None = None

    def __post_init__(self) -> None:
        _positive(self.rate_hz, 'rate_hz')
        _choice(self.integrator, 'integrator', INTEGRATORS)
        _choice(self.cone, 'cone', CONES)
        if not _positive(self.impratio, 'impratio') >= 1.0:
            msg = f'impratio: expected >= 1, got {self.impratio!r}'
            raise ParameterError(msg)
        _nonnegative(self.friction, 'friction')
        _positive(self.foot_radius, 'foot_radius')
        for name in ('contact_solref', 'loop_solref'):
            _solref(getattr(self, name), name, self.timestep)
        for name in ('contact_solimp', 'loop_solimp'):
            _solimp(getattr(self, name), name)
        it = self.solver_iterations
        if isinstance(it, bool) or not isinstance(it, int) or it < 1:
            msg = f'solver_iterations: expected an integer >= 1, got {it!r}'
            raise ParameterError(msg)
        _positive(self.solver_tolerance, 'solver_tolerance')
        ns = self.noslip_iterations
        if isinstance(ns, bool) or not isinstance(ns, int) or ns < 0:
            msg = f'noslip_iterations: expected an integer >= 0, got {ns!r}'
            raise ParameterError(msg)
        if not isinstance(self.pushes, tuple) or not all(isinstance(p, Push) for p in self.pushes):
            msg = f'pushes: expected a tuple of Push, got {self.pushes!r}'
            raise ParameterError(msg)
        if self.payload is not None and not isinstance(self.payload, Payload):
            msg = f'payload: expected a Payload or None, got {self.payload!r}'
            raise ParameterError(msg)

    @property
    def timestep(self) -> float:
        """MuJoCo timestep 1/rate_hz [s]."""
        return 1.0 / float(self.rate_hz)


def _per_type(value: float | tuple[float, float, float], name: str) -> tuple[float, float, float]:
    """A gain for the three actuator types θ2, θ6, θ19 (one number applies to all three)."""
    values = (value,) * 3 if isinstance(value, (int, float)) else tuple(value)
    if len(values) != 3:
        msg = f'{name}: expected one number or three (theta2, theta6, theta19), got {value!r}'
        raise ParameterError(msg)
    a, b, c = (_nonnegative(v, f'{name}[{k}]') for k, v in enumerate(values))
    return a, b, c


@dataclass(frozen=True, slots=True, kw_only=True)
class DriveGains:
    """The actuator model of the 24 drives: τ = τ_ff + Kp (q* − q) + Kd (q̇* − q̇).

    Evaluated by MuJoCo at every internal step (an affine-bias actuator, so 'implicitfast'
    integrates the Kd term implicitly); q* follows :attr:`target` between two commands.

    Attributes:
        kp: position gain [N m/rad], one value or one per actuator type (θ2, θ6, θ19).
        kd: velocity gain [N m s/rad], likewise.
        feedforward: add the commanded torque τ_ff (False: PD only).
        target: 'linear' (q*(t) = q*_k + q̇*_k (t − t_k), the command's own rate) or 'hold'.
        effort_limit: |τ| limit of every drive [N m] (None: unlimited).
    """

    kp: float | tuple[float, float, float] = 200.0
    kd: float | tuple[float, float, float] = 5.0
    feedforward: bool = True
    target: Literal['linear', 'hold'] = 'linear'
    effort_limit: float | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, 'kp', _per_type(self.kp, 'kp'))
        object.__setattr__(self, 'kd', _per_type(self.kd, 'kd'))
        if not isinstance(self.feedforward, bool):
            msg = f'feedforward: expected True or False, got {self.feedforward!r}'
            raise ParameterError(msg)
        _choice(self.target, 'target', TARGETS)
        if self.effort_limit is not None:
            _positive(self.effort_limit, 'effort_limit')

    @property
    def kp_per_type(self) -> tuple[float, float, float]:
        """Kp of θ2, θ6, θ19 [N m/rad]."""
        return cast(tuple[float, float, float], self.kp)

    @property
    def kd_per_type(self) -> tuple[float, float, float]:
        """Kd of θ2, θ6, θ19 [N m s/rad]."""
        return cast(tuple[float, float, float], self.kd)

    @property
    def open_loop(self) -> bool:
        """Kp = Kd = 0: the drives apply the commanded torque only."""
        return not any((*self.kp_per_type, *self.kd_per_type))
