"""Touchdown pairing and the terrain figures on hand-made runs whose answers are known by construction."""

from __future__ import annotations

import math

import numpy as np
import pytest

from closed_chain_sim.core.errors import ShapeError
from octopod_ros.core.plant import PlantRun
from octopod_ros.core.plant.touchdown import terrain_figures, touchdowns

N = 40


def gait() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Leg 1 swings on ticks 10–19 (planned touchdown at 20) and 30–39; legs 2–8 always in stance.
    Measured: leg 1 down again at tick 17 (early by 3), tip 4 mm above z = 0 there; feet at z = 0."""
    stance = np.ones((N, 8), dtype=bool)
    stance[10:20, 0] = stance[30:, 0] = False
    contact = stance.copy()
    contact[10:17, 0] = False
    contact[17:20, 0] = True
    feet = np.zeros((N, 8, 3))
    feet[10:17, 0, 2] = 0.02
    feet[17, 0, 2] = 0.004
    return stance, contact, feet


def test_early_late_and_missed_touchdowns_are_paired_with_their_heights() -> None:
    stance, contact, feet = gait()
    td = touchdowns(stance, contact, feet, lambda p: p[..., 2])
    np.testing.assert_array_equal(td.leg, [0])
    np.testing.assert_array_equal(td.planned, [20])
    np.testing.assert_array_equal(td.detected, [17])
    assert td.offset[0] == -3
    assert td.height_at_detected[0] == pytest.approx(0.004)
    late = contact.copy()
    late[17:23, 0] = False  # down at 23: late by 3
    td = touchdowns(stance, late, feet, lambda p: p[..., 2])
    assert td.offset[0] == 3
    missed = contact.copy()
    missed[10:30, 0] = False  # never down in the window (swing middle 15 .. next swing middle 25)
    td = touchdowns(stance, missed, feet, lambda p: p[..., 2])
    assert td.missed.all()
    s = td.summary(0.01)
    assert (s['touchdowns'], s['missed'], s['early'], s['late']) == (1.0, 1.0, 0.0, 0.0)


def test_terrain_figures_of_a_run() -> None:
    stance, contact, feet = gait()
    eye = np.broadcast_to(np.eye(3), (N, 2, 3, 3)).copy()
    tilted = eye.copy()
    a = math.radians(12.0)  # module 2 rolled 12 deg at tick 30: a fall
    tilted[30, 1] = np.array([[1.0, 0.0, 0.0], [0.0, math.cos(a), -math.sin(a)], [0.0, math.sin(a), math.cos(a)]])
    zeros = np.zeros((N, 2, 3))
    t = np.arange(N, dtype=np.float64) * 0.01
    run = PlantRun(name='r', t=t, x_plan=zeros, R_plan=eye, x_meas=zeros, R_meas=tilted,
                   stance=stance, in_contact=contact, force=np.zeros((N, 8, 3)), slip=np.zeros((N, 8)),
                   F07=np.zeros((N, 8, 3)), tau_cmd=np.zeros((N, 24)), effort=np.zeros((N, 24)))
    fig = terrain_figures(run, feet, lambda p: p[..., 2] - 0.001, lambda p: p[..., 2])
    assert fig['touchdown_error'] == pytest.approx(0.003)  # 4 mm above the ground, 3 mm above "F" at z = 1 mm
    assert (fig['touchdowns'], fig['early'], fig['missed']) == (1.0, 1.0, 0.0)
    assert fig['max_local_tilt'] == pytest.approx(a)
    assert fig['min_feet'] == 7.0  # leg 1 in the air
    assert fig['no_fall'] == 0.0
    upright = run._replace(R_meas=eye)
    assert terrain_figures(upright, feet, lambda p: p[..., 2])['no_fall'] == 1.0


def test_inconsistent_shapes_are_refused() -> None:
    stance, contact, feet = gait()
    with pytest.raises(ShapeError, match='touchdowns'):
        touchdowns(stance, contact[:, :7], feet, lambda p: p[..., 2])
