"""The octopod visuals of a plant run: the markers draw the plant's measured state —
feet where the measured joint angles and module poses put them (core FK and the URDF through
yourdfpy), force arrows equal to the recorded contact forces, feet coloured by measured contact,
the planned feet as a faint ghost — and the animation of the bag says so; the ``source``
parameter and the graph builder's ``visuals_source``."""

from __future__ import annotations

import io
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.runtime.bags.bag_markers import read_marker_frames
from closed_chain_sim.runtime.bags.bag_reader import read_bag
from closed_chain_sim.runtime.graph.registry import robot
from closed_chain_sim.runtime.runner import RunResult, run_graph
from closed_chain_sim.spec.execution import Execution
from octopod_ros import topics
from octopod_ros.core import ModuleState, default_params, fk_foot
from octopod_ros.graph import octopod_graph
from octopod_ros.runspec import OctopodRun
from octopod_ros.visuals.animation import write_animation
from octopod_ros.visuals.markers import octopod_scene
from octopod_ros.visuals.node import GHOST_RGBA, STANCE_RGBA, SWING_RGBA, OctopodVisualsNode
from octopod_ros.visuals.urdf import octopod_urdf, urdf_joint_positions

pytestmark = [pytest.mark.ros, pytest.mark.plant]

yourdfpy = pytest.importorskip('yourdfpy')
DURATION = 0.5
N = 51  # ticks 0..50 at 100 Hz
SCALE = 0.002  # the force_scale default [m/N]
TOL = 1e-9


@pytest.fixture(scope='module')
def run(tmp_path_factory: pytest.TempPathFactory) -> RunResult:
    """A short open-loop plant run (feedforward only: the robot leaves the plan at once)."""
    from helpers.rosutil import next_domain_id

    graph = octopod_graph(OctopodRun.of(duration=DURATION, gamma_f=3.0 * DURATION / 40.0, graph='plant',
                                        controller='open_loop'))
    return run_graph(graph, tmp_path_factory.mktemp('plantviz'),
                     execution=Execution(domain_id=next_domain_id(), timeout=300.0))


@pytest.fixture(scope='module')
def by_topic(run: RunResult) -> dict[str, dict[int, Any]]:
    wanted = [topics.MARKERS, topics.MEASURED_JOINT_STATES, *topics.MEASURED_POSE_TOPICS, topics.CONTACTS,
              topics.JOINT_STATES, *topics.MODULE_POSE.values()]
    out: dict[str, dict[int, Any]] = {t: {} for t in wanted}
    for r in read_bag(run.bag, wanted):
        out[r.topic][r.t_ns] = r.msg
    return out


def _modules(by: dict[str, dict[int, Any]], pose_topics: tuple[str, ...], t_ns: int) -> ModuleState:
    poses = [by[t][t_ns].pose for t in pose_topics]
    x = np.array([[p.position.x, p.position.y, p.position.z] for p in poses])
    q = np.array([[p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w] for p in poses])
    return ModuleState(x_c=x, R=Rotation.from_quat(q).as_matrix())


def _points(marker: Any) -> np.ndarray:
    return np.array([[p.x, p.y, p.z] for p in marker.points])


def test_one_measured_marker_array_per_tick(run: RunResult, by_topic: dict[str, dict[int, Any]]) -> None:
    assert run.ok and run.errors == 0 and run.counts[topics.MARKERS] == N
    assert sorted(by_topic[topics.MARKERS]) == [k * 10_000_000 for k in range(N)]
    first = {m.ns: m for m in by_topic[topics.MARKERS][0].markers}
    assert first['source'].text == "drawn: the plant's measured state (planned feet, CGs: faint green)"
    assert {'forces/contact', 'plan/feet', 'plan/modules'} <= set(first) and 'forces/F07' not in first


def test_measured_markers_put_the_feet_where_the_plant_is(by_topic: dict[str, dict[int, Any]]) -> None:
    """Feet = FK of the measured angles at the measured poses (core FK and the URDF through
    yourdfpy, ≤ 1e-9 m); module boxes at the measured poses; arrows = the recorded contact forces;
    feet dark in contact; the ghost = the planned feet and CGs, apart from the measured ones."""
    model = yourdfpy.URDF.load(io.BytesIO(octopod_urdf().encode()), build_scene_graph=True, load_meshes=False,
                               build_collision_scene_graph=False)
    p = default_params()
    gap = 0.0
    for t_ns in sorted(by_topic[topics.MARKERS])[::10]:
        markers = {m.ns: m for m in by_topic[topics.MARKERS][t_ns].markers}
        ms = _modules(by_topic, topics.MEASURED_POSE_TOPICS, t_ns)
        theta = np.asarray(by_topic[topics.MEASURED_JOINT_STATES][t_ns].position).reshape(8, 9)
        feet = _points(markers['feet'])
        np.testing.assert_allclose(feet, fk_foot(p, ms, theta), rtol=0, atol=TOL)
        model.update_cfg({n: float(v) for n, v in urdf_joint_positions(theta, ms.R).items()})
        T0 = np.eye(4)
        T0[:3, :3], T0[:3, 3] = ms.R[0], ms.x_c[0]
        urdf_feet = np.array([(T0 @ model.get_transform(f'leg{i}_foot', 'module1'))[:3, 3] for i in range(1, 9)])
        np.testing.assert_allclose(feet, urdf_feet, rtol=0, atol=TOL)
        contacts = by_topic[topics.CONTACTS][t_ns]
        np.testing.assert_allclose(feet, np.reshape(contacts.position, (-1, 3)), rtol=0, atol=1e-3)  # MuJoCo's
        F = np.reshape(contacts.force, (-1, 3))
        shafts = _points(markers['forces/contact']).reshape(8, 3, 2, 3)[:, 0]
        np.testing.assert_allclose(shafts[:, 0], feet, rtol=0, atol=TOL)
        np.testing.assert_allclose(shafts[:, 1] - shafts[:, 0], SCALE * F, rtol=0, atol=1e-12)
        colours = np.array([[c.r, c.g, c.b, c.a] for c in markers['feet'].colors])
        want = np.where(np.array(contacts.in_contact)[:, None], STANCE_RGBA, SWING_RGBA)
        np.testing.assert_allclose(colours, want, rtol=0, atol=1e-7)
        boxes = sorted((m for m in by_topic[topics.MARKERS][t_ns].markers if m.ns == 'modules'), key=lambda m: m.id)
        centres = octopod_scene(p, ms, theta).box_centres  # the module boxes on the measured modules
        np.testing.assert_allclose([[b.pose.position.x, b.pose.position.y, b.pose.position.z] for b in boxes],
                                   centres, rtol=0, atol=TOL)
        planned = _modules(by_topic, tuple(topics.MODULE_POSE.values()), t_ns)
        planned_theta = np.asarray(by_topic[topics.JOINT_STATES][t_ns].position).reshape(8, 9)
        ghost = _points(markers['plan/feet'])
        np.testing.assert_allclose(ghost, fk_foot(p, planned, planned_theta), rtol=0, atol=TOL)
        np.testing.assert_allclose(_points(markers['plan/modules']), planned.x_c, rtol=0, atol=TOL)
        assert markers['plan/feet'].color.a == pytest.approx(GHOST_RGBA[3])
        gap = max(gap, float(np.abs(ghost - feet).max()))
    assert gap > 1e-3  # the open loop leaves the plan: the measured feet are not the planned ones
    assert any(sum(by_topic[topics.CONTACTS][t].in_contact) for t in by_topic[topics.CONTACTS])


def test_animation_of_the_plant_run_is_drawn_from_the_measured_markers(run: RunResult, tmp_path: Path) -> None:
    from PIL import Image

    from closed_chain_sim.visuals.animation import _frames
    from octopod_ros.visuals.animation import ANIMATION

    out = write_animation(run.bag, tmp_path / 'plant.gif', fps=10.0, max_frames=4)
    with Image.open(out) as gif:
        assert gif.n_frames == 4  # type: ignore[attr-defined]
    data, caption = _frames(run.bag, topics.MARKERS, 4, ANIMATION.view)
    assert caption.endswith(f"{run.bag.name}\ndrawn: the plant's measured state (planned feet, CGs: faint green)")
    assert 'forces/contact' in data.frames[-1] and 'plan/feet' in data.frames[-1]
    frames = read_marker_frames(run.bag, topics.MARKERS, 4)
    assert frames.t_ns[-1] == (N - 1) * 10_000_000


def test_graph_builder_chooses_the_source() -> None:
    def source(graph: Any) -> Any:
        return next(n.parameters for n in graph.nodes if n.factory.endswith(':OctopodVisualsNode')).get('source')

    def graph(**values: Any) -> Any:
        return octopod_graph(OctopodRun.of(**values))

    assert source(graph(graph='plant')) == 'measured'
    assert source(graph(graph='plant', controller='closed_loop', feedback='swing_pose')) == 'measured'
    assert source(graph()) is None and OctopodVisualsNode.defaults()['source'] == 'plan'
    plan = graph(graph='plant', visuals_source='plan')
    assert source(plan) == 'plan' and plan.run_name == 'line_plane_40s_dynamic_plant_balance_visuals_plan'
    assert graph(graph='plant', visuals_source='measured').run_name == 'line_plane_40s_dynamic_plant_balance'
    assert source(robot('octopod').graph(['--graph', 'plant', '--visuals-source', 'plan'])) == 'plan'
    with pytest.raises(ParameterError, match=r"^--visuals-source measured needs the plant graph \(--graph "
                                             r"dynamics\): nothing is measured$"):
        OctopodRun.of(visuals_source='measured')
    with pytest.raises(ParameterError, match=r"^--visuals-source: parameter visuals_source = 'plant': expected one of "
                                             r"\['', 'plan', 'measured'\]$"):
        OctopodRun.of(graph='plant', controller='closed_loop', visuals_source='plant')


def test_inputs_follow_the_source(ros_context: Any) -> None:
    from rclpy.parameter import Parameter

    def inputs(**values: Any) -> set[str]:
        node = OctopodVisualsNode(context=ros_context, parameter_overrides=[Parameter(k, value=v)
                                                                            for k, v in values.items()],
                                  start_parameter_services=False)
        try:
            return set(node.inputs)
        finally:
            node.destroy_node()

    plan = {*topics.MODULE_POSE.values(), topics.JOINT_STATES, topics.GAIT_PHASE}
    measured = {*topics.MEASURED_POSE_TOPICS, topics.MEASURED_JOINT_STATES, topics.CONTACTS}
    assert inputs() == plan | {topics.DYNAMICS}
    assert inputs(source='measured', ghost=False) == measured  # the contacts colour the feet, forces or not
    assert inputs(source='measured') == measured | {*topics.MODULE_POSE.values(), topics.JOINT_STATES}


@pytest.mark.parametrize(('overrides', 'message'), [
    ({'source': 'plant'}, r"^octopod_visuals: parameter source = 'plant': expected one of \['plan', 'measured'\]"),
    ({'ghost': 'yes'}, r"parameter ghost = 'yes': expected true or false"),
])
def test_bad_source_parameters_are_named(overrides: dict[str, Any], message: str) -> None:
    with pytest.raises(ParameterError, match=message):
        OctopodVisualsNode.check_parameters(overrides)


def test_ros2_run_refuses_a_bad_source_in_one_line(domain_id: int) -> None:
    from helpers.rosutil import subprocess_env

    proc = subprocess.run([sys.executable, '-m', 'octopod_ros.visuals.node', '--ros-args', '-p',
                           'source:=plant'], env=subprocess_env(domain_id), capture_output=True, text=True,
                          timeout=120, check=False)
    assert proc.returncode == 2
    assert proc.stderr.strip().splitlines()[-1] == ("octopod_visuals: error: parameter source = 'plant': expected "
                                                    "one of ['plan', 'measured']")
    assert 'Traceback' not in proc.stderr


def test_plan_source_draws_the_plan_of_the_same_tick(run: RunResult, ros_context: Any) -> None:
    """The plan source on the plant run's own messages: the planned feet (planned stance dark),
    the computed F07, the plan's label — not the measured robot."""
    t_ns = 300_000_000
    wanted = [*topics.MODULE_POSE.values(), topics.JOINT_STATES, topics.GAIT_PHASE, topics.DYNAMICS]
    msgs = {r.topic: r.msg for r in read_bag(run.bag, wanted) if r.t_ns == t_ns}
    node = OctopodVisualsNode(context=ros_context, start_parameter_services=False)
    try:
        drawn = {m.ns: m for m in node.draw(0, msgs)}  # tick 0 of this node: the static markers too
        planned, _ = node.modules(msgs)
    finally:
        node.destroy_node()
    theta = np.asarray(msgs[topics.JOINT_STATES].position).reshape(8, 9)
    np.testing.assert_allclose(drawn['feet'].points, fk_foot(default_params(), planned, theta), rtol=0, atol=TOL)
    stance = np.asarray(msgs[topics.GAIT_PHASE].stance, dtype=bool)
    colours = drawn['feet'].colors
    assert colours is not None
    np.testing.assert_allclose(colours, np.where(stance[:, None], STANCE_RGBA, SWING_RGBA), atol=1e-7)
    assert drawn['source'].text == 'drawn: the plan (poses, IK, computed F07)'
    assert 'forces/F07' in drawn and not {'forces/contact', 'plan/feet'} & set(drawn)


def test_plant_demo_queues_an_animation_per_run(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """run_plant_demo runs the balance controller's runs and the further runs in one pool (one
    spec each, the names what was asked), and hands the push run's bag and every further run's to
    the demo's AnimationWorker, one GIF per run name."""
    from types import SimpleNamespace

    from octopod_ros import plant_demo

    pooled: list[str] = []

    def fake_pool(specs: Any, reports: Any, **_: Any) -> Any:
        runs = []
        for spec, report in zip(specs, reports, strict=True):
            pooled.append(spec.run_name())
            result = SimpleNamespace(bag=spec.bag_path(), summary=spec.run_name, failures={})
            runs.append(plant_demo.PoolRun(spec, result, 1.0, 1.0))  # type: ignore[arg-type]
            report(runs[-1])
        return runs

    queued: list[tuple[Any, ...]] = []
    metrics = {'rms_error': 1.0, 'max_error': 1.0, 'max_stance_slip': 0.0, 'max_heading_error': 0.0}
    monkeypatch.setattr(plant_demo, 'run_pool', fake_pool)
    monkeypatch.setattr(plant_demo, 'report_run', lambda *_: metrics)
    monkeypatch.setattr(plant_demo, 'report_bag', lambda *_: metrics)
    monkeypatch.setattr(plant_demo, 'load_plant_run', lambda bag: bag)
    monkeypatch.setattr(plant_demo, 'write_tracking_comparison', lambda _runs, out: out)
    worker = SimpleNamespace(submit=lambda *args: queued.append(args))
    results = plant_demo.run_plant_demo(tmp_path, 40.0, animations=worker)  # type: ignore[arg-type]
    further = [plant_demo.plant_run(demo, 40.0).run_name() for demo in plant_demo.PLANT_RUNS]
    assert pooled == ['line_plane_40s_dynamic_plant_balance', 'line_plane_40s_friction0.6_dynamic_plant_balance',
                      'curve-8c4084db_surface-28379413_40s_dynamic_plant_balance',
                      'curve-be5af235_surface-26076a68_40s_dynamic_plant_balance',
                      'line_plane_40s_push5_dynamic_plant_balance', 'line_plane_40s_payload5_dynamic_plant_balance',
                      *further]
    assert further == ['line_plane_40s_dynamic_plant_open_loop_first10s']
    assert [r.bag.name for r in results] == pooled
    shown = ['line_plane_40s_push5_dynamic_plant_balance', *further]
    assert queued == [(write_animation, tmp_path / n, tmp_path / 'animations' / f'{n}.gif') for n in shown]
