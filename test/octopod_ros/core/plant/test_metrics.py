"""Figures of merit of a plant run on synthetic runs whose answers are known."""

from __future__ import annotations

import numpy as np
import pytest

from closed_chain_sim.core.errors import ShapeError
from octopod_ros.core import Ry, Rz
from octopod_ros.core.plant import PlantRun, contact_losses, orientation_errors, plant_metrics

N = 101


def synthetic(**changes) -> PlantRun:
    """At rest, perfect tracking, every foot in stance and in contact."""
    t = np.arange(N) * 0.01
    x = np.zeros((N, 2, 3))
    x[:, 0, 0] = 0.01 * t
    R = np.broadcast_to(np.eye(3), (N, 2, 3, 3)).copy()
    run = PlantRun(name='synthetic', t=t, x_plan=x, R_plan=R, x_meas=x.copy(), R_meas=R.copy(),
                   stance=np.ones((N, 8), dtype=bool), in_contact=np.ones((N, 8), dtype=bool),
                   force=np.zeros((N, 8, 3)), slip=np.zeros((N, 8)), F07=np.full((N, 8, 3), 10.0),
                   tau_cmd=np.full((N, 24), 2.0), effort=np.full((N, 24), 2.0))
    return run._replace(**changes)


def test_perfect_tracking_has_zero_errors():
    m = plant_metrics(synthetic())
    for key in ('final_error', 'max_error', 'rms_error', 'max_heading_error', 'max_roll_pitch_error',
                'max_stance_slip', 'lost_contact_count', 'lost_contact_time', 'rms_pd', 'pull_ticks'):
        assert m[key] == 0.0, key
    assert m['rms_ff'] == 2.0 and m['duration'] == pytest.approx(1.0)


def test_position_errors():
    run = synthetic()
    x = run.x_meas.copy()
    x[:, 0, 1] += 0.003  # 3 mm sideways all along
    x[50, 0, 2] -= 0.004  # and once 4 mm low: |e| = 5 mm
    m = plant_metrics(run._replace(x_meas=x))
    assert m['final_error'] == pytest.approx(0.003)
    assert m['max_error'] == pytest.approx(0.005)
    assert m['rms_error'] == pytest.approx(np.sqrt((100 * 0.003**2 + 0.005**2) / N))


def test_heading_and_tilt_errors_in_the_planned_frame():
    run = synthetic()
    R_plan = run.R_plan.copy()
    R_plan[:, 0] = Ry(np.full(N, -0.1))  # planned pitch (a slope): errors are relative to it
    R_meas = R_plan.copy()
    R_meas[:, 0] = R_plan[:, 0] @ Rz(np.linspace(0.0, 0.02, N))  # heading drifts to 0.02 rad
    R_meas[30, 1] = Ry(0.05)  # module 2 pitches 0.05 rad once
    m = plant_metrics(run._replace(R_plan=R_plan, R_meas=R_meas))
    assert m['max_heading_error'] == pytest.approx(0.02, rel=1e-12)
    assert m['max_roll_pitch_error'] == pytest.approx(0.05, rel=1e-12)
    np.testing.assert_allclose(orientation_errors(np.eye(3), Rz(0.3)), [0.0, 0.0, 0.3], atol=1e-15)


def test_contact_losses_count_episodes_per_foot():
    stance = np.ones((10, 2), dtype=bool)
    contact = np.ones((10, 2), dtype=bool)
    contact[2:5, 0] = False  # 3 ticks
    contact[7, 0] = False    # 1 tick
    contact[8:10, 1] = False  # 2 ticks at the end
    stance[3, 1] = False
    assert contact_losses(stance, contact, 0.01) == (3, pytest.approx(0.06), pytest.approx(0.03))
    swing = ~stance  # a swing foot off the ground is not a loss
    assert contact_losses(np.zeros((10, 2), dtype=bool), contact & swing, 0.01) == (0, 0.0, 0.0)


def test_slip_counts_only_for_touching_stance_feet_and_pd_share():
    run = synthetic()
    slip = run.slip.copy()
    slip[10, 3] = 0.002
    slip[20, 4] = 0.009  # a swing foot (below): ignored
    stance = run.stance.copy()
    stance[20, 4] = False
    effort = run.effort.copy()
    effort[:, 0] += 1.0  # the PD adds 1 N m on one drive
    F07 = run.F07.copy()
    F07[40, 2, 2] = -3.0   # the minimum norm asks a stance foot to pull...
    F07[41, 4, 2] = -3.0   # ...and a swing one (not counted: stance[41, 4] below)
    stance[41, 4] = False
    m = plant_metrics(run._replace(slip=slip, stance=stance, effort=effort, F07=F07))
    assert m['max_stance_slip'] == 0.002
    assert m['rms_pd'] == pytest.approx(np.sqrt(1 / 24))
    assert m['pd_ff_ratio'] == pytest.approx(np.sqrt(1 / 24) / 2.0)
    assert m['pull_ticks'] == 1
    pd_only = plant_metrics(run._replace(effort=effort), feedforward=False)
    assert pd_only['rms_pd'] == pytest.approx(np.sqrt((23 * 4 + 9) / 24))


def test_bad_run_shapes():
    with pytest.raises(ShapeError, match='synthetic: a plant run needs >= 2 ticks and equal lengths'):
        plant_metrics(synthetic(slip=np.zeros((5, 8))))
