"""Octopod figures from bags: load_walk reads back what was written (by name), first_step, summary, PNGs."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from closed_chain_sim.runtime.bags.bag_writer import BagWriter
from closed_chain_sim.runtime.runner import run_spec
from closed_chain_sim.runtime.wire.messages import header, joint_state
from closed_chain_sim_msgs.msg import DynamicsResult, GaitPhase, JointKinematics
from octopod_ros.core.params import ACTUATED_JOINT_NAMES, JOINT_NAMES
from octopod_ros.runspec import OctopodRun
from octopod_ros.visuals.figures import WalkData, first_step, load_walk, mode_of, summary, write_figures

pytestmark = [pytest.mark.slow]

PNG_SIGNATURE = b'\x89PNG\r\n\x1a\n'
DT_NS = 10_000_000                       # 100 Hz
STEP = np.array([0] * 6 + [1] * 4 + [2] * 3, dtype=np.int64)   # 13 ticks, step 0 = samples 0..5
N = STEP.size
LEGS = [f'leg{i}' for i in range(1, 9)]
REACTIONS = [*(f'{leg}_F07' for leg in LEGS), 'F12']
ALL_FIGURES = ['angles.png', 'rates.png', 'accelerations.png', 'torques.png', 'foot_forces.png']


def _synthetic() -> dict[str, np.ndarray]:
    """Distinct made-up values: every (tick, leg, joint) entry differs, so a mix-up shows."""
    rng = np.random.default_rng(7)
    stance = np.ones((N, 8), dtype=bool)
    for k in range(N):                       # one leg per module in the air, a new pair every 3 ticks
        pair = (k // 3) % 4
        stance[k, [[2, 0, 3, 1][pair], [4, 6, 5, 7][pair]]] = False
    tau = rng.uniform(-5.0, 5.0, (N, 8, 3))
    tau[4, 6, 2] = -41.5                     # the known peak |τ θ19|: leg 7, t = 0.04 s
    F07 = rng.uniform((-20.0, -20.0, 0.0), (20.0, 20.0, 60.0), (N, 8, 3))   # ‖F07‖ < 67 N
    F07[9, 1] = (3.0, -4.0, 120.0)           # the known peak foot force: leg 2, t = 0.09 s
    return {
        't_ns': np.arange(N, dtype=np.int64) * DT_NS + 1_000_000_000,   # starts at t = 1 s
        'theta': rng.uniform(-np.pi, np.pi, (N, 8, 9)),
        'theta_dot': rng.uniform(-2.0, 2.0, (N, 8, 9)),
        'theta_ddot': rng.uniform(-9.0, 9.0, (N, 8, 9)),
        'tau': tau, 'F07': F07, 'F12': rng.uniform(-50.0, 50.0, (N, 3)), 'stance': stance, 'step': STEP,
    }


def _write_bag(path: Path, data: dict[str, np.ndarray], *, dynamics: bool = True, accelerations: bool = True,
               drop_torque: int | None = None, gait: bool = True) -> Path:
    """Write the synthetic walk as the graph records it, every message's names in a new random order."""
    rng = np.random.default_rng(11)
    w = BagWriter(path)
    if gait:
        w.add_topic('/octopod/gait_phase', 'closed_chain_sim_msgs/msg/GaitPhase')
    w.add_topic('/octopod/joint_states', 'sensor_msgs/msg/JointState')
    if accelerations:
        w.add_topic('/octopod/joint_kinematics', 'closed_chain_sim_msgs/msg/JointKinematics')
    if dynamics:
        w.add_topic('/octopod/torque_command', 'sensor_msgs/msg/JointState')
        w.add_topic('/octopod/dynamics', 'closed_chain_sim_msgs/msg/DynamicsResult')
    for i, t_ns in enumerate(int(t) for t in data['t_ns']):
        legs = rng.permutation(8)
        if gait:
            w.write('/octopod/gait_phase', GaitPhase(
                header=header(t_ns), step_index=int(data['step'][i]), leg_name=[LEGS[j] for j in legs],
                stance=[bool(data['stance'][i, j]) for j in legs],
                swing_progress=[0.0 if data['stance'][i, j] else 0.5 for j in legs]), t_ns)
        q = rng.permutation(72)
        names = [JOINT_NAMES[j] for j in q]
        flat = {f: data[f][i].reshape(72)[q] for f in ('theta', 'theta_dot', 'theta_ddot')}
        w.write('/octopod/joint_states', joint_state(t_ns, names, flat['theta'], flat['theta_dot']), t_ns)
        if accelerations:
            w.write('/octopod/joint_kinematics', JointKinematics(
                header=header(t_ns), name=names, position=flat['theta'].tolist(),
                velocity=flat['theta_dot'].tolist(), acceleration=flat['theta_ddot'].tolist()), t_ns)
        if dynamics:
            a = rng.permutation(24)
            if i != drop_torque:
                w.write('/octopod/torque_command', joint_state(
                    t_ns, [ACTUATED_JOINT_NAMES[j] for j in a], effort=data['tau'][i].reshape(24)[a]), t_ns)
            r = rng.permutation(9)
            forces = np.vstack((data['F07'][i], data['F12'][i]))
            w.write('/octopod/dynamics', DynamicsResult(
                header=header(t_ns), joint_name=list(ACTUATED_JOINT_NAMES), effort=data['tau'][i].ravel().tolist(),
                reaction_name=[REACTIONS[j] for j in r], reaction_force=forces[r].ravel().tolist(),
                reaction_moment=[0.0] * 27, residual=0.0), t_ns)
    w.close()
    return path


def _assert_png(path: Path) -> None:
    assert path.is_file(), path
    assert path.stat().st_size > len(PNG_SIGNATURE), path
    assert path.read_bytes()[:8] == PNG_SIGNATURE, path


@pytest.fixture(scope='module')
def synthetic(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict[str, np.ndarray], WalkData]:
    data = _synthetic()
    return data, load_walk(_write_bag(tmp_path_factory.mktemp('walk') / 'line_plane_0.13s_dynamic', data))


def test_load_walk_returns_the_written_numbers_by_name(synthetic: tuple[dict[str, np.ndarray], WalkData]) -> None:
    data, walk = synthetic
    assert walk.name == 'line_plane_0.13s_dynamic'
    np.testing.assert_array_equal(walk.t, data['t_ns'] * 1e-9)
    for field in ('theta', 'theta_dot', 'theta_ddot', 'tau', 'F07', 'F12', 'stance', 'step'):
        np.testing.assert_array_equal(getattr(walk, field), data[field], err_msg=field)  # exact, float64
    assert walk.theta.shape == walk.theta_dot.shape == walk.theta_ddot.shape == (N, 8, 9)
    assert walk.tau.shape == walk.F07.shape == (N, 8, 3) and walk.F12.shape == (N, 3)
    assert walk.stance.dtype == np.bool_ and walk.step.dtype == np.int64
    assert (walk.stance.sum(axis=1) == 6).all()                     # six of eight feet down
    # the IK order inside a leg: leg 3's θ6 (index 6) is the value written under 'leg3_theta6'
    assert walk.theta[2, 2, 6] == data['theta'].reshape(N, 72)[2, JOINT_NAMES.index('leg3_theta6')]
    assert walk.tau[2, 2, 1] == data['tau'].reshape(N, 24)[2, ACTUATED_JOINT_NAMES.index('leg3_theta6')]


def test_first_step_is_exactly_the_step0_samples(synthetic: tuple[dict[str, np.ndarray], WalkData]) -> None:
    _, walk = synthetic
    s = first_step(walk)
    assert s == slice(0, 6)
    assert (walk.step[s] == 0).all() and (walk.step[s.stop:] > 0).all()
    np.testing.assert_array_equal(walk.t[s], 1.0 + 0.01 * np.arange(6))
    with pytest.raises(ValueError, match='no samples of step 0'):
        first_step(walk._replace(step=walk.step + 1))
    with pytest.raises(ValueError, match='not contiguous'):
        first_step(walk._replace(step=np.array([0, 0, 1, 0, *STEP[4:]])))


def test_summary_peaks_are_the_array_maxima(synthetic: tuple[dict[str, np.ndarray], WalkData]) -> None:
    _, walk = synthetic
    peaks = summary(walk)
    for j, name in enumerate(('theta2', 'theta6', 'theta19')):
        mag = np.abs(walk.tau[:, :, j])
        i, leg = np.unravel_index(np.argmax(mag), mag.shape)
        assert peaks[f'tau_{name}_peak'] == mag.max() > 0.0
        assert peaks[f'tau_{name}_peak_leg'] == leg + 1
        assert peaks[f'tau_{name}_peak_t'] == walk.t[i]
    assert peaks['tau_theta19_peak'] == 41.5
    assert peaks['tau_theta19_peak_leg'] == 7 and peaks['tau_theta19_peak_t'] == pytest.approx(1.04)
    force = np.linalg.norm(walk.F07, axis=-1)
    assert peaks['F07_peak'] == force.max() == pytest.approx(np.sqrt(9.0 + 16.0 + 120.0**2))
    assert peaks['F07_peak_leg'] == 2 and peaks['F07_peak_t'] == pytest.approx(1.09)
    assert peaks['F07z_peak'] == walk.F07[:, :, 2].max() == 120.0
    assert peaks['steps'] == 3
    assert peaks['duration'] == pytest.approx(0.12)
    assert peaks['step0_duration'] == pytest.approx(0.05)


def test_write_figures_writes_valid_pngs(synthetic: tuple[dict[str, np.ndarray], WalkData], tmp_path: Path) -> None:
    _, walk = synthetic
    assert mode_of(walk) == 'dynamic' and mode_of(walk._replace(name='x_static')) == 'static'
    assert mode_of(walk._replace(name='mine')) is None
    paths = write_figures(walk, tmp_path / 'figs', label='synthetic')
    assert [p.name for p in paths] == ALL_FIGURES
    assert all(p.parent == tmp_path / 'figs' for p in paths)
    for path in paths:
        _assert_png(path)
    for name in ('static', 'mine'):                                 # titles of the other modes
        for path in write_figures(walk._replace(name=name), tmp_path / name):
            _assert_png(path)


def test_kinematics_only_and_joint_states_only_bags(tmp_path: Path) -> None:
    data = _synthetic()
    kin = load_walk(_write_bag(tmp_path / 'kin', data, dynamics=False))
    assert kin.tau.shape == kin.F07.shape == (0, 8, 3) and kin.F12.shape == (0, 3)
    np.testing.assert_array_equal(kin.theta_ddot, data['theta_ddot'])
    peaks = summary(kin)
    assert peaks['tau_theta2_peak'] is None and peaks['F07_peak'] is None and peaks['F07_peak_leg'] is None
    assert [p.name for p in write_figures(kin, tmp_path / 'kin_figs')] == ALL_FIGURES[:3]
    js = load_walk(_write_bag(tmp_path / 'js', data, dynamics=False, accelerations=False))
    np.testing.assert_array_equal(js.theta, data['theta'])
    np.testing.assert_array_equal(js.theta_dot, data['theta_dot'])
    assert js.theta_ddot.shape == (0, 8, 9)
    assert [p.name for p in write_figures(js, tmp_path / 'js_figs')] == ALL_FIGURES[:2]


def test_missing_tick_is_nan_and_skipped_by_summary(tmp_path: Path) -> None:
    data = _synthetic()
    walk = load_walk(_write_bag(tmp_path / 'gap', data, drop_torque=4))   # the tick of the τ θ19 peak
    assert np.isnan(walk.tau[4]).all()
    np.testing.assert_array_equal(np.delete(walk.tau, 4, axis=0), np.delete(data['tau'], 4, axis=0))
    peaks = summary(walk)
    assert peaks['tau_theta19_peak'] == np.nanmax(np.abs(walk.tau[:, :, 2])) < 41.5


def test_bag_without_gait_phase_is_refused(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match=r'no /octopod/gait_phase messages'):
        load_walk(_write_bag(tmp_path / 'nogait', _synthetic(), gait=False))


def test_figures_of_a_recorded_graph_run(tmp_path: Path, domain_id: int) -> None:
    """A 1 s walk at thesis speed (3 m / 40 s): the real topics load, τ and F07 are finite, PNGs."""
    result = run_spec(OctopodRun.of(duration=1.0, gamma_f=0.075, output_dir=str(tmp_path), domain_id=domain_id,
                                    timeout=300.0))
    walk = load_walk(result.bag)
    assert walk.t.shape == (101,) and walk.theta.shape == (101, 8, 9) and walk.tau.shape == (101, 8, 3)
    for field in ('theta', 'theta_dot', 'theta_ddot', 'tau', 'F07', 'F12'):
        assert np.isfinite(getattr(walk, field)).all(), field
    np.testing.assert_allclose(np.degrees(walk.theta[:, :, 4]), 0.0, atol=1e-6)   # θ15 ≡ 0 (thesis Figs. 2.21, 2.31)
    assert (walk.stance.sum(axis=1) >= 6).all()
    np.testing.assert_allclose(walk.F07[~walk.stance], 0.0, atol=1e-9)           # lifted feet: no force
    assert first_step(walk).start == 0
    peaks = summary(walk)
    for j, name in enumerate(('theta2', 'theta6', 'theta19')):
        assert peaks[f'tau_{name}_peak'] == np.abs(walk.tau[:, :, j]).max() > 0.0
    paths = write_figures(walk, tmp_path / 'figs')
    assert [p.name for p in paths] == ALL_FIGURES
    for path in paths:
        _assert_png(path)
