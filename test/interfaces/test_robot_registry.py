"""Robots come from the registry (entry-point group closed_chain_sim.robots): the runner's help
lists them and each robot's options, the demo offers them, and a robot registered at run time
appears too (a fresh source checkout: test_layout.py)."""

from __future__ import annotations

import argparse

import pytest

from closed_chain_sim.runtime import registry
from closed_chain_sim.runtime.registry import GROUP, RegistryError, Robot, robot, robots
from closed_chain_sim.runtime.runner import main as run_graph_main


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
    assert 'diamond   Diamond pick-and-place robot' in out and 'octopod   Octopod walker' in out
    assert '`run_graph <robot> --help` lists the options of that robot.' in out


@pytest.mark.parametrize(('name', 'expected'), [
    ('diamond', ['--set TRAJECTORY_SET', '(default: T2)', '--controller {none,pd,computed_torque}',
                 'traversal time T = sim duration [s]; > 0 (default: 3.0)', '--payload-mass KG',
                 '>= 0 (default: 0.0)', '--output-dir']),
    ('octopod', ['--duration S', '(default: 40.0)', '--mode {static,dynamic}', '--curve CURVE [CURVE ...]',
                 "(default: line)", '|beta| < pi/2 (default: 0.0)', '--processes']),
])
def test_robot_help_lists_its_options_with_help_and_defaults(name: str, expected: list[str],
                                                             capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        run_graph_main([name, '--help'])
    out = ' '.join(capsys.readouterr().out.split())  # argparse wraps lines
    for text in expected:
        assert ' '.join(text.split()) in out, text


def test_a_robot_registered_at_run_time_is_offered(capsys: pytest.CaptureFixture[str]) -> None:
    def add(parser: argparse.ArgumentParser) -> None:
        parser.add_argument('--legs', type=int, default=6, help='number of legs (default: 6)')

    toy = Robot(name='toy', summary='A toy robot', add_arguments=add,
                graph_from_args=lambda _args: robot('diamond').graph([]), run_demo=lambda _out, _args: [])
    registry.register(toy)
    try:
        assert list(robots()) == ['diamond', 'octopod', 'toy']
        with pytest.raises(SystemExit):
            run_graph_main(['toy', '--help'])
        assert 'number of legs (default: 6)' in capsys.readouterr().out
        assert toy.options()[0].dest == 'legs'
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
