"""The diamond robot's run spec: one typed, frozen description of a run, section by section.

A field that is a node parameter takes its type, default, bounds, unit and help from the node's
declaration in :mod:`diamond_ros.specs`; the run's own options (which graph) are declared here.
The command line, the launch arguments, the graph (:mod:`diamond_ros.graph`), the run name and
the YAML beside the bag all derive from a :class:`DiamondRun`.

The run name (:meth:`DiamondRun.run_name`) is ``<set>_<direction>``, then a non-default
traversal time (``5s``) and tick rate (``200hz``), every other changed field as
``<name><value>`` (sorted; the gains against the controller's defaults), then the loop
(``open_loop``, ``closed_loop``, ``computed_torque``; none in the kinematics graph), e.g.
``T2_right_to_left_open_loop`` or ``T2_right_to_left_5s_kp10_closed_loop``;
:meth:`DiamondRun.parse_run_name` reads it back.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.spec.fields import Section, option, optional, param
from closed_chain_sim.spec.names import extras_text, name_token, parse_extras, parse_token
from closed_chain_sim.spec.param import ParamSpec
from closed_chain_sim.spec.run import RunSpec, changed, fields_of

from . import specs

__all__ = ['DEFAULT_GAINS', 'GRAPHS', 'LOOP_NAMES', 'DiamondController', 'DiamondGraph', 'DiamondPlant',
           'DiamondRobot', 'DiamondRun', 'Trajectory']

#: the node chains of a run (:mod:`diamond_ros.graph`)
GRAPHS = ('kinematics', 'dynamics')
#: default feedback gains (docs/decisions/diamond-controllers.md): joint PD [N·m/rad, N·m·s/rad];
#: computed torque [1/s², 1/s]
DEFAULT_GAINS = {'none': (0.0, 0.0), 'pd': (5.0, 0.2), 'computed_torque': (400.0, 40.0)}
#: the closing word of a run name, per controller
LOOP_NAMES = {'none': 'open_loop', 'pd': 'closed_loop', 'computed_torque': 'computed_torque'}

GRAPH = ParamSpec('graph', 'dynamics', 'kinematics: trajectory -> IK; dynamics: ... -> dynamics -> plant',
                  choices=GRAPHS)
_GAINS_NOTE = (f'per controller, pd {DEFAULT_GAINS["pd"]}, computed_torque {DEFAULT_GAINS["computed_torque"]} '
               'as (kp, kd)')


@dataclass(frozen=True, kw_only=True)
class DiamondRobot(Section):
    """The robot description (thesis Appendix B) with a run's changes."""

    inertia_about: str = param(specs.INERTIA_ABOUT)
    payload_mass: float = param(specs.PAYLOAD_MASS)


@dataclass(frozen=True, kw_only=True)
class Trajectory(Section):
    """The semi-ellipse of the tool point (thesis §5.2.1)."""

    trajectory_set: str = param(specs.TRAJECTORY_SET, flag='--set')
    direction: str = param(specs.DIRECTION)
    duration: float = param(specs.DURATION)


@dataclass(frozen=True, kw_only=True)
class DiamondGraph(Section):
    """Which chain of nodes runs, at which tick rate."""

    graph: str = option(GRAPH)
    rate_hz: float = param(specs.RATE_HZ, flag='--rate')


@dataclass(frozen=True, kw_only=True)
class DiamondController(Section):
    """The feedback on top of the feedforward torque (dynamics graph)."""

    controller: str = param(specs.CONTROLLER)
    kp: float | None = optional(specs.KP, _GAINS_NOTE)
    kd: float | None = optional(specs.KD, _GAINS_NOTE)

    def gains(self) -> tuple[float, float]:
        """(kp, kd): the given ones, else the controller's defaults."""
        kp0, kd0 = DEFAULT_GAINS[self.controller]
        return (kp0 if self.kp is None else self.kp), (kd0 if self.kd is None else self.kd)


@dataclass(frozen=True, kw_only=True)
class DiamondPlant(Section):
    """The simulated plant's start and integration (dynamics graph)."""

    initial_offset: tuple[float, float] = param(specs.INITIAL_OFFSET)
    rtol: float = param(specs.RTOL)
    atol: float = param(specs.ATOL)


@dataclass(frozen=True, kw_only=True)
class DiamondRun(RunSpec):
    """One diamond run: the trajectory, the graph that runs it and what the nodes do."""

    ROBOT = 'diamond'

    robot: DiamondRobot = field(default_factory=DiamondRobot)
    plan: Trajectory = field(default_factory=Trajectory)
    graph: DiamondGraph = field(default_factory=DiamondGraph)
    controller: DiamondController = field(default_factory=DiamondController)
    plant: DiamondPlant = field(default_factory=DiamondPlant)

    def check(self) -> None:
        """Controller and plant options need the dynamics graph.

        Raises:
            ParameterError: naming the options.
        """
        if self.graph.graph == 'kinematics':
            given = changed(self)
            unused = [f.info.flag for f in fields_of(type(self))
                      if f.section in ('controller', 'plant') and f.name in given]
            if unused:
                verb = 'needs' if len(unused) == 1 else 'need'
                msg = f'{", ".join(unused)} {verb} the dynamics graph (--graph kinematics runs no controller or plant)'
                raise ParameterError(msg)

    def run_name(self) -> str:
        """The run's name (module docstring)."""
        plan, graph, ctrl = self.plan, self.graph, self.controller
        defaults = DiamondRun()
        parts = [plan.trajectory_set, plan.direction]
        parts += [f'{name_token(plan.duration)}s'] if plan.duration != defaults.plan.duration else []
        parts += [f'{name_token(graph.rate_hz)}hz'] if graph.rate_hz != defaults.graph.rate_hz else []
        extras: dict[str, object] = {k: v for k, v in changed(self).items() if k not in _NOT_EXTRAS}
        if graph.graph == 'dynamics':
            for key, value, default in zip(('kp', 'kd'), ctrl.gains(), DEFAULT_GAINS[ctrl.controller], strict=True):
                if value != default:
                    extras[key] = value
        return '_'.join([*parts, *extras_text(extras), *([LOOP_NAMES[ctrl.controller]] if graph.graph == 'dynamics'
                                                          else [])])

    @classmethod
    def parse_run_name(cls, name: str) -> dict[str, object]:
        """The fields ``name`` names, by flat name (free text as a
        :class:`~closed_chain_sim.spec.names.Digest`).

        Raises:
            ParameterError: ``name`` is not a diamond run name.
        """
        m = _NAME.fullmatch(name)
        if m is None:
            msg = f'{name!r} is not a diamond run name'
            raise ParameterError(msg)
        spec = {f.name: f.info.spec for f in fields_of(cls) if f.info.named}
        out: dict[str, object] = {'trajectory_set': m['set'], 'direction': m['direction']}
        if m['duration']:
            out['duration'] = parse_token(m['duration'], spec['duration'])
        if m['rate']:
            out['rate_hz'] = parse_token(m['rate'], spec['rate_hz'])
        loop = m['loop']
        out['graph'] = 'dynamics' if loop else 'kinematics'
        if loop:
            out['controller'] = next(c for c, word in LOOP_NAMES.items() if word == loop)
        named = _NOT_EXTRAS - {'kp', 'kd'}  # the gains are spelled as extras, against the controller's defaults
        out.update(parse_extras(m['extras'] or '', (s for k, s in spec.items() if k not in named)))
        return out


#: fields the run name spells in its fixed parts (or never), not as ``<name><value>``
_NOT_EXTRAS = frozenset({'trajectory_set', 'direction', 'duration', 'rate_hz', 'graph', 'controller', 'kp', 'kd'})
_NAME = re.compile(
    '(?P<set>[^_]+)_(?P<direction>' + '|'.join(specs.DIRECTION.choices) + ')'
    r'(?:_(?P<duration>[0-9][0-9.e+-]*)s)?(?:_(?P<rate>[0-9][0-9.e+-]*)hz)?(?:_(?P<extras>.+?))??'
    '(?:_(?P<loop>' + '|'.join(LOOP_NAMES.values()) + '))?')
