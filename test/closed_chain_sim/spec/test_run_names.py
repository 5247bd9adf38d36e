"""Run names encode what was asked: the demo's runs keep their names, any other choice gives
another bag directory, free-text expressions appear as a stable short hash, and a name reads back
to the fields it names."""

from __future__ import annotations

import hashlib
import json

import pytest

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.runtime.graph.registry import robot
from closed_chain_sim.spec.names import Digest, name_token, parse_extras
from closed_chain_sim.spec.run import RunSpec, changed
from diamond_ros.runspec import DiamondRun
from octopod_ros import specs
from octopod_ros.runspec import OctopodRun

SLOPE = {'surface': 'z - 0.1*x', 'curve': ('gamma', '0', '0.1*gamma')}


def _sha8(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()[:8]


@pytest.mark.parametrize(('run', 'name'), [
    (DiamondRun(), 'T2_right_to_left_open_loop'),
    (DiamondRun.of(direction='left_to_right'), 'T2_left_to_right_open_loop'),
    (DiamondRun.of(controller='pd'), 'T2_right_to_left_closed_loop'),
    (DiamondRun.of(direction='left_to_right', controller='pd'), 'T2_left_to_right_closed_loop'),
    (DiamondRun.of(trajectory_set='T1'), 'T1_right_to_left_open_loop'),
    (DiamondRun.of(trajectory_set='T1', direction='left_to_right', controller='pd'), 'T1_left_to_right_closed_loop'),
    (DiamondRun.of(graph='kinematics'), 'T2_right_to_left'),
    (DiamondRun.of(duration=5.0, controller='pd', kp=10.0), 'T2_right_to_left_5s_kp10_closed_loop'),
    (OctopodRun(), 'line_plane_40s_dynamic'),
    (OctopodRun.of(duration=10, mode='static'), 'line_plane_10s_static'),
    (OctopodRun.of(graph='kinematics'), 'line_plane_40s_kinematics'),
    (OctopodRun.of(graph='plant'), 'line_plane_40s_dynamic_plant_balance'),
    (OctopodRun.of(graph='plant', friction=0.6), 'line_plane_40s_friction0.6_dynamic_plant_balance'),
    (OctopodRun.of(graph='plant', push=5), 'line_plane_40s_push5_dynamic_plant_balance'),
    (OctopodRun.of(graph='plant', payload=5), 'line_plane_40s_payload5_dynamic_plant_balance'),
    (OctopodRun.of(graph='plant', controller='closed_loop'), 'line_plane_40s_dynamic_plant_closed_loop'),
    (OctopodRun.of(graph='plant', controller='closed_loop', force_distribution='contact_qp'),
     'line_plane_40s_dynamic_contact_qp_plant_closed_loop'),
    (OctopodRun.of(graph='plant', controller='pd_only'), 'line_plane_40s_dynamic_plant_pd_only'),
    (OctopodRun.of(graph='plant', controller='open_loop', stop_after=10),
     'line_plane_40s_dynamic_plant_open_loop_first10s'),
    (OctopodRun.of(graph='plant', controller='closed_loop', force_distribution='contact_qp', **SLOPE),
     'curve-8c4084db_surface-28379413_40s_dynamic_contact_qp_plant_closed_loop'),
    (OctopodRun.of(graph='plant', controller='closed_loop', force_distribution='contact_qp', feedback='swing_pose'),
     'line_plane_40s_dynamic_contact_qp_plant_closed_loop_swing_pose'),
    (OctopodRun.of(graph='plant', controller='closed_loop', force_distribution='contact_qp', feedback='swing_pose',
                   mu=2, friction=2),
     'line_plane_40s_friction2_dynamic_contact_qp_mu2_plant_closed_loop_swing_pose'),
    (OctopodRun.of(duration=10, gamma_f=0.75, graph='plant', controller='closed_loop'),
     'line_plane_10s_gamma_f0.75_dynamic_plant_closed_loop'),
    (OctopodRun.of(duration=4, force_distribution='contact_qp', mu=0.8, f_min=5),
     'line_plane_4s_dynamic_contact_qp_mu0.8_fmin5'),
    (OctopodRun.of(graph='plant', visuals_source='plan'), 'line_plane_40s_dynamic_plant_balance_visuals_plan'),
], ids=lambda v: v if isinstance(v, str) else '')
def test_the_demo_and_readme_runs_keep_their_names(run: RunSpec, name: str) -> None:
    assert run.run_name() == name


def test_octopod_expressions_are_named_by_their_hash() -> None:
    surface, curve = 'z - 0.05*sin(2*x)', ('gamma', '0.2*sin(gamma)', '0')
    run = OctopodRun.of(duration=10, surface=surface, curve=curve)
    assert run.run_name() == f'curve-{_sha8(json.dumps(list(curve)))}_surface-{_sha8(surface)}_10s_dynamic'
    circle = OctopodRun.of(duration=10, curve=('circle',), gamma_f=3.14)
    assert circle.run_name() == 'circle_plane_10s_gamma_f3.14_dynamic'


OCTOPOD_VARIANTS = [{}, {'surface': 'z - 0.1*x'}, {'surface': 'z - 0.2*x'}, {'curve': ('gamma', '0', '0')},
                    {'curve': ('gamma', '0.1*gamma', '0')}, {'duration': 20.0}, {'mode': 'static'},
                    {'gamma_f': 0.75}, {'body_height': 0.18}, {'stride': 0.08}, {'h_sw': 0.03}, {'beta': 0.1},
                    {'L_s': 0.23}, {'rate_hz': 200.0}, {'robot_description': 'config/octopod.yaml'},
                    {'graph': 'kinematics'}, {'mu': 0.8}, {'f_min': 2.0}, {'force_distribution': 'contact_qp'},
                    {'force_distribution': 'contact_qp', 'mu': 0.8}, {'graph': 'plant'},
                    {'graph': 'plant', 'controller': 'pd_only'},
                    {'graph': 'plant', 'controller': 'closed_loop', 'feedback': 'swing_pose'},
                    {'graph': 'plant', 'friction': 0.6}, {'graph': 'plant', 'kp': (150.0, 150.0, 150.0)},
                    {'graph': 'plant', 'internal_rate_hz': 2000.0}, {'graph': 'plant', 'target': 'hold'},
                    {'graph': 'plant', 'noslip_iterations': 0}, {'graph': 'plant', 'effort_limit': 2.0},
                    {'graph': 'plant', 'impratio': 5.0}, {'graph': 'plant', 'visuals_source': 'plan'},
                    {'graph': 'plant', 'stop_after': 2.5}, {'graph': 'plant', 'controller': 'closed_loop'},
                    {'graph': 'plant', 'push': 5.0}, {'graph': 'plant', 'payload': 5.0},
                    {'graph': 'plant', 'body_kp': 400.0}, {'graph': 'plant', 'gait_style': 'thesis'},
                    {'graph': 'plant', 'ctrl_mu': 0.6}, {'graph': 'plant', 'tau_max': 20.0}]
DIAMOND_VARIANTS = [{}, {'trajectory_set': 'T1'}, {'direction': 'left_to_right'}, {'duration': 5.0},
                    {'rate_hz': 200.0}, {'controller': 'pd'}, {'controller': 'pd', 'kp': 10.0},
                    {'controller': 'pd', 'kd': 0.3}, {'controller': 'computed_torque'},
                    {'payload_mass': 0.1}, {'inertia_about': 'pivot'}, {'initial_offset': (0.001, 0.0)},
                    {'rtol': 1e-9}, {'atol': 1e-11}, {'graph': 'kinematics'}, {'graph': 'kinematics', 'duration': 2.0}]
VARIANTS = [(OctopodRun, {'duration': 10.0, **v}) for v in OCTOPOD_VARIANTS] + [
    (DiamondRun, v) for v in DIAMOND_VARIANTS]


@pytest.mark.parametrize('cls', [OctopodRun, DiamondRun])
def test_every_choice_gives_another_name(cls: type[RunSpec]) -> None:
    names = [cls.of(**v).run_name() for c, v in VARIANTS if c is cls]
    assert len(set(names)) == len(names), names


def _matches(parsed: object, value: object) -> bool:
    if isinstance(parsed, Digest):
        return parsed.matches(value)
    return parsed == value or (isinstance(value, float) and isinstance(parsed, float)
                               and name_token(parsed) == name_token(value))


@pytest.mark.parametrize(('cls', 'values'), VARIANTS, ids=lambda v: v.__name__ if isinstance(v, type) else str(v))
def test_a_name_reads_back_to_the_fields_it_names(cls: type[RunSpec], values: dict[str, object]) -> None:
    """Every named field that is not at its default is read back from the name (free text as its
    digest), and every field read back has the spec's value."""
    run = cls.of(**values)
    parsed = cls.parse_run_name(run.run_name())
    flat_values = {**changed(run)}
    if cls is DiamondRun and run.graph.graph == 'dynamics':  # the gains are named against the controller's
        flat_values.pop('kp', None), flat_values.pop('kd', None)
        flat_values.update(dict(zip(('kp', 'kd'), run.controller.gains(), strict=True)))
    for name, value in flat_values.items():
        if name in ('kp', 'kd') and cls is DiamondRun and name not in parsed:
            continue  # at the controller's default: not named
        assert name in parsed, (name, run.run_name())
        assert _matches(parsed[name], value), (name, parsed[name], value)
    for name, value in parsed.items():
        current = flat_values.get(name, next(v for f, v in _items(run) if f == name))
        assert _matches(value, current), (name, value, current)


def _items(run: RunSpec) -> list[tuple[str, object]]:
    from closed_chain_sim.spec.run import flat

    return list(flat(run).items())


def test_a_run_name_of_another_robot_is_refused() -> None:
    with pytest.raises(ParameterError, match="'line_plane_40s_dynamic' is not a diamond run name"):
        DiamondRun.parse_run_name('line_plane_40s_dynamic')
    with pytest.raises(ParameterError, match='is not an octopod run name'):
        OctopodRun.parse_run_name('T2_right_to_left_open_loop')
    with pytest.raises(ParameterError, match=r"cannot read 'wobble3'"):
        OctopodRun.parse_run_name('line_plane_40s_wobble3_dynamic')


def test_name_tokens() -> None:
    assert [name_token(v) for v in (0.75, 10, 1e-10, True, 'pd', 'a b', 'deadbeef', (1.0, 2.0))] == [
        '0.75', '10', '1e-10', 'true', 'pd', _sha8('a b'), _sha8('deadbeef'), _sha8('[1.0, 2.0]')]
    assert parse_extras('gamma_f0.75_h_sw0.03_L_s0.23', specs.PLAN_PARAMS + specs.GAIT_PARAMS) == {
        'gamma_f': 0.75, 'h_sw': 0.03, 'L_s': 0.23}


def test_cli_runs_with_other_expressions_do_not_share_a_name() -> None:
    """Custom curves and surfaces are named by a hash, not all `curve_surface_10s_dynamic`."""
    octopod = robot('octopod')
    first = octopod.graph(['--duration', '10', '--surface', 'z - 0.05*sin(2*x)', '--curve', 'gamma', '0', '0'])
    second = octopod.graph(['--duration', '10', '--surface', 'z - 0.02*sin(3*y)', '--curve', 'gamma', '0', '0'])
    assert first.run_name != second.run_name
    assert robot('octopod').graph(['--duration', '40']).run_name == 'line_plane_40s_dynamic'


@pytest.mark.parametrize(('cls', 'values', 'message'), [
    (DiamondRun, {'graph': 'kinematics', 'initial_offset': (0.0, 0.001)},
     r'^--initial-offset needs the dynamics graph \(--graph kinematics runs no controller or plant\)$'),
    (DiamondRun, {'graph': 'kinematics', 'controller': 'pd', 'rtol': 1e-9}, r'^--controller, --rtol need the dynamics'),
    (OctopodRun, {'graph': 'kinematics', 'mode': 'static'}, r'^--mode needs the dynamics or plant graph'),
    (OctopodRun, {'friction': 2.0}, r'^--friction needs the plant graph \(--graph dynamics'),
    (OctopodRun, {'graph': 'plant', 'controller': 'open_loop', 'kp': (1.0, 1.0, 1.0)},
     r"^--controller open_loop sets \['kp'\] itself"),
    (OctopodRun, {'visuals_source': 'measured'}, r'^--visuals-source measured needs the plant graph'),
    (OctopodRun, {'graph': 'plant', 'duration': 4.0, 'gamma_f': 0.3, 'stop_after': 4.0},
     r'^--stop-after 4 s: must be <'),
    (OctopodRun, {'curve': ('spiral',)}, r"^--curve: .*unknown built-in curve 'spiral'; valid: \['line', 'circle'\]"),
    (OctopodRun, {'curve': ('gamma', '0')}, r'^--curve: .*expected one built-in name or three expressions'),
    (OctopodRun, {'duration': -2}, r'^--duration: parameter duration = -2.0 s: must be > 0$'),
    (OctopodRun, {'L_s': 'wide'}, r"^--L-s: parameter L_s = 'wide': expected a number$"),
    (OctopodRun, {'durration': 2.0}, r"^octopod runs have no option 'durration'; valid: \["),
])
def test_a_combination_the_graph_cannot_run_names_the_options(cls: type[RunSpec], values: dict[str, object],
                                                              message: str) -> None:
    with pytest.raises(ParameterError, match=message):
        cls.of(**values)
