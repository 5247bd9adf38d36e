"""Thesis figures from bags: load_run reads back what was written, summary's peaks, valid PNGs."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from closed_chain_sim.runtime.bags.bag_writer import BagWriter
from closed_chain_sim.runtime.runner import run_spec
from closed_chain_sim.runtime.wire.messages import header, joint_state, pose_stamped, vector3, vector3_stamped
from closed_chain_sim_msgs.msg import JointKinematics, ReferencePoint
from diamond_ros.runspec import DiamondRun
from diamond_ros.visuals.figures import RunData, case_of, load_run, summary, write_figures

PNG_SIGNATURE = b'\x89PNG\r\n\x1a\n'
T = 0.5                      # traversal time of the synthetic run [s]
DT_NS = 50_000_000           # 20 Hz: 11 samples
N = 11


def _synthetic(direction: str) -> dict[str, np.ndarray]:
    """A short quintic semi-ellipse (T2 geometry) with made-up joint and torque histories."""
    t_ns = np.arange(N, dtype=np.int64) * DT_NS
    tn = t_ns * 1e-9 / T
    s = 10 * tn**3 - 15 * tn**4 + 6 * tn**5
    sd = (30 * tn**2 - 60 * tn**3 + 30 * tn**4) / T
    sdd = (60 * tn - 180 * tn**2 + 120 * tn**3) / T**2
    sign = 1.0 if direction == 'right_to_left' else -1.0
    phi = np.pi * s if sign > 0 else np.pi * (1.0 - s)
    phid, phidd = sign * np.pi * sd, sign * np.pi * sdd
    a, b, yc = 0.10, 0.05, -0.30
    q = np.stack([a * np.cos(phi), yc + b * np.sin(phi)], axis=1)
    qd = np.stack([-a * np.sin(phi) * phid, b * np.cos(phi) * phid], axis=1)
    qdd = np.stack([-a * (np.cos(phi) * phid**2 + np.sin(phi) * phidd),
                    b * (-np.sin(phi) * phid**2 + np.cos(phi) * phidd)], axis=1)
    k = np.arange(N, dtype=np.float64)[:, None]
    theta = np.radians([-124.0, -40.0, -7.0, -100.0]) + 0.01 * k * np.array([1.0, -2.0, 3.0, -4.0])
    omega = 0.1 * np.sin(k + np.arange(4))
    alpha = 0.2 * np.cos(k + np.arange(4))
    tau = np.stack([-0.26 - 0.05 * np.sin(tn * np.pi), 0.23 + 0.08 * tn], axis=1)
    tau[3, 0] = -0.41                                         # the known peak |τ2| at t = 0.15 s
    err = 1e-4 * np.stack([np.sin(3 * k[:, 0]), np.cos(2 * k[:, 0])], axis=1)
    return {'t_ns': t_ns, 's': s, 'sd': sd, 'sdd': sdd, 'q': q, 'qd': qd, 'qdd': qdd, 'theta': theta,
            'omega': omega, 'alpha': alpha, 'tau': tau, 'q_meas': q + err, 'err': err}


def _world(v: np.ndarray) -> tuple[float, float, float]:
    return float(v[0]), 0.0, float(v[1])


def _write_bag(path: Path, data: dict[str, np.ndarray], *, dynamics: bool = True,
               drop_torque: int | None = None) -> Path:
    """Write the synthetic run as the graph records it (world frame: thesis (x, y) -> (x, 0, y))."""
    joints = ['theta2', 'theta3', 'theta4', 'theta5']
    w = BagWriter(path)
    w.add_topic('/diamond/reference_point', 'closed_chain_sim_msgs/msg/ReferencePoint')
    w.add_topic('/diamond/joint_states', 'sensor_msgs/msg/JointState')
    w.add_topic('/diamond/joint_kinematics', 'closed_chain_sim_msgs/msg/JointKinematics')
    if dynamics:
        w.add_topic('/diamond/torque_command', 'sensor_msgs/msg/JointState')
        w.add_topic('/diamond/measured_pose', 'geometry_msgs/msg/PoseStamped')
        w.add_topic('/diamond/tracking_error', 'geometry_msgs/msg/Vector3Stamped')
    for i, t_ns in enumerate(int(t) for t in data['t_ns']):
        ref = ReferencePoint(header=header(t_ns), trajectory='synthetic', s=float(data['s'][i]),
                             s_dot=float(data['sd'][i]), s_ddot=float(data['sdd'][i]))
        ref.pose = pose_stamped(t_ns, _world(data['q'][i])).pose
        ref.velocity.linear = vector3(_world(data['qd'][i]))
        ref.acceleration.linear = vector3(_world(data['qdd'][i]))
        w.write('/diamond/reference_point', ref, t_ns)
        w.write('/diamond/joint_states', joint_state(t_ns, joints, data['theta'][i], data['omega'][i]), t_ns)
        # Joint order scrambled on purpose: load_run must map by name.
        order = [2, 0, 3, 1]
        w.write('/diamond/joint_kinematics', JointKinematics(
            header=header(t_ns, ''), name=[joints[j] for j in order],
            position=data['theta'][i][order].tolist(), velocity=data['omega'][i][order].tolist(),
            acceleration=data['alpha'][i][order].tolist()), t_ns)
        if dynamics:
            if i != drop_torque:
                w.write('/diamond/torque_command', joint_state(t_ns, ['theta2', 'theta4'], effort=data['tau'][i]),
                        t_ns)
            w.write('/diamond/measured_pose', pose_stamped(t_ns, _world(data['q_meas'][i])), t_ns)
            w.write('/diamond/tracking_error', vector3_stamped(t_ns, _world(data['err'][i])), t_ns)
    w.close()
    return path


def _assert_png(path: Path) -> None:
    assert path.is_file(), path
    assert path.stat().st_size > len(PNG_SIGNATURE), path
    assert path.read_bytes()[:8] == PNG_SIGNATURE, path


@pytest.fixture
def synthetic_run(tmp_path: Path) -> tuple[dict[str, np.ndarray], RunData]:
    data = _synthetic('right_to_left')
    return data, load_run(_write_bag(tmp_path / 'S_right_to_left_open_loop', data))


def test_load_run_returns_the_written_numbers(synthetic_run: tuple[dict[str, np.ndarray], RunData]) -> None:
    data, run = synthetic_run
    np.testing.assert_array_equal(run.t, data['t_ns'] * 1e-9)
    for field, key in [('q_ref', 'q'), ('qd_ref', 'qd'), ('qdd_ref', 'qdd'), ('s', 's'), ('sd', 'sd'),
                       ('sdd', 'sdd'), ('theta', 'theta'), ('omega', 'omega'), ('alpha', 'alpha'),
                       ('tau', 'tau'), ('q_meas', 'q_meas'), ('err', 'err')]:
        np.testing.assert_array_equal(getattr(run, field), data[key], err_msg=field)  # float64 both ways
    assert run.theta.shape == (N, 4) and run.tau.shape == (N, 2) and run.q_meas.shape == (N, 2)
    assert run.s[0] == 0.0 and run.s[-1] == pytest.approx(1.0)          # rest to rest
    np.testing.assert_allclose(run.q_ref[0], (0.10, -0.30), atol=1e-15)  # starts at the right end


def test_summary_peaks_are_the_array_maxima(synthetic_run: tuple[dict[str, np.ndarray], RunData]) -> None:
    _, run = synthetic_run
    peaks = summary(run)
    assert peaks['tau2_peak'] == np.abs(run.tau[:, 0]).max() == pytest.approx(0.41)
    assert peaks['tau2_peak_t'] == pytest.approx(0.15)
    assert peaks['tau4_peak'] == np.abs(run.tau[:, 1]).max() == pytest.approx(0.31)
    assert peaks['tau4_peak_t'] == pytest.approx(T)
    err = np.linalg.norm(run.err, axis=1)
    assert peaks['err_max'] == err.max()
    assert peaks['err_max_t'] == run.t[int(np.argmax(err))]
    assert peaks['duration'] == pytest.approx(T)
    assert all(peaks[k] > 0.0 for k in ('tau2_peak', 'tau4_peak', 'err_max'))


def test_write_figures_writes_valid_pngs_for_both_cases(tmp_path: Path) -> None:
    runs = {name: load_run(_write_bag(tmp_path / name, _synthetic(direction)))
            for name, direction in [('S_right_to_left_open_loop', 'right_to_left'),
                                    ('S_left_to_right_open_loop', 'left_to_right')]}
    assert [case_of(n, r) for n, r in runs.items()] == [1, 2]
    paths = write_figures(runs, tmp_path / 'figs')
    assert [p.name for p in paths] == ['profile.png', 'theta3.png', 'torques.png',
                                       'tracking_S_right_to_left_open_loop.png',
                                       'tracking_S_left_to_right_open_loop.png']
    for path in paths:
        _assert_png(path)


def test_one_direction_and_kinematics_only_bags(tmp_path: Path) -> None:
    data = _synthetic('left_to_right')
    kin = load_run(_write_bag(tmp_path / 'K', data, dynamics=False))
    assert kin.tau.shape == kin.q_meas.shape == kin.err.shape == (0, 2)
    assert case_of('K', kin) == 2                                    # from the path: x increases
    peaks = summary(kin)
    assert peaks['tau2_peak'] is None and peaks['err_max'] is None
    assert [p.name for p in write_figures({'K': kin}, tmp_path / 'kin')] == ['profile.png', 'theta3.png']
    one = {'case2': load_run(_write_bag(tmp_path / 'D', data))}     # only case 2, no direction in name
    paths = write_figures(one, tmp_path / 'one')
    assert [p.name for p in paths] == ['profile.png', 'theta3.png', 'torques.png', 'tracking_case2.png']
    for path in paths:
        _assert_png(path)
    assert write_figures({}, tmp_path / 'none') == []


def test_missing_tick_is_nan_and_skipped_by_summary(tmp_path: Path) -> None:
    data = _synthetic('right_to_left')
    run = load_run(_write_bag(tmp_path / 'gap', data, drop_torque=3))
    assert np.isnan(run.tau[3]).all()
    np.testing.assert_array_equal(np.delete(run.tau, 3, axis=0), np.delete(data['tau'], 3, axis=0))
    assert summary(run)['tau2_peak'] == np.nanmax(np.abs(run.tau[:, 0]))


def test_bag_without_reference_is_refused(tmp_path: Path) -> None:
    w = BagWriter(tmp_path / 'empty')
    w.add_topic('/diamond/joint_states', 'sensor_msgs/msg/JointState')
    w.write('/diamond/joint_states', joint_state(0, ['theta2'], [0.0]), 0)
    w.close()
    with pytest.raises(ValueError, match=r'no /diamond/reference_point messages'):
        load_run(tmp_path / 'empty')


def test_figures_of_a_recorded_graph_run(tmp_path: Path, domain_id: int) -> None:
    result = run_spec(DiamondRun.of(duration=0.5, output_dir=str(tmp_path), domain_id=domain_id, timeout=180.0))
    run = load_run(result.bag)
    assert run.t.shape == (51,) and run.q_meas.shape == run.err.shape == run.tau.shape == (51, 2)
    assert np.isfinite(run.tau).all() and np.isfinite(run.alpha).all()
    np.testing.assert_allclose(run.q_ref[0], (0.10, -0.30), atol=1e-12)   # T2: right end (thesis x, y)
    np.testing.assert_allclose(run.q_ref[-1], (-0.10, -0.30), atol=1e-12)
    peaks = summary(run)
    assert peaks['tau2_peak'] == np.abs(run.tau[:, 0]).max() > 0.0
    assert peaks['tau4_peak'] == np.abs(run.tau[:, 1]).max() > 0.0
    assert peaks['err_max'] == np.linalg.norm(run.err, axis=1).max()
    assert peaks['err_max'] < 1e-3                                        # open loop, 0.5 s: sub-mm
    paths = write_figures({result.bag.name: run}, tmp_path / 'figs')
    assert [p.name for p in paths][-1] == f'tracking_{result.bag.name}.png'
    for path in paths:
        _assert_png(path)
