"""The cmdvel drive's inputs without ROS: command scripts and bags, their refusals naming the
parameter and the entry, the drive options' combinations, the live command line."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.live.__main__ import live_argv
from closed_chain_sim.runtime.graph.registry import RegistryError
from octopod_ros.core.planning import BodyCommand
from octopod_ros.nodes.cmdvel import read_commands, write_script
from octopod_ros.robot import LIVE_OPTIONS
from octopod_ros.runspec import OctopodRun

DT = 10_000_000


def test_a_script_gives_commands_on_the_tick_grid(tmp_path: Path) -> None:
    path = write_script(tmp_path / 'c.yaml', [(0.0, 0.075, 0.0, 0.1), (1.234, 0.0, 0.05, 0.0)])
    assert read_commands(str(path), DT) == (BodyCommand(0, 0.075, 0.0, 0.1), BodyCommand(1_230_000_000, 0.0, 0.05, 0.0))
    (tmp_path / 'nan.yaml').write_text('- {t: 2, vx: .nan}\n')
    (cmd,) = read_commands(str(tmp_path / 'nan.yaml'), DT)
    # kept as given: the planner refuses it (with a diagnostic) when it applies it
    assert cmd.stamp_ns == 2_000_000_000 and math.isnan(cmd.vx) and (cmd.vy, cmd.wz) == (0.0, 0.0)
    assert read_commands('', DT) == ()


@pytest.mark.parametrize(('text', 'match'), [
    ('{t: 1}', 'expected a list of'),
    ('- {vx: 1}', r'entry 0 = .*expected keys t \(required\), vx, vy, wz'),
    ('- {t: 0}\n- {t: 1, speed: 2}', r'entry 1 = .*expected keys'),
    ('- {t: -1}', r'entry 0: t = -1.0: expected a finite time >= 0 s'),
    ('- {t: 0, vx: fast}', 'entry 0 = .*expected numbers'),
    ('- [', 'cannot read the command script'),
])
def test_bad_scripts_are_refused_naming_the_entry(tmp_path: Path, text: str, match: str) -> None:
    path = tmp_path / 'bad.yaml'
    path.write_text(text)
    with pytest.raises(ParameterError, match=rf"parameter commands = '.*bad.yaml': {match}"):
        read_commands(str(path), DT)


def test_a_path_that_is_no_bag_is_refused(tmp_path: Path) -> None:
    with pytest.raises(ParameterError, match=r"parameter commands = '.*nowhere': not a readable bag nor a \.yaml"):
        read_commands(str(tmp_path / 'nowhere'), DT)


def test_the_drive_options_need_the_cmdvel_drive() -> None:
    with pytest.raises(ParameterError, match=r'--commands, --twist-stamped: need --drive cmdvel'):
        OctopodRun.of(twist_stamped=True, commands='x.yaml')
    run = OctopodRun.of(drive='cmdvel', graph='kinematics', max_speed=(0.1, 0.05, 0.2))
    name = run.run_name()
    assert name.startswith('line_plane_40s_drivecmdvel_max_speed') and name.endswith('_kinematics')
    assert OctopodRun.parse_run_name(name)['drive'] == 'cmdvel'


def test_the_live_command_line_is_the_robots_live_options_then_the_users() -> None:
    assert live_argv(['--robot', 'octopod', '--live-port', '9000']) == [
        'octopod', *LIVE_OPTIONS, '--overwrite', '--live-port', '9000']
    with pytest.raises(RegistryError, match=r'--robot diamond: this robot cannot be driven live'):
        live_argv(['--robot', 'diamond'])


def test_the_live_command_runs_the_driven_settings() -> None:
    from closed_chain_sim.runtime.runner.cli import parse_command
    from closed_chain_sim.spec.run import flat
    from octopod_ros.driven import DRIVEN

    spec, _ = parse_command(live_argv(['--robot', 'octopod']))
    values = flat(spec)
    assert {key: values[key] for key in DRIVEN} == DRIVEN
    assert values['surface'] == 'z' and values['pace'] == 1.0 and values['live'] is True
