"""The octopod's run spec: one typed, frozen description of a walk run, section by section.

A field that is a node parameter takes its type, default, bounds, unit and help from the node's
declaration in :mod:`octopod_ros.specs`; the run's own options (which graph, which drives, what
the markers draw, how much of the walk is simulated) are declared here. The command line, the
launch arguments, the graph (:mod:`octopod_ros.graph`), the run name and the YAML beside the bag
all derive from an :class:`OctopodRun`.

The run name (:meth:`OctopodRun.run_name`) is what was asked: curve, surface and duration, every
other changed field as ``<name><value>`` (sorted), then the mode (with the contact QP and its
non-default conditions), the plant's drive mode and feedback, a non-default visuals source and a
shortened simulation, e.g. ``line_plane_40s_dynamic``, ``line_plane_10s_gamma_f0.75_static``,
``line_plane_4s_dynamic_contact_qp_mu0.8_fmin5``, ``curve-1f0c2a9e_surface-5b1d06c3_10s_kinematics``
(free-text expressions as a short hash),
``line_plane_40s_friction2_dynamic_contact_qp_mu2_plant_closed_loop_swing_pose``,
``line_plane_40s_dynamic_plant_open_loop_first10s``; the balance controller (the plant graph's
default) ends in ``_plant_balance`` after the plan's and the plant's changed fields, e.g.
``line_plane_40s_friction0.6_dynamic_plant_balance``,
``line_plane_40s_push5_dynamic_plant_balance``. :meth:`OctopodRun.parse_run_name` reads it back.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.spec.fields import Section, option, optional, param
from closed_chain_sim.spec.names import Digest, digest, extras_text, name_token, parse_extras, parse_token
from closed_chain_sim.spec.param import ParamSpec, ParamValue
from closed_chain_sim.spec.run import RunSpec, changed, fields_of

from . import specs
from .core.plant.feedback import FEEDBACKS

__all__ = ['CONTROLLERS', 'GRAPHS', 'BalanceSettings', 'Disturbances', 'Gait', 'OctopodController', 'OctopodDrive',
           'OctopodDynamics', 'OctopodGraph', 'OctopodPlant', 'OctopodRobot', 'OctopodRun', 'OctopodVisuals',
           'Terrain', 'WalkPlan']

#: the node chains of a run (:mod:`octopod_ros.graph`)
GRAPHS = ('kinematics', 'dynamics', 'plant')
#: the plant's drive modes and the plant-node values each sets (docs/decisions/octopod-plant-graph.md)
CONTROLLERS: dict[str, dict[str, ParamValue]] = {
    'balance': {'feedforward': True, 'drive_targets': 'controller'},        # the whole-body balance controller
    'closed_loop': {'feedforward': True},                                    # the baseline: τ_ff + joint PD
    'pd_only': {'feedforward': False},                                       # PD, no τ_ff
    'open_loop': {'feedforward': True, 'kp': (0.0, 0.0, 0.0), 'kd': (0.0, 0.0, 0.0)},  # τ_ff only
}

GRAPH = ParamSpec('graph', 'dynamics', 'kinematics: trajectory + gait -> IK; dynamics: ... -> Newton–Euler dynamics; '
                                       'plant: ... -> the MuJoCo plant executing the torques', choices=GRAPHS)
STOP_AFTER = ParamSpec('stop_after', 0.0, 'Simulate only this much of the walk (0: all of it; less than --duration)',
                       unit='s', ge=0.0)
#: the drives' PD gains (Kp, Kd of θ2, θ6, θ19) of each controller when --kp/--kd are not given: the
#: balance controller's drives are a low-gain inner loop (docs/octopod-balance.md, "Gains and why")
DRIVE_GAINS: dict[str, tuple[tuple[float, float, float], tuple[float, float, float]]] = {
    'balance': ((30.0, 30.0, 30.0), (1.0, 1.0, 1.0)),
    **dict.fromkeys(('closed_loop', 'pd_only', 'open_loop'), (specs.KP.default, specs.KD.default)),
}
CONTROLLER = ParamSpec('controller', 'balance', 'Plant graph: balance = the whole-body balance controller (the '
                                                'default), closed_loop = the baseline, feedforward torque + joint PD '
                                                'on the plan, pd_only = PD without the feedforward, open_loop = '
                                                'feedforward only (Kp = Kd = 0)', choices=tuple(CONTROLLERS))
FEEDBACK = ParamSpec('feedback', 'none', 'Plant graph: none = the drives track the IK of the plan; swing_pose = the '
                                         'swing legs track the IK at the measured module poses (feet land on the '
                                         'planned footholds)', choices=FEEDBACKS)
VISUALS_SOURCE = ParamSpec('visuals_source', '', "What the markers draw: plan or measured (the plant's state; plant "
                                                 "graph only); '': measured in the plant graph, the plan otherwise",
                           choices=('', *specs.VISUALS_SOURCES))


@dataclass(frozen=True, kw_only=True)
class OctopodRobot(Section):
    """The robot description (Silva Rico 2009, Table 2.1)."""

    L_s: float = param(specs.L_S, flag='--L-s')
    robot_description: str = param(specs.ROBOT_DESCRIPTION)


@dataclass(frozen=True, kw_only=True)
class WalkPlan(Section):
    """The walk: a curve on the surface F = 0 in a given time (thesis ch. IV)."""

    surface: str = param(specs.SURFACE)
    curve: tuple[str, ...] = param(specs.CURVE)
    gamma_f: float = param(specs.GAMMA_F)
    duration: float = param(specs.DURATION)
    body_height: float = param(specs.BODY_HEIGHT)
    rate_hz: float = param(specs.RATE_HZ, flag='--rate')
    gait_style: str | None = optional(specs.GAIT_STYLE, "balanced with the balance controller (the plant graph's "
                                                        'default), thesis otherwise')

    def style(self, balanced: bool) -> str:
        """The gait style of the run: the given one, else balanced for the balance controller's run
        (``balanced``), the thesis' otherwise (the baseline drives were measured on it)."""
        if self.gait_style is not None:
            return self.gait_style
        return 'balanced' if balanced else 'thesis'

    def check(self) -> None:
        """The curve is one built-in name or three expressions.

        Raises:
            ParameterError: neither (``--curve`` named).
        """
        if len(self.curve) == 1 and self.curve[0] not in specs.CURVE_NAMES:
            msg = (f'--curve: parameter curve = {list(self.curve)!r}: unknown built-in curve {self.curve[0]!r}; '
                   f'valid: {list(specs.CURVE_NAMES)}')
            raise ParameterError(msg)
        if len(self.curve) not in (1, 3):
            msg = f'--curve: parameter curve = {list(self.curve)!r}: expected one built-in name or three expressions'
            raise ParameterError(msg)


@dataclass(frozen=True, kw_only=True)
class Gait(Section):
    """The wave gait's steps and swings."""

    stride: float = param(specs.STRIDE)
    h_sw: float = param(specs.H_SW)
    beta: float = param(specs.BETA)
    foot_center: str = param(specs.FOOT_CENTER)


@dataclass(frozen=True, kw_only=True)
class OctopodGraph(Section):
    """Which chain of nodes runs, and for how long."""

    graph: str = option(GRAPH)
    stop_after: float = option(STOP_AFTER)


@dataclass(frozen=True, kw_only=True)
class OctopodDynamics(Section):
    """The Newton–Euler dynamics and its force distribution (thesis ch. III)."""

    mode: str = param(specs.MODE)
    force_distribution: str = param(specs.FORCE_DISTRIBUTION)
    mu: float = param(specs.MU)
    f_min: float = param(specs.F_MIN)


@dataclass(frozen=True, kw_only=True)
class OctopodController(Section):
    """The plant's drives and the feedback on the measured body."""

    controller: str = option(CONTROLLER)
    feedback: str = option(FEEDBACK)

    def check(self) -> None:
        """The balance controller places its swing feet itself.

        Raises:
            ParameterError: ``--feedback`` with the balance controller.
        """
        if self.controller == 'balance' and self.feedback != 'none':
            msg = (f'--feedback {self.feedback} is a feedback of the baseline drives (--controller closed_loop): '
                   'the balance controller places the swing feet from the measured body itself')
            raise ParameterError(msg)


@dataclass(frozen=True, kw_only=True)
class BalanceSettings(Section):
    """The balance controller's gains, the friction it assumes and its torque limit (plant graph,
    ``--controller balance``; docs/octopod-balance.md)."""

    body_kp: float = param(specs.BODY_KP)
    body_kd: float = param(specs.BODY_KD)
    ctrl_mu: float = param(specs.CTRL_MU)
    ctrl_margin: float = param(specs.CTRL_MARGIN)
    tau_max: float = param(specs.TAU_MAX)
    touchdown: str = param(specs.TOUCHDOWN)


@dataclass(frozen=True, kw_only=True)
class Disturbances(Section):
    """What the plant does that no controller is told of: a push on a module, a payload."""

    push: float = param(specs.PUSH)
    push_direction: tuple[float, float, float] = param(specs.PUSH_DIRECTION)
    push_at: float = param(specs.PUSH_AT)
    push_duration: float = param(specs.PUSH_DURATION)
    push_module: int = param(specs.PUSH_MODULE)
    payload: float = param(specs.PAYLOAD)


@dataclass(frozen=True, kw_only=True)
class Terrain(Section):
    """The plant's ground beyond the plan's surface: unmodelled bumps (docs/terrain.md)."""

    roughness_amplitude: float = param(specs.ROUGHNESS_AMPLITUDE)
    roughness_wavelength: float = param(specs.ROUGHNESS_WAVELENGTH)
    roughness_seed: int = param(specs.ROUGHNESS_SEED)


_GAINS_NOTE = "the controller's: 30/1 for balance (a low-gain inner loop), 200/5 otherwise"


@dataclass(frozen=True, kw_only=True)
class OctopodPlant(Section):
    """The MuJoCo plant: its step, drives and ground."""

    internal_rate_hz: float = param(specs.INTERNAL_RATE_HZ)
    kp: tuple[float, float, float] | None = optional(specs.KP, _GAINS_NOTE)
    kd: tuple[float, float, float] | None = optional(specs.KD, _GAINS_NOTE)
    target: str = param(specs.TARGET)
    friction: float = param(specs.FRICTION)
    impratio: float = param(specs.IMPRATIO)
    noslip_iterations: int = param(specs.NOSLIP_ITERATIONS)
    effort_limit: float = param(specs.EFFORT_LIMIT)
    fall_tilt: float = param(specs.FALL_TILT)
    fall_drop: float = param(specs.FALL_DROP)
    fall_min_feet: int = param(specs.FALL_MIN_FEET)
    fall_time: float = param(specs.FALL_TIME)
    workspace_offset: float = param(specs.WORKSPACE_OFFSET)

    def gains(self, controller: str) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
        """(Kp, Kd) of the drives: the given ones, else the controller's (:data:`DRIVE_GAINS`)."""
        kp0, kd0 = DRIVE_GAINS[controller]
        return (kp0 if self.kp is None else self.kp), (kd0 if self.kd is None else self.kd)


@dataclass(frozen=True, kw_only=True)
class OctopodDrive(Section):
    """Where the body motion comes from: the walk plan, or velocity commands on ``/octopod/cmd_vel``
    integrated online (docs/live.md)."""

    drive: str = param(specs.DRIVE)
    twist_stamped: bool = param(specs.TWIST_STAMPED)
    max_speed: tuple[float, float, float] = param(specs.MAX_SPEED)
    max_accel: tuple[float, float, float] = param(specs.MAX_ACCEL)
    max_jerk: tuple[float, float, float] = param(specs.MAX_JERK)
    command_timeout: float = param(specs.COMMAND_TIMEOUT)
    commands: str = param(specs.COMMANDS)

    def check(self) -> None:
        """The command options need ``--drive cmdvel``.

        Raises:
            ParameterError: a command option with ``--drive plan``.
        """
        if self.drive == 'plan':
            given = sorted(f'--{k.replace("_", "-")}' for k, v in vars(self).items()
                           if k != 'drive' and v != getattr(OctopodDrive, k, v))
            if given:
                msg = f'{", ".join(given)}: need --drive cmdvel (--drive plan walks the curve)'
                raise ParameterError(msg)


@dataclass(frozen=True, kw_only=True)
class OctopodVisuals(Section):
    """What the visuals node draws."""

    visuals_source: str = option(VISUALS_SOURCE)


#: the sections each graph runs (the others must stay at their defaults)
_USES = {'kinematics': ('robot', 'plan', 'gait', 'graph', 'visuals'),
         'dynamics': ('robot', 'plan', 'gait', 'graph', 'visuals', 'dynamics'),
         'plant': ('robot', 'plan', 'gait', 'graph', 'visuals', 'dynamics', 'controller', 'plant', 'disturbances',
                   'terrain'),
         # the balance controller's graph has no dynamics node (the controller computes its torques)
         'balance': ('robot', 'plan', 'gait', 'graph', 'visuals', 'controller', 'balance', 'plant', 'disturbances',
                     'terrain')}


@dataclass(frozen=True, kw_only=True)
class OctopodRun(RunSpec):
    """One octopod run: the walk, the graph that runs it and what the nodes do."""

    ROBOT = 'octopod'

    robot: OctopodRobot = field(default_factory=OctopodRobot)
    plan: WalkPlan = field(default_factory=WalkPlan)
    gait: Gait = field(default_factory=Gait)
    graph: OctopodGraph = field(default_factory=OctopodGraph)
    dynamics: OctopodDynamics = field(default_factory=OctopodDynamics)
    controller: OctopodController = field(default_factory=OctopodController)
    balance: BalanceSettings = field(default_factory=BalanceSettings)
    plant: OctopodPlant = field(default_factory=OctopodPlant)
    disturbances: Disturbances = field(default_factory=Disturbances)
    terrain: Terrain = field(default_factory=Terrain)
    visuals: OctopodVisuals = field(default_factory=OctopodVisuals)
    drive: OctopodDrive = field(default_factory=OctopodDrive)

    @property
    def simulated(self) -> float:
        """The part of the walk the run simulates [s]: ``--stop-after``, else the whole ``--duration``."""
        return self.graph.stop_after or self.plan.duration

    @property
    def balanced(self) -> bool:
        """The run is a plant run with the balance controller."""
        return self.graph.graph == 'plant' and self.controller.controller == 'balance'

    def check(self) -> None:
        """Options the chosen graph does not run stay at their defaults; the open loop has no
        gains; the markers draw a measured state only where a plant measures it; a shortened
        simulation is shorter than the walk.

        Raises:
            ParameterError: naming the options and why.
        """
        kind = self.graph.graph
        given = changed(self)
        if self.balanced and self.drive.drive == 'cmdvel':
            msg = ('--drive cmdvel: the balance controller follows a planned walk (its ground normals and required '
                   'friction come from the plan); drive with --controller closed_loop (docs/live.md)')
            raise ParameterError(msg)
        uses = _USES['balance' if self.balanced else kind]
        unused = [f.info.flag for f in fields_of(type(self))
                  if f.section not in (*uses, 'drive', 'execution', 'output') and f.name in given]
        if unused and self.balanced:
            verb = 'needs' if len(unused) == 1 else 'need'
            msg = (f'{", ".join(unused)} {verb} the baseline drives (--controller closed_loop): the balance '
                   'controller computes its own torques (no dynamics node)')
            raise ParameterError(msg)
        if unused and kind == 'plant':
            msg = f'{", ".join(unused)}: the balance controller\'s settings need --controller balance'
            raise ParameterError(msg)
        if unused:
            needs = 'the plant graph' if all(f in _plant_flags() for f in unused) else 'the dynamics or plant graph'
            verb = 'needs' if len(unused) == 1 else 'need'
            msg = f'{", ".join(unused)} {verb} {needs} (--graph {kind} runs no node that uses them)'
            raise ParameterError(msg)
        fixed = sorted(set(CONTROLLERS[self.controller.controller]) & set(given))
        if fixed:
            msg = (f'--controller {self.controller.controller} sets {fixed} itself (Kp = Kd = 0 is the open loop); '
                   'drop them')
            raise ParameterError(msg)
        if self.visuals.visuals_source == 'measured' and kind != 'plant':
            msg = f'--visuals-source measured needs the plant graph (--graph {kind}): nothing is measured'
            raise ParameterError(msg)
        if self.graph.stop_after >= self.plan.duration:
            msg = (f'--stop-after {self.graph.stop_after:g} s: must be < --duration {self.plan.duration:g} s '
                   '(0: the whole walk)')
            raise ParameterError(msg)

    def run_name(self) -> str:
        """The run's name (module docstring)."""
        plan, dyn, ctrl = self.plan, self.dynamics, self.controller
        curve = plan.curve[0] if len(plan.curve) == 1 else f'curve-{name_token(plan.curve)}'
        surface = 'plane' if plan.surface == 'z' else f'surface-{digest(plan.surface)}'
        kind = self.graph.graph
        last = 'kinematics' if kind == 'kinematics' else dyn.mode
        qp = kind != 'kinematics' and dyn.force_distribution != 'min_norm'
        if qp:  # the QP and its non-default conditions follow the mode
            defaults = OctopodDynamics()
            last += (f'_{dyn.force_distribution}' + (f'_mu{name_token(dyn.mu)}' if dyn.mu != defaults.mu else '')
                     + (f'_fmin{name_token(dyn.f_min)}' if dyn.f_min != defaults.f_min else ''))
        if kind == 'plant':
            last += f'_plant_{ctrl.controller}' + ('' if ctrl.feedback == 'none' else f'_{ctrl.feedback}')
        source = self.visuals.visuals_source
        if source and source != ('measured' if kind == 'plant' else 'plan'):
            last += f'_visuals_{source}'
        if self.graph.stop_after:
            last += f'_first{name_token(self.graph.stop_after)}s'
        extras = {k: v for k, v in changed(self).items() if k not in _NOT_EXTRAS and not (qp and k in ('mu', 'f_min'))}
        return '_'.join([curve, surface, f'{name_token(plan.duration)}s', *extras_text(extras), last])

    @classmethod
    def parse_run_name(cls, name: str) -> dict[str, object]:
        """The fields ``name`` names, by flat name (free text as a :class:`Digest`).

        Raises:
            ParameterError: ``name`` is not an octopod run name.
        """
        head, tail = _HEAD.match(name), _TAIL.search(name)
        if head is None or tail is None or tail.start() < head.end():
            msg = f'{name!r} is not an octopod run name'
            raise ParameterError(msg)
        spec = {f.name: f.info.spec for f in fields_of(cls) if f.info.named}
        out: dict[str, object] = {}
        curve = head['curve']
        out['curve'] = Digest(curve[len('curve-'):]) if curve.startswith('curve-') else (curve,)
        surface = head['surface']
        out['surface'] = 'z' if surface == 'plane' else Digest(surface[len('surface-'):])
        out['duration'] = parse_token(head['duration'], spec['duration'])
        out['graph'] = 'kinematics' if tail['kinematics'] else ('plant' if tail['controller'] else 'dynamics')
        if tail['mode']:
            out['mode'] = tail['mode']
            out['force_distribution'] = tail['qp'] or 'min_norm'
        for key, group in (('mu', 'mu'), ('f_min', 'fmin'), ('stop_after', 'stop')):
            if tail[group]:
                out[key] = parse_token(tail[group], spec[key])
        if tail['controller']:
            out['controller'], out['feedback'] = tail['controller'], tail['feedback'] or 'none'
        if tail['visuals']:
            out['visuals_source'] = tail['visuals']
        middle = name[head.end():tail.start()].strip('_')
        out.update(parse_extras(middle, (s for k, s in spec.items() if k not in _NOT_EXTRAS)))
        return out


#: fields the run name spells in its fixed parts (or never), not as ``<name><value>``
_NOT_EXTRAS = frozenset({'curve', 'surface', 'duration', 'mode', 'force_distribution', 'graph', 'controller',
                         'feedback', 'visuals_source', 'stop_after'})


def _plant_flags() -> set[str]:
    return {f.info.flag for f in fields_of(OctopodRun) if f.section in ('controller', 'balance', 'plant',
                                                                          'disturbances', 'terrain')}


def _alternatives(words: tuple[str, ...]) -> str:
    return '|'.join(re.escape(w) for w in words)


_HEAD = re.compile(rf'(?P<curve>{_alternatives(specs.CURVE_NAMES)}|curve-[0-9a-f]{{8}})_'
                   r'(?P<surface>plane|surface-[0-9a-f]{8})_(?P<duration>[^_]+)s(?=_)')
_TAIL = re.compile(
    rf'_(?:(?P<kinematics>kinematics)|(?P<mode>{_alternatives(specs.MODES)})'
    rf'(?:_(?P<qp>{_alternatives(tuple(d for d in specs.FORCE_DISTRIBUTION.choices if d != "min_norm"))})'
    r'(?:_mu(?P<mu>[^_]+))?(?:_fmin(?P<fmin>[^_]+))?)?'
    rf'(?:_plant_(?P<controller>{_alternatives(tuple(CONTROLLERS))})'
    rf'(?:_(?P<feedback>{_alternatives(tuple(f for f in FEEDBACKS if f != "none"))}))?)?)'
    rf'(?:_visuals_(?P<visuals>{_alternatives(specs.VISUALS_SOURCES)}))?(?:_first(?P<stop>[^_]+)s)?$')
