"""The library closed loop (plan → balance controller → MuJoCo plant): determinism, tracking, the
baseline through the same loop, a failing tick reported and the run cut there."""

from __future__ import annotations

import functools
from typing import Any

import numpy as np
import pytest

from closed_chain_sim.core.errors import ParameterError
from octopod_ros.core import WalkConfig, build_model, default_params, plan_walk
from octopod_ros.core.control import BalanceController, ControlError
from octopod_ros.core.control.loop import balance_metrics, run_closed_loop
from octopod_ros.core.planning.styles import gait_style
from octopod_ros.core.planning.timing import BodyTiming
from octopod_ros.core.plant import DriveGains, PlantSettings, Push

pytestmark = pytest.mark.plant
GAINS = DriveGains(kp=30.0, kd=1.0)


@functools.cache
def short() -> Any:
    """The balanced style on 0.15 m of the thesis line in 2 s (0.5 s ramps)."""
    gait = gait_style('balanced').gait
    plan = plan_walk(WalkConfig(gait=gait, timing=BodyTiming(law='cruise', ramp=0.5), duration=2.0, gamma_f=0.15))
    return build_model(default_params()), plan


def test_two_runs_are_identical_and_track_the_plan() -> None:
    model, plan = short()
    a, b = (run_closed_loop(model, plan, gains=GAINS, ticks=120) for _ in range(2))
    for name, x in a.run._asdict().items():
        if name != 'name':
            np.testing.assert_array_equal(x, getattr(b.run, name), err_msg=name)
    np.testing.assert_array_equal(a.status, b.status)
    met = balance_metrics(a)
    assert met['max_error'] < 1e-3
    assert met['max_tilt'] < np.radians(0.5)
    assert met['relaxed_ticks'] == met['infeasible_ticks'] == 0.0
    assert a.failure == ''
    assert a.run.t.shape == (120,)


def test_push_is_recovered_from() -> None:
    model, plan = short()
    push = Push(module=1, force=(0.0, 50.0, 0.0), start=0.3, duration=0.1)
    res = run_closed_loop(model, plan, gains=GAINS, ticks=150, settings=PlantSettings(pushes=(push,)))
    met = balance_metrics(res, push_start=0.3)
    err = np.linalg.norm(res.run.x_meas[:, 0] - res.run.x_plan[:, 0], axis=-1)
    assert err[30:60].max() > 2 * err[:30].max()  # the push is felt ...
    assert met['recovery_time'] <= 3.0  # ... and the error back under 5 mm (it never leaves it here)
    assert met['final_error'] < 1e-3


def test_baseline_runs_through_the_same_loop() -> None:
    model, plan = short()
    res = run_closed_loop(model, plan, controller='baseline', gains=DriveGains(kp=200.0, kd=5.0), ticks=60)
    assert res.run.t.shape == (60,)
    assert np.all(res.status == 0)
    assert balance_metrics(res)['max_error'] < 5e-3


def test_a_failing_tick_stops_the_run_and_is_named() -> None:
    model, plan = short()
    ctl = BalanceController(model)
    original = ctl.step

    def failing(ref: Any, measured: Any) -> Any:
        if ref.t_ns >= 50_000_000:
            msg = 'balance controller at t = 0.050 s: the measured state cannot be solved: test'
            raise ControlError(msg)
        return original(ref, measured)

    ctl.step = failing  # type: ignore[method-assign]
    res = run_closed_loop(model, plan, balance=ctl, gains=GAINS, ticks=20)
    assert res.failure.startswith('tick 5 (t = 0.050 s): balance controller at t = 0.050 s')
    assert res.run.t.shape == (5,)
    assert balance_metrics(res)['failed'] == 1.0


@pytest.mark.parametrize(('kwargs', 'match'), [
    ({'controller': 'mpc'}, r"controller = 'mpc'"),
    ({'ticks': 1}, r'ticks = 1'),
])
def test_bad_arguments_are_named(kwargs: Any, match: str) -> None:
    model, plan = short()
    with pytest.raises(ParameterError, match=match):
        run_closed_loop(model, plan, **kwargs)
