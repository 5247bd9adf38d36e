"""The run spec: one typed, frozen description of a run, from which the command line, the graph,
the YAML beside the bag and the grid of a sweep derive; node parameters declared once."""

from __future__ import annotations

import dataclasses
import subprocess
import sys
from dataclasses import dataclass, field

import pytest
import yaml

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.runtime.graph.registry import robot
from closed_chain_sim.spec.fields import Section, option, param
from closed_chain_sim.spec.files import spec_data, spec_from_data, spec_text
from closed_chain_sim.spec.param import ParamSpec
from closed_chain_sim.spec.run import RunSpec, fields_of, flat
from closed_chain_sim.spec.sweep import SweepError, grid
from diamond_ros import specs as diamond_specs
from diamond_ros.graph import CHAINS as DIAMOND_CHAINS
from diamond_ros.runspec import DiamondRun
from octopod_ros import specs as octopod_specs
from octopod_ros.graph import FEEDBACK_CHAIN, TRAJECTORY_CMDVEL
from octopod_ros.runspec import OctopodRun

ROBOTS = [(OctopodRun, octopod_specs.NODES), (DiamondRun, diamond_specs.NODES)]
# the octopod's largest graph, and the cmdvel drive's trajectory node (the drive options)
FULL_CHAINS = {OctopodRun: (*FEEDBACK_CHAIN, TRAJECTORY_CMDVEL), DiamondRun: DIAMOND_CHAINS['dynamics']}


@pytest.mark.parametrize(('cls', 'nodes'), ROBOTS, ids=['octopod', 'diamond'])
def test_a_node_parameter_field_is_the_node_declaration(cls: type[RunSpec], nodes: tuple) -> None:
    """Type, default, bounds, unit and help of such a field are the node's own ParamSpec (the same
    object), and some node of the robot's largest graph declares it (so it reaches that node)."""
    declared = [p for decl in nodes for p in decl.all_params()]
    chain = {p.name for node in FULL_CHAINS[cls] for p in node.decl.all_params()}
    node_fields = [f for f in fields_of(cls) if f.info.node]
    assert len(node_fields) >= 12
    for f in node_fields:
        assert any(p is f.info.spec for p in declared), f.path
        assert f.name in chain, f.path
    for f in fields_of(cls):  # the run's own options are declared once, beside the spec
        if not f.info.node:
            assert not any(p.name == f.name and p is f.info.spec for p in declared), f.path


@pytest.mark.parametrize('cls', [OctopodRun, DiamondRun])
def test_flat_names_and_flags_are_unique(cls: type[RunSpec]) -> None:
    names = [f.name for f in fields_of(cls)]
    flags = [f.info.flag for f in fields_of(cls)]
    assert len(set(names)) == len(names) and len(set(flags)) == len(flags)
    assert [f.section for f in fields_of(cls)][-2:] == ['output', 'output']  # the shared sections last


def test_a_name_two_sections_share_is_refused() -> None:
    spec = ParamSpec('legs', 6, 'Legs', ge=1)

    @dataclass(frozen=True, kw_only=True)
    class Front(Section):
        legs: int = option(spec)

    @dataclass(frozen=True, kw_only=True)
    class Back(Section):
        legs: int = option(spec)

    @dataclass(frozen=True, kw_only=True)
    class Twice(RunSpec):
        front: Front = field(default_factory=Front)
        back: Back = field(default_factory=Back)

    with pytest.raises(TypeError, match=r"Twice: name 'legs' of back.legs is also that of front.legs"):
        fields_of(Twice)

    @dataclass(frozen=True, kw_only=True)
    class Misnamed(Section):
        arms: int = param(spec)

    with pytest.raises(TypeError, match=r"field arms: its ParamSpec is named 'legs'"):
        Misnamed()


def test_values_are_converted_checked_and_frozen() -> None:
    run = OctopodRun.of(duration=10, curve=['gamma', '0', '0'], graph='plant', kp=[1, 2, 3])
    assert run.plan.duration == 10.0 and type(run.plan.duration) is float
    assert run.plan.curve == ('gamma', '0', '0') and run.plant.kp == (1.0, 2.0, 3.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        run.plan.duration = 20.0  # type: ignore[misc]
    assert hash(run) == hash(OctopodRun.of(duration=10.0, curve=('gamma', '0', '0'), graph='plant', kp=(1, 2, 3)))
    assert run.with_values(duration=10.0) == run and run.with_values(duration=20.0) != run


@pytest.mark.parametrize('name', ['octopod', 'diamond'])
def test_the_command_line_is_generated_from_the_spec(name: str, monkeypatch: pytest.MonkeyPatch) -> None:
    """``run_graph <robot> --help`` has one option per field: its flag, its help text (unit and
    bounds) and its default, in the group of its section."""
    monkeypatch.setenv('COLUMNS', '100000')  # argparse wraps at the terminal width: no wrapping
    entry = robot(name)
    lines = entry.parser().format_help().splitlines()
    options: dict[str, str] = {}  # first flag -> its entry (flags, metavar and help, joined)
    for line in lines:
        if line.startswith('  -'):
            flag = line.split()[0].rstrip(',')
            options[flag] = line.strip()
        elif line.startswith('    ') and options:
            options[flag] += ' ' + line.strip()
    for f in fields_of(entry.spec):
        shown = f.info.note if f.info.optional else f.info.spec.default_text()
        text = options[f.info.flag]
        assert f.info.spec.help_text(choices=False) in text, (f.path, text)
        assert text.endswith(f'(default: {shown})'), (f.path, text)
    for section in dict.fromkeys(f.section for f in fields_of(entry.spec)):
        assert f'{section} ({name} run spec section):' in lines


def test_options_on_the_command_line_give_the_spec() -> None:
    octopod, diamond = robot('octopod'), robot('diamond')
    argv = ['--graph', 'plant', '--duration', '4', '--gamma-f', '0.3', '--curve', 'gamma', '0', '0.1*gamma',
            '--surface', 'z - 0.1*x', '--kp', '100', '100', '150', '--L-s', '0.23', '--rate', '200', '--window', '4']
    want = OctopodRun.of(graph='plant', duration=4.0, gamma_f=0.3, curve=('gamma', '0', '0.1*gamma'),
                         surface='z - 0.1*x', kp=(100.0, 100.0, 150.0), L_s=0.23, rate_hz=200.0, window=4)
    assert octopod.spec_of(argv) == want
    assert diamond.spec_of(['--set', 'T1', '--controller', 'pd', '--kd', '0.3']) == DiamondRun.of(
        trajectory_set='T1', controller='pd', kd=0.3)
    base = DiamondRun.of(duration=2.0, controller='pd')  # options on top of a base change only what they name
    assert diamond.spec_of(['--direction', 'left_to_right'], base) == base.with_values(direction='left_to_right')
    assert '(default: 2.0)' in diamond.parser(base=base).format_help()


VARIANTS = [OctopodRun(), OctopodRun.of(graph='plant', controller='closed_loop', feedback='swing_pose', friction=0.6,
                                        kp=(1.0, 2.0, 3.0), surface='z - 0.1*x', curve=('gamma', '0', '0.1*gamma'),
                                        stop_after=4.0),
            OctopodRun.of(graph='kinematics', processes=True, window=1, output_dir='/tmp/x', domain_id=7),
            DiamondRun(), DiamondRun.of(controller='computed_torque', kp=100.0, initial_offset=(0.001, 0.0)),
            DiamondRun.of(graph='kinematics', rate_hz=200.0, storage='sqlite3')]


@pytest.mark.parametrize('run', VARIANTS, ids=lambda r: r.run_name())
def test_the_spec_yaml_reads_back_to_the_same_spec(run: RunSpec) -> None:
    data = yaml.safe_load(spec_text(run))
    assert data == spec_data(run)
    assert data['robot'] == run.ROBOT and data['run_name'] == run.run_name()
    assert spec_from_data(type(run), data) == run
    written = {f.name: data['spec'][f.section][f.name] for f in fields_of(type(run))}  # every field, defaults too
    assert written == {k: list(v) if isinstance(v, tuple) else v for k, v in flat(run).items()}


def test_a_spec_yaml_with_unknown_or_bad_entries_is_refused() -> None:
    data = spec_data(DiamondRun())
    with pytest.raises(ParameterError, match=r"run spec: a 'diamond' run, not a 'octopod' one"):
        spec_from_data(OctopodRun, data)
    with pytest.raises(ParameterError, match=r"unknown section 'gait'; valid: \['robot', 'plan', 'graph'"):
        spec_from_data(DiamondRun, {'gait': {}})
    with pytest.raises(ParameterError, match=r"unknown field plan.speed; valid: \['direction', 'duration'"):
        spec_from_data(DiamondRun, {'plan': {'speed': 1.0}})
    with pytest.raises(ParameterError, match=r'^--duration: parameter duration = -1.0 s: must be > 0$'):
        spec_from_data(DiamondRun, {'plan': {'duration': -1}})
    assert spec_from_data(DiamondRun, {'plan': {'duration': 2}}) == DiamondRun.of(duration=2.0)


def test_a_sweep_grid_is_every_combination_validated() -> None:
    base = OctopodRun.of(graph='plant', controller='closed_loop', duration=4.0, gamma_f=0.3)
    runs = grid({'plant.friction': [0.6, 1.0], 'force_distribution': ['min_norm', 'contact_qp']}, base)
    assert [(r.plant.friction, r.dynamics.force_distribution) for r in runs] == [
        (0.6, 'min_norm'), (0.6, 'contact_qp'), (1.0, 'min_norm'), (1.0, 'contact_qp')]
    assert len({r.run_name() for r in runs}) == 4
    assert grid({}, base) == [base]


def test_a_sweep_names_each_bad_combination() -> None:
    base = OctopodRun.of(duration=4.0, gamma_f=0.3)
    with pytest.raises(SweepError) as err:
        grid({'graph': ['dynamics', 'plant'], 'friction': [-1.0, 0.5]}, base)
    problems = [(c, reason) for c, reason in err.value.problems]
    assert problems == [
        ({'graph': 'dynamics', 'friction': -1.0}, '--friction: parameter friction = -1.0: must be >= 0'),
        ({'graph': 'dynamics', 'friction': 0.5}, '--friction needs the plant graph (--graph dynamics runs no node '
                                                 'that uses them)'),
        ({'graph': 'plant', 'friction': -1.0}, '--friction: parameter friction = -1.0: must be >= 0')]
    assert "{graph: 'dynamics', friction: 0.5}: --friction needs the plant graph" in str(err.value)
    with pytest.raises(SweepError, match=r"octopod runs have no option 'frictoin'"):
        grid({'frictoin': [1.0]}, base)
    with pytest.raises(SweepError, match=r"\{plant.friction: \[\]\}: expected a non-empty list of values"):
        grid({'plant.friction': []}, base)
    with pytest.raises(SweepError, match=r'the same run as \{duration: 4\} \(line_plane_4s_gamma_f0.3_dynamic\)'):
        grid({'duration': [4, 4.0]}, base)


def test_the_spec_graph_and_launch_modules_import_no_node_and_no_rclpy() -> None:
    """The run spec, node declarations, graphs and launch arguments are plain Python: building
    every robot's graph imports no node module, no rclpy, no rosbags."""
    code = ('import sys\n'
            'from closed_chain_sim.runtime.graph.registry import robots\n'
            'from closed_chain_sim.runtime.graph.launch_support import launch_arguments\n'
            'for entry in robots().values():\n'
            '    entry.graph_of(entry.spec()); launch_arguments(entry)\n'
            'from octopod_ros.graph import octopod_graph\n'
            'from octopod_ros.runspec import OctopodRun\n'
            'octopod_graph(OctopodRun.of(graph="plant", controller="closed_loop", feedback="swing_pose"))\n'
            'octopod_graph(OctopodRun.of(graph="plant"))\n'
            'bad = sorted(m for m in sys.modules if m.split(".")[0] in ("rclpy", "rosbags") or ".nodes." in m)\n'
            'print(bad)\n')
    proc = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True, timeout=120, check=False)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == '[]'


def test_a_node_refusing_its_parameters_is_named_with_the_options_given_to_it() -> None:
    """A check only the node can make (its core: the plant's contact time constant against its
    step) names the options of the run that reached the node, as the user typed them (the plan's
    among them: the plant builds its ground from the planned walk), and names each parameter set by
    an option by that option."""
    from closed_chain_sim.runtime.runner.run import check_spec
    from octopod_ros.graph import octopod_graph

    run = OctopodRun.of(graph='plant', controller='closed_loop', duration=0.5, gamma_f=0.0375, internal_rate_hz=100.0,
                        friction=0.8)
    with pytest.raises(ParameterError, match=r'^--internal-rate-hz = 100 Hz is too low: .* valid range: '
                                             r'--internal-rate-hz >= 500 Hz .* \(the '
                                             r'options given to octopod_plant: --gamma-f 0\.0375, --duration 0\.5, '
                                             r'--internal-rate-hz 100\.0, --friction 0\.8\)$'):
        check_spec(run, octopod_graph(run))
