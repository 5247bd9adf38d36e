"""Whole-run plan: shapes, ticks, thesis example, reachability by the kinematics core (Silva Rico (2009) ch. IV;
docs/decisions/octopod-planning-*.md, docs/decisions/octopod-kinematics-reference-pose.md)."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from closed_chain_sim.core.errors import ParameterError
from octopod_ros.core.kinematics.frames import ModuleState
from octopod_ros.core.kinematics.ik import leg_ik
from octopod_ros.core.params import default_params
from octopod_ros.core.planning.curve import circle, helix, on_height_field
from octopod_ros.core.planning.gait import GaitParams
from octopod_ros.core.planning.plan import WalkConfig, plan_walk
from octopod_ros.core.planning.surface import cylinder, sinusoidal_terrain


@pytest.fixture(scope='module')
def thesis_plan():
    return plan_walk()


def test_plan_arrays_have_time_leading_shapes_and_integer_ticks(thesis_plan):
    p = thesis_plan
    N = 4001
    assert p.n == N
    assert p.t_ns.dtype == np.int64
    np.testing.assert_array_equal(p.t_ns, np.arange(N, dtype=np.int64) * 10_000_000)
    assert p.t_ns[-1] == 40_000_000_000
    np.testing.assert_array_equal(p.t, p.t_ns * 1e-9)
    shapes = {'x': (N, 2, 3), 'v': (N, 2, 3), 'a': (N, 2, 3), 'R': (N, 2, 3, 3), 'euler': (N, 2, 3),
              'euler_d': (N, 2, 3), 'euler_dd': (N, 2, 3), 'omega': (N, 2, 3), 'alpha': (N, 2, 3),
              'feet_p': (N, 8, 3), 'feet_v': (N, 8, 3), 'feet_a': (N, 8, 3), 'stance': (N, 8),
              'progress': (N, 8), 's': (N,), 'phase': (N,), 'gamma': (N, 2), 'p_s': (N, 3)}
    for name, shape in shapes.items():
        arr = getattr(p, name)
        assert arr.shape == shape, name
        assert not arr.flags.writeable, name
    assert p.stance.dtype == bool
    sample = p.at(500)
    assert sample.t_ns == 5_000_000_000
    np.testing.assert_array_equal(sample.feet_p, p.feet_p[500])
    np.testing.assert_array_equal(sample.R, p.R[500])
    with pytest.raises(ParameterError, match=r'plan tick 4001 out of range 0..4000'):
        p.at(4001)


def test_thesis_example_numbers_through_the_plan(thesis_plan):
    p = thesis_plan
    # s(5 s), docs/decisions/octopod-kinematics-reference-pose.md [D]
    assert p.s[500] == pytest.approx(0.0481567, abs=5e-8)
    assert p.s[2000] == pytest.approx(1.5, abs=1e-12)
    assert p.s[-1] == pytest.approx(3.0, abs=1e-12)
    assert int(np.argmax(p.s_d)) == 2000
    assert p.s_d[2000] == pytest.approx(0.140625, abs=1e-12)
    np.testing.assert_allclose(p.R, np.broadcast_to(np.eye(3), p.R.shape), atol=1e-15)
    np.testing.assert_allclose(np.linalg.norm(p.x[:, 0] - p.x[:, 1], axis=-1), 0.44, atol=1e-12)
    # first step: the body is slow at the start, so the first four movements take longer than 5 s
    first_step_end = np.flatnonzero(p.step == 1)[0] * 0.01
    assert 5.0 < first_step_end < 10.0


def _reach(plan):
    P = default_params()
    return leg_ik(P, ModuleState(plan.x, plan.R), plan.feet_p, trajectory=True)


def _sin():
    s = sinusoidal_terrain(0.02, 1.5)
    return WalkConfig(surface=s, curve=on_height_field(s, 'gamma', '0.1*gamma'))


CONFIGS = {
    'thesis line': WalkConfig,
    'circle on a plane': lambda: WalkConfig(curve=circle(1.5), gamma_f=2.0),
    'line over sinusoidal terrain': _sin,
    'helix on a cylinder': lambda: WalkConfig(surface=cylinder(2.0), curve=helix(2.0, 6.0), gamma_f=1.5),
    'tilted swing plane': lambda: WalkConfig(gait=GaitParams(beta=0.4, h_sw=0.05)),
}


@pytest.mark.parametrize('name', list(CONFIGS))
def test_every_planned_foot_is_reachable_by_the_kinematics_core(name):
    plan = plan_walk(CONFIGS[name]())
    ik = _reach(plan)  # raises UnreachableError / BranchJumpError otherwise
    assert ik.theta.shape == (plan.n, 8, 9)
    assert np.all(np.isfinite(ik.theta))
    assert np.min(ik.margin) > 0.0
    assert np.all(plan.stance.sum(axis=1) == 6)


def test_flat_plane_invariant_theta15_zero_and_r1_pose_at_start(thesis_plan):
    ik = _reach(thesis_plan)
    theta15 = ik.theta[..., 4]  # IK_ORDER: θ2, θ19, θ21, θ16, θ15, ...
    stance = thesis_plan.stance
    assert np.max(np.abs(np.sin(theta15[stance]))) < 1e-9  # θ15 ≡ 0, thesis Figs. 2.21, 2.31 (mod π)
    # t = 0 is the reference pose R1 (docs/decisions/octopod-kinematics-reference-pose.md,
    # octopod-planning-nominal-footholds.md): module poses and feet
    feet0 = np.array([[0.06, 0.37, 0], [0.06, -0.37, 0], [-0.12, 0.28, 0], [-0.12, -0.28, 0],
                      [-0.26, 0.28, 0], [-0.26, -0.28, 0], [-0.44, 0.37, 0], [-0.44, -0.37, 0]])
    np.testing.assert_allclose(thesis_plan.feet_p[0], feet0, atol=1e-12)
    np.testing.assert_allclose(ik.theta[0, 0, :2], [1.498780, -0.219922], atol=1e-6)  # R1 leg 1 θ2, θ19
    np.testing.assert_allclose(ik.theta[0, 2, :2], [1.468693, 0.340040], atol=1e-6)  # R1 leg 3


@pytest.mark.parametrize(('kwargs', 'message'), [
    ({'surface': 'z - __import__("os")'}, 'call of __import__'),
    ({'curve': ('gamma', '0')}, 'three expression strings'),
    ({'rate_hz': 0.0}, 'rate_hz: expected a finite number > 0'),
    ({'rate_hz': 7.0}, 'not a whole number of ticks'),
    ({'duration': -1.0}, 'duration: expected'),
    ({'gait': {'stride': 0.1}}, 'gait: expected GaitParams'),
    ({'surface': 'z', 'curve': ('gamma', '0', '0.3')}, 'not on the surface'),
])
def test_bad_config_is_rejected(kwargs, message):
    with pytest.raises(ParameterError, match=message):
        plan_walk(WalkConfig(**kwargs))


def test_config_accepts_expression_strings():
    plan = plan_walk(WalkConfig(surface='z - 0.02*sin(2*pi*x/1.5)', curve=('gamma', '0', '0.02*sin(2*pi*gamma/1.5)'),
                                duration=20.0, rate_hz=50.0))
    assert plan.n == 1001
    assert plan.t_ns[1] == 20_000_000


def test_core_modules_do_not_import_rclpy_or_rosbags():
    code = ('import sys; import octopod_ros.core.planning.plan, octopod_ros.core.planning.gait, '
            'octopod_ros.core.planning.path; '
            'bad = [m for m in sys.modules if m.startswith(("rclpy", "rosbags"))]; print(bad); '
            'sys.exit(1 if bad else 0)')
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True, check=False)
    assert out.returncode == 0, out.stdout + out.stderr
