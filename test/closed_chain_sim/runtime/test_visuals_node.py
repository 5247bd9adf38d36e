"""The visuals nodes in real graphs: one MarkerArray per tick and the robot description in every
bag, markers equal to the recorded state, the recorded joint states through the URDF (yourdfpy)
equal to the recorded poses, an animation with the expected frame count from the bag."""

from __future__ import annotations

import io
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from PIL import Image

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.runtime.bags.bag_markers import read_marker_frames
from closed_chain_sim.runtime.bags.bag_reader import read_bag
from closed_chain_sim.runtime.runner import RunResult, run_spec
from diamond_ros.core import JOINT_NAMES, semi_ellipse, trajectory_set
from diamond_ros.runspec import DiamondRun
from diamond_ros.visuals.animation import write_animation as diamond_animation
from diamond_ros.visuals.node import DiamondVisualsNode
from diamond_ros.visuals.urdf import diamond_urdf
from octopod_ros.core import default_params
from octopod_ros.runspec import OctopodRun
from octopod_ros.visuals.animation import write_animation as octopod_animation
from octopod_ros.visuals.animation import write_frame as octopod_frame
from octopod_ros.visuals.node import OctopodVisualsNode
from octopod_ros.visuals.urdf import octopod_urdf, urdf_joint_positions

pytestmark = [pytest.mark.slow, pytest.mark.ros]

yourdfpy = pytest.importorskip('yourdfpy')
TOL = 1e-9


def _ticks(bag: Path, topic: str) -> list[int]:
    return [r.t_ns for r in read_bag(bag, [topic])]


def _check_bag(run: RunResult, markers: str, n: int, urdf: str) -> None:
    assert run.counts[markers] == n and run.counts['/robot_description'] == 1
    records = list(read_bag(run.bag, [markers]))
    assert [r.t_ns for r in records] == [k * 10_000_000 for k in range(n)]   # one per tick, at the tick
    for r in records:
        assert all(m.header.frame_id == 'world' for m in r.msg.markers)
        assert {m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for m in r.msg.markers} == {r.t_ns}
    (desc,) = list(read_bag(run.bag, ['/robot_description']))
    assert desc.msg.data == urdf and desc.t_ns == 0  # recorded before the first tick, in every run


@pytest.fixture(scope='module')
def diamond_run(tmp_path_factory: pytest.TempPathFactory) -> RunResult:
    from helpers.rosutil import next_domain_id

    return run_spec(DiamondRun.of(direction='left_to_right', duration=0.5, controller='pd', timeout=180.0,
                                  output_dir=str(tmp_path_factory.mktemp('diamond')), domain_id=next_domain_id()))


@pytest.fixture(scope='module')
def octopod_run(tmp_path_factory: pytest.TempPathFactory) -> RunResult:
    from helpers.rosutil import next_domain_id

    return run_spec(OctopodRun.of(duration=1.0, gamma_f=0.075, output_dir=str(tmp_path_factory.mktemp('octopod')),
                                  domain_id=next_domain_id(), timeout=300.0))


def test_diamond_bag_has_markers_and_description(diamond_run: RunResult) -> None:
    _check_bag(diamond_run, '/diamond/markers', 51, diamond_urdf())
    assert diamond_run.errors == 0


def test_markers_of_a_graph_in_processes(tmp_path: Path, domain_id: int) -> None:
    """Each node in its own process: still one MarkerArray per tick (not a lockstep gate)."""
    run = run_spec(DiamondRun.of(duration=0.5, graph='kinematics', output_dir=str(tmp_path), domain_id=domain_id,
                                 processes=True, timeout=180.0))
    _check_bag(run, '/diamond/markers', 51, diamond_urdf())


def test_diamond_markers_and_urdf_follow_the_plant(diamond_run: RunResult) -> None:
    """The plant's recorded joint states through the URDF give the plant's recorded tool pose and
    the tool marker; the planned path marker is the semi-ellipse."""
    model = yourdfpy.URDF.load(io.BytesIO(diamond_urdf().encode()), build_scene_graph=True, load_meshes=False,
                               build_collision_scene_graph=False)
    joints = {r.t_ns: r.msg for r in read_bag(diamond_run.bag, ['/diamond/measured_joint_states'])}
    poses = {r.t_ns: r.msg.pose.position for r in read_bag(diamond_run.bag, ['/diamond/measured_pose'])}
    markers = {r.t_ns: {m.ns: m for m in r.msg.markers} for r in read_bag(diamond_run.bag, ['/diamond/markers'])}
    assert len(markers) == 51 and set(markers) <= set(joints) & set(poses)  # the plant's ticks are drawn
    for t_ns in markers:
        js = joints[t_ns]
        assert list(js.name) == list(JOINT_NAMES)
        model.update_cfg(dict(zip(js.name, js.position, strict=True)))
        tool = model.get_transform('tool', 'world')[:3, 3]
        want = np.array([poses[t_ns].x, poses[t_ns].y, poses[t_ns].z])
        np.testing.assert_allclose(tool, want, rtol=0, atol=TOL)
        p = markers[t_ns]['tool'].points[0]
        np.testing.assert_allclose([p.x, p.y, p.z], want, rtol=0, atol=TOL)
    path = markers[0]['planned_path'].points
    traj = semi_ellipse(trajectory_set('T2'), 'left_to_right')
    assert np.isclose(path[0].x, traj.sample(0.0).q[0]) and np.isclose(path[-1].z, traj.sample(3.0).q[1])
    assert 'tool_trace' not in markers[0] and len(markers[500_000_000]['tool_trace'].points) == 51  # every tick


def test_octopod_bag_has_markers_and_description(octopod_run: RunResult) -> None:
    _check_bag(octopod_run, '/octopod/markers', 101, octopod_urdf(default_params()))
    assert octopod_run.errors == 0


def test_octopod_recorded_joint_states_through_the_urdf(octopod_run: RunResult) -> None:
    """Recorded joints + module 1 pose through yourdfpy = recorded foot targets and module 2 pose,
    and the markers' feet and F07 arrows = the recorded targets and forces."""
    from scipy.spatial.transform import Rotation

    model = yourdfpy.URDF.load(io.BytesIO(octopod_urdf().encode()), build_scene_graph=True, load_meshes=False,
                               build_collision_scene_graph=False)
    bag = octopod_run.bag
    topics = ['/octopod/joint_states', '/octopod/module1/pose', '/octopod/module2/pose', '/octopod/dynamics',
              '/octopod/markers', '/octopod/foot_targets']
    by: dict[str, dict[int, Any]] = {t: {} for t in topics}
    for r in read_bag(bag, topics):
        by[r.topic][r.t_ns] = r.msg

    def pose(msg: Any) -> tuple[np.ndarray, np.ndarray]:
        o, p = msg.pose.orientation, msg.pose.position
        return np.array([p.x, p.y, p.z]), Rotation.from_quat([o.x, o.y, o.z, o.w]).as_matrix()

    for t_ns in list(by['/octopod/joint_states'])[::10]:
        (x1, R1), (x2, R2) = pose(by['/octopod/module1/pose'][t_ns]), pose(by['/octopod/module2/pose'][t_ns])
        theta = np.asarray(by['/octopod/joint_states'][t_ns].position).reshape(8, 9)
        model.update_cfg({n: float(v) for n, v in urdf_joint_positions(theta, np.stack([R1, R2])).items()})
        T0 = np.eye(4)
        T0[:3, :3], T0[:3, 3] = R1, x1
        T2 = T0 @ model.get_transform('module2', 'module1')
        np.testing.assert_allclose(T2[:3, 3], x2, rtol=0, atol=TOL)
        np.testing.assert_allclose(T2[:3, :3], R2, rtol=0, atol=TOL)
        targets = np.reshape(by['/octopod/foot_targets'][t_ns].position, (8, 3))  # x, y, z per leg
        feet = np.array([(T0 @ model.get_transform(f'leg{i}_foot', 'module1'))[:3, 3] for i in range(1, 9)])
        np.testing.assert_allclose(feet, targets, rtol=0, atol=TOL)
        markers = {m.ns: m for m in by['/octopod/markers'][t_ns].markers}
        np.testing.assert_allclose([[p.x, p.y, p.z] for p in markers['feet'].points], targets, rtol=0, atol=TOL)
        F07 = np.reshape(by['/octopod/dynamics'][t_ns].reaction_force, (9, 3))[:8]
        shafts = np.array([[p.x, p.y, p.z] for p in markers['forces/F07'].points]).reshape(8, 3, 2, 3)[:, 0]
        np.testing.assert_allclose(shafts[:, 1] - shafts[:, 0], 0.002 * F07, rtol=0, atol=1e-12)
    assert {'surface', 'planned_path'} <= {m.ns for m in by['/octopod/markers'][0].markers}
    assert 'joints' not in {m.ns for m in by['/octopod/markers'][0].markers}  # only with joints:=true


def test_octopod_joint_spheres_on_request(octopod_run: RunResult, ros_context: Any) -> None:
    """With ``joints`` the node also draws the 6 joint points of every leg (core FK) as spheres."""
    from rclpy.parameter import Parameter

    from octopod_ros import topics as octopod_topics
    from octopod_ros.core import JOINT_POINTS, ModuleState, joint_points
    from octopod_ros.visuals.markers import JOINTS

    topics = [*octopod_topics.MODULE_POSE.values(), octopod_topics.JOINT_STATES, octopod_topics.GAIT_PHASE,
              octopod_topics.DYNAMICS]
    msgs = {r.topic: r.msg for r in read_bag(octopod_run.bag, topics) if r.t_ns == 500_000_000}
    node = OctopodVisualsNode(context=ros_context, parameter_overrides=[Parameter('joints', value=True)],
                              start_parameter_services=False)
    try:
        drawn = {m.ns: m for m in node.draw(500_000_000, msgs)}
        ms, _ = node.modules(msgs)
    finally:
        node.destroy_node()
    theta = np.asarray(msgs['/octopod/joint_states'].position).reshape(8, 9)
    want = joint_points(default_params(), ModuleState(ms.x_c, ms.R), theta)[:, list(JOINTS)].reshape(-1, 3)
    assert len(JOINT_POINTS) == 7 and drawn['joints'].points.shape == (48, 3)
    np.testing.assert_allclose(drawn['joints'].points, want, rtol=0, atol=1e-12)


def test_animations_have_the_expected_frames(diamond_run: RunResult, octopod_run: RunResult,
                                             tmp_path: Path) -> None:
    for animate, run, n in ((diamond_animation, diamond_run, 9), (octopod_animation, octopod_run, 6)):
        out = animate(run.bag, tmp_path / f'{run.bag.name}.gif', fps=10.0, max_frames=n)
        with Image.open(out) as gif:
            assert gif.n_frames == n and gif.info['duration'] == 100  # type: ignore[attr-defined]
            assert gif.size[0] >= 400
        frames = read_marker_frames(run.bag, '/diamond/markers' if animate is diamond_animation
                                    else '/octopod/markers', n)
        assert frames.t_ns[0] == 0 and frames.t_ns[-1] == frames.duration_ns  # first and last tick
    png = octopod_frame(octopod_run.bag, tmp_path / 'frame.png', at=0.5)
    with Image.open(png) as image:
        assert image.format == 'PNG' and png.stat().st_size < 200_000


def test_animation_of_a_bag_without_markers_is_refused(tmp_path: Path) -> None:
    from closed_chain_sim.runtime.bags.bag_writer import BagWriter
    from diamond_ros.visuals.animation import ANIMATION

    writer = BagWriter(tmp_path / 'bag')
    writer.add_topic('/clock', 'rosgraph_msgs/msg/Clock')
    writer.close()
    with pytest.raises(ValueError, match=r"bag: no /diamond/markers messages \(topics: \['/clock'\]\)"):
        diamond_animation(tmp_path / 'bag', tmp_path / 'a.gif')
    assert ANIMATION.main('x', [str(tmp_path / 'bag')]) == 2


@pytest.mark.parametrize(('cls', 'overrides', 'message'), [
    (DiamondVisualsNode, {'source': 'plant'},
     r"diamond_visuals: parameter source = 'plant': expected one of \['measured', 'reference'\]"),
    (DiamondVisualsNode, {'torque_scale': 0.0}, r'parameter torque_scale = 0.0 m/\(N m\): must be > 0'),
    (DiamondVisualsNode, {'trace_points': 1}, r'parameter trace_points = 1: must be >= 2'),
    (DiamondVisualsNode, {'trace_points': 2.5}, r'parameter trace_points = 2.5: expected an integer'),
    (OctopodVisualsNode, {'force_scale': -1.0}, r'octopod_visuals: parameter force_scale = -1.0 m/N: must be > 0'),
    (OctopodVisualsNode, {'static_period': 0.0}, r'parameter static_period = 0.0 s: must be > 0'),
    (OctopodVisualsNode, {'forces': 'yes'}, r"parameter forces = 'yes': expected true or false"),
])
def test_bad_parameters_are_named(cls: Any, overrides: dict[str, Any], message: str) -> None:
    with pytest.raises(ParameterError, match=message):
        cls.check_parameters(overrides)


def test_parameter_descriptors_carry_the_bounds() -> None:
    """The specs give the ROS descriptors (``ros2 param describe``): ranges, choices, read-only."""
    from closed_chain_sim.runtime.nodes.ros_params import descriptor

    specs = {s.name: s for s in DiamondVisualsNode.all_params()}
    desc = descriptor(specs['torque_scale'])
    assert desc.read_only and desc.floating_point_range[0].from_value == 0.0
    assert descriptor(specs['trace_points']).integer_range[0].from_value == 2
    assert descriptor(specs['source']).additional_constraints == "one of ['measured', 'reference']"


def test_animation_worker_runs_below_the_graph() -> None:
    """The demo's renders run niced in a spawned worker, results in submission order."""
    import os

    from closed_chain_sim.visuals.animation import NICE, AnimationWorker

    worker = AnimationWorker()
    worker.submit(os.nice, 0)
    worker.submit(os.getpid)
    niceness, pid = worker.wait()
    assert niceness == os.nice(0) + NICE and pid != os.getpid()
