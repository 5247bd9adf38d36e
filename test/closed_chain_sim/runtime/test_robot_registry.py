"""Robots come from the registry (entry-point group closed_chain_sim.robots): the runner's help
lists them and each robot's options, the demo offers them, and a robot registered at run time
appears too (a fresh source checkout: test_layout.py)."""

from __future__ import annotations

from dataclasses import dataclass, field

import pytest

from closed_chain_sim.runtime.graph import registry
from closed_chain_sim.runtime.graph.registry import GROUP, RegistryError, Robot, robot, robots
from closed_chain_sim.runtime.runner import main as run_graph_main
from closed_chain_sim.spec.fields import Section, option
from closed_chain_sim.spec.param import ParamSpec
from closed_chain_sim.spec.run import RunSpec

LEGS = ParamSpec('legs', 6, 'Number of legs', ge=1)


@dataclass(frozen=True, kw_only=True)
class ToyBody(Section):
    legs: int = option(LEGS)


@dataclass(frozen=True, kw_only=True)
class ToyRun(RunSpec):
    ROBOT = 'toy'
    body: ToyBody = field(default_factory=ToyBody)

    def run_name(self) -> str:
        return f'toy_{self.body.legs}'


def test_both_robots_are_registered_by_entry_points() -> None:
    from importlib.metadata import entry_points

    assert {ep.name: ep.value for ep in entry_points(group=GROUP)} == {
        'diamond': 'diamond_ros.robot:ROBOT', 'octopod': 'octopod_ros.robot:ROBOT'}
    assert list(robots()) == ['diamond', 'octopod']
    assert robot('diamond').graph().run_name == 'T2_right_to_left_open_loop'


def test_unknown_robot_lists_the_registered_ones() -> None:
    from closed_chain_sim.core.errors import ParameterError

    with pytest.raises(ParameterError, match=r"unknown robot 'hexapod'; registered: \['diamond', 'octopod'\]"):
        robot('hexapod')


def test_run_graph_help_lists_the_robots(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as code:
        run_graph_main(['--help'])
    out = capsys.readouterr().out
    assert code.value.code == 0
    words = ' '.join(out.split())  # argparse aligns and wraps
    assert 'diamond Diamond pick-and-place robot' in words and 'octopod Octopod walker' in words
    assert '--from-bag BAG re-run the run a bag was made with' in words
    assert '`run_graph <robot> --help` lists the options of that robot.' in out


@pytest.mark.parametrize(('name', 'expected'), [
    ('diamond', ['--set TRAJECTORY_SET', '(default: T2)', '--controller {none,pd,computed_torque}',
                 'Traversal time T = the sim duration of a run [s]; > 0 (default: 3.0)', '--payload-mass KG',
                 '>= 0 (default: 0.0)', '--output-dir', '(default: output/<robot>)', 'plan (diamond run spec section)',
                 "--kp KP Proportional gain: N·m/rad (pd) or 1/s² (computed_torque); >= 0 (default: per controller",
                 '--overwrite', '--allow-failures']),
    ('octopod', ['--duration S', '(default: 40.0)', '--mode {static,dynamic}', '--curve CURVE [CURVE ...]',
                 "(default: line)", '|beta| < pi/2 (default: 0.0)', '--processes', '--friction FRICTION',
                 '--stop-after S', '--window WINDOW', '--L-s M']),
])
def test_robot_help_lists_its_options_with_help_and_defaults(name: str, expected: list[str],
                                                             capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        run_graph_main([name, '--help'])
    out = ' '.join(capsys.readouterr().out.split())  # argparse wraps lines
    for text in expected:
        assert ' '.join(text.split()) in out, text


def test_a_robot_registered_at_run_time_is_offered(capsys: pytest.CaptureFixture[str]) -> None:
    toy = Robot(name='toy', summary='A toy robot', spec=ToyRun, graph_of=lambda _run: robot('diamond').graph([]),
                nodes=(), run_demo=lambda _out, _args: [])
    registry.register(toy)
    try:
        assert list(robots()) == ['diamond', 'octopod', 'toy']
        with pytest.raises(SystemExit):
            run_graph_main(['toy', '--help'])
        assert 'Number of legs; >= 1 (default: 6)' in capsys.readouterr().out
        assert toy.spec_of(['--legs', '8']) == ToyRun.of(legs=8)
    finally:
        registry.unregister('toy')
    assert 'toy' not in robots()


def test_demo_offers_the_registered_robots(capsys: pytest.CaptureFixture[str]) -> None:
    from closed_chain_sim.demo import main as demo_main

    with pytest.raises(SystemExit):
        demo_main(['--help'])
    out = capsys.readouterr().out
    assert '--robot {all,diamond,octopod}' in out and '--octopod-duration' in out


def test_no_robot_registered_is_a_clear_error(monkeypatch: pytest.MonkeyPatch,
                                              capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setattr(registry, 'entry_points', lambda **_: [])
    with pytest.raises(RegistryError, match=r'no robot is registered'):
        robots()
    assert run_graph_main(['diamond']) == 2
    assert 'run_graph: error: no robot is registered' in capsys.readouterr().err
