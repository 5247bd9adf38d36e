"""How a plant run ends (octopod_ros.core.plant.outcome): each criterion on a synthetic run whose
answer is known by construction, the tick-by-tick form equal to the batch form, and a push that
topples the MuJoCo robot in the library closed loop reported as "fell at t = …"."""

from __future__ import annotations

import functools
from typing import Any

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from closed_chain_sim.core.errors import ParameterError
from octopod_ros.core import WalkConfig, build_model, default_params, plan_walk
from octopod_ros.core.control.loop import run_closed_loop
from octopod_ros.core.planning.styles import gait_style
from octopod_ros.core.planning.timing import BodyTiming
from octopod_ros.core.plant import DriveGains, PlantSettings, Push
from octopod_ros.core.plant.outcome import FallLimits, OutcomeWatch, first_outcome

N, DT = 100, 0.01


def _walk() -> dict[str, Any]:
    """A planned walk along x at 0.2 m height, frames level; measured = planned, 8 feet down."""
    t = np.arange(N) * DT
    x = np.zeros((N, 2, 3))
    x[:, 0, 0] = 0.1 * t
    x[:, 1, 0] = 0.1 * t - 0.4
    x[..., 2] = 0.2
    R = np.broadcast_to(np.eye(3), (N, 2, 3, 3)).copy()
    return {'t': t, 'x_plan': x, 'R_plan': R, 'x_meas': x.copy(), 'R_meas': R.copy(),
            'in_contact': np.ones((N, 8), bool), 'v': np.zeros((N, 2, 3))}


def _both(run: dict[str, Any], limits: FallLimits | None = None) -> Any:
    """The batch outcome, checked equal to the tick-by-tick one."""
    batch = first_outcome(**run, limits=limits)
    watch = OutcomeWatch(limits)
    streamed = None
    for k in range(N):
        streamed = watch.update(float(run['t'][k]), *(run[n][k] for n in (
            'x_plan', 'R_plan', 'x_meas', 'R_meas', 'in_contact', 'v')))
        if streamed is not None:
            break
    if batch.kind == 'completed':
        assert streamed is None
    else:
        assert streamed == batch
    return batch


def test_a_run_that_follows_its_plan_completes() -> None:
    out = _both(_walk())
    assert (out.kind, out.tick) == ('completed', N - 1)


def test_a_module_pitched_past_the_limit_fell_then() -> None:
    run = _walk()
    run['R_meas'][30:, 1] = Rotation.from_euler('y', 40.0, degrees=True).as_matrix()
    out = _both(run)
    assert (out.kind, out.tick, out.module) == ('fell', 30, 2)
    assert out.message.startswith('fell at t = 0.300 s: module 2 tilted 40.0 deg (tilt 40.0 deg, CG 0.000 m ')
    assert out.values()['outcome'] == 'fell' and out.values()['tilt_deg'] == '40.0'
    # 30 deg is under the default limit (0.6 rad = 34.4 deg), over a limit of 0.5 rad (28.6 deg)
    run['R_meas'][30:, 1] = Rotation.from_euler('x', -30.0, degrees=True).as_matrix()
    assert _both(run).kind == 'completed'
    assert _both(run, FallLimits(max_tilt=0.5)).tick == 30


def test_a_sunk_body_fell() -> None:
    run = _walk()
    run['x_meas'][55:, 0, 2] = 0.2 - 0.15
    out = _both(run)
    assert (out.kind, out.tick, out.module) == ('fell', 55, 1)
    assert 'module 1 sank 0.150 m below its planned height' in out.message


def test_too_few_feet_for_the_fall_time_fell() -> None:
    run = _walk()
    run['in_contact'][10:, 3:] = False  # 3 feet down from t = 0.10 s: enough (min 3)
    assert _both(run).kind == 'completed'
    run['in_contact'][10:, 2] = False   # 2 feet from t = 0.10 s: 0.2 s after the last good tick (0.09 s)
    out = _both(run)
    assert (out.kind, out.tick) == ('fell', 29)
    assert 'stood on 2 feet for 0.20 s (< 3)' in out.message
    run['in_contact'][20, :] = True     # back on its feet once: the count starts again at 0.20 s
    assert _both(run).tick == 40


def test_a_non_finite_or_racing_state_diverged_naming_the_option() -> None:
    run = _walk()
    run['x_meas'][5, 1, 0] = np.nan
    out = _both(run)
    assert (out.kind, out.tick) == ('diverged', 5)
    assert out.message == ('diverged at t = 0.050 s: the plant state is not finite: raise --internal-rate-hz '
                           '(a smaller MuJoCo step)')
    run = _walk()
    run['v'][7, 0, 1] = 30.0
    assert 'moves at 30.0 m/s (> 20)' in _both(run).message


def test_a_robot_far_from_its_path_left_the_workspace() -> None:
    run = _walk()
    run['x_meas'][60:, :, 1] += 1.2
    out = _both(run)
    assert (out.kind, out.tick) == ('left_workspace', 60)
    assert out.message == ('left the workspace at t = 0.600 s: module 1 is 1.20 m from its planned position '
                           '(> 1 m)')


@pytest.mark.parametrize(('kwargs', 'match'), [({'max_tilt': 0.0}, 'max_tilt = 0.0'),
                                                ({'min_feet': 9}, r'min_feet = 9: must be within 0\.\.8')])
def test_bad_limits_are_refused_by_name(kwargs: dict[str, Any], match: str) -> None:
    with pytest.raises(ParameterError, match=match):
        FallLimits(**kwargs)


@functools.cache
def _short() -> Any:
    gait = gait_style('balanced').gait
    plan = plan_walk(WalkConfig(gait=gait, timing=BodyTiming(law='cruise', ramp=0.5), duration=2.0, gamma_f=0.15))
    return build_model(default_params()), plan


def _loop(pushes: tuple[Push, ...]) -> Any:
    model, plan = _short()
    res = run_closed_loop(model, plan, controller='baseline', gains=DriveGains(kp=200.0, kd=5.0), ticks=120,
                          settings=PlantSettings(pushes=pushes))
    r = res.run
    return first_outcome(r.t, r.x_plan, r.R_plan, r.x_meas, r.R_meas, r.in_contact, np.gradient(r.x_meas, r.t, axis=0))


@pytest.mark.plant
def test_a_push_that_topples_the_robot_reports_fell_at_t() -> None:
    assert _loop(()).kind == 'completed'
    out = _loop((Push(module=1, force=(0.0, 500.0, 500.0), start=0.3, duration=0.2),))
    assert out.kind == 'fell' and out.message.startswith('fell at t = ')
    assert 0.3 < out.t <= 0.6 and out.module in (1, 2)
