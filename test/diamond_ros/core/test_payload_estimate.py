"""The unknown payload: its online estimate from the measured motion, and the placement it gives."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from closed_chain_sim.core.errors import ParameterError
from diamond_ros.core import APPENDIX_B, step_fast
from diamond_ros.core.control import DisturbanceObserver, PayloadEstimator
from diamond_ros.core.dynamics import inverse_dynamics
from diamond_ros.core.pick_place import PickPlaceConfig, plan_cycles, run_cycles

P = APPENDIX_B
DT = 0.01


def _ticks(m_p: float, n: int = 6) -> tuple[np.ndarray, np.ndarray]:
    """States (n + 1, 4) of the plant holding m_p under a constant torque (n ticks), and that torque."""
    loaded = dataclasses.replace(P, payload_mass=P.payload_mass + m_p)
    state = np.array([0.02, -0.25, 0.0, 0.0])
    tau = inverse_dynamics(P, state[:2], np.zeros(2), np.array([0.5, 1.0]))  # accelerates the empty robot
    states = [state]
    for _ in range(n):
        states.append(step_fast(loaded, states[-1], tau, DT))
    return np.array(states), tau


@pytest.mark.parametrize('m_p', [0.05, 0.1, 0.3])
def test_the_estimate_recovers_the_mass_the_plant_holds(m_p: float) -> None:
    """Least squares over a few ticks of the plant with m_p (integrated, not the model's inverse)."""
    states, tau = _ticks(m_p)
    est = PayloadEstimator(DT, P)
    sums = np.sum([est.equation(tau, states[k], states[k + 1]) for k in range(len(states) - 1)], axis=0)
    assert est.estimate(*sums) == pytest.approx(m_p, rel=0.01)


def test_no_payload_no_estimate_and_no_disturbance() -> None:
    states, tau = _ticks(0.0)
    est = PayloadEstimator(DT, P)
    sums = np.sum([est.equation(tau, states[k], states[k + 1]) for k in range(len(states) - 1)], axis=0)
    assert abs(est.estimate(*sums)) < 1e-4
    d = DisturbanceObserver(DT, 0.0, P).disturbance(tau, states[:-1], states[1:])
    assert np.max(np.abs(d)) < 1e-4 * np.max(np.abs(tau))  # O(dt²) of the finite difference


def test_the_regressor_is_the_torque_of_one_kilogram_at_the_tool() -> None:
    """At rest the regressor is the weight of 1 kg mapped to the actuators (statics: the torque
    difference of the model with 1 kg more)."""
    q = np.array([0.05, -0.3])
    y = PayloadEstimator(DT, P).regressor(q, np.zeros(2), np.zeros(2))
    heavier = dataclasses.replace(P, payload_mass=P.payload_mass + 2.0)
    np.testing.assert_allclose(2.0 * y, inverse_dynamics(heavier, q, np.zeros(2), np.zeros(2))
                               - inverse_dynamics(P, q, np.zeros(2), np.zeros(2)), rtol=1e-10, atol=1e-12)


def test_bad_ticks_are_refused_by_name() -> None:
    with pytest.raises(ParameterError, match='dt: expected a finite tick > 0 s'):
        PayloadEstimator(0.0, P)
    with pytest.raises(ParameterError, match='estimator: unknown'):
        PickPlaceConfig(estimator='kalman')


@pytest.mark.slow
def test_an_unknown_payload_is_placed_within_half_a_millimetre() -> None:
    """The issue's goal: 0.1 kg unknown to the controller, placement <= 0.5 mm; without the
    estimate the same cycle places it millimetres off (the PD's steady error)."""
    config = PickPlaceConfig(cycles=1, payload=0.1, payload_known=False)
    estimated = run_cycles(P, plan_cycles(P, config))
    assert max(estimated.placement_errors) <= 0.5e-3
    assert estimated.saturated_ticks == 0
    bare = run_cycles(P, plan_cycles(P, dataclasses.replace(config, estimator='none')))
    assert max(bare.placement_errors) > 2e-3
