"""The touchdown rules (docs/decisions/terrain-touchdown-rules.md): the pure rules on hand-made
ticks, and through the plant a foot landing on a step of known height above or below the plan's
ground — detected early on a raised step, late in a pit, with its tip at the step's height."""

from __future__ import annotations

import dataclasses
import functools
from typing import Any

import numpy as np
import pytest

from closed_chain_sim.core.errors import ParameterError
from octopod_ros.core import WalkConfig, build_model, default_params, plan_walk
from octopod_ros.core.control import TouchdownRules, contact_set, swing_phase
from octopod_ros.core.control.loop import debounced, run_closed_loop
from octopod_ros.core.control.reference import swing_phase_at
from octopod_ros.core.planning.styles import gait_style
from octopod_ros.core.planning.timing import BodyTiming
from octopod_ros.core.plant import DriveGains, GroundHeightField, Roughness, plan_ground
from octopod_ros.core.plant.touchdown import touchdowns

Z = np.array([0.0, 0.0, 1.0])
RULES = TouchdownRules()


def one_tick(planned: list[int], phase: list[float], down: list[int], depth: float = 0.0) -> Any:
    """The rules on one tick: footholds on z = 0, every measured foot ``depth`` above them... below."""
    p_plan = np.zeros((8, 3))
    p_plan[:, 0] = np.arange(8)
    feet = p_plan - depth * Z
    return contact_set(np.array(planned, bool), np.array(phase), np.array(down, bool), feet,
                       (p_plan, np.ones((8, 3)), np.ones((8, 3))), np.tile(Z, (8, 1)), RULES)


def test_stance_is_the_feet_down_and_early_feet_end_their_swing() -> None:
    # leg 1 swings (phase 0.8, down: early), leg 2 swings (phase 0.2, down: lifting, stays swing),
    # leg 5 planned in stance but not down (late), the others planned and down
    cs = one_tick([0, 0, 1, 1, 0, 1, 1, 1], [0.8, 0.2, 0, 0, 0.5, 0, 0, 0], [1, 1, 1, 1, 0, 1, 1, 1])
    np.testing.assert_array_equal(cs.stance, [1, 0, 1, 1, 0, 1, 1, 1])
    np.testing.assert_array_equal(cs.early, [1, 0, 0, 0, 0, 0, 0, 0])
    np.testing.assert_array_equal(cs.late, [0, 0, 0, 0, 0, 0, 0, 0])
    cs = one_tick([1, 1, 1, 1, 0, 1, 1, 1], [0, 0, 0, 0, 0.3, 0, 0, 0], [1, 1, 1, 0, 0, 1, 1, 1], depth=0.004)
    np.testing.assert_array_equal(cs.late, [0, 0, 0, 1, 0, 0, 0, 0])
    np.testing.assert_array_equal(cs.stance, [1, 1, 1, 0, 0, 1, 1, 1])


def test_a_late_foot_descends_along_the_normal_to_the_bound() -> None:
    planned, phase, down = [1, 1, 1, 1, 1, 1, 1, 0], [0, 0, 0, 0, 0, 0, 0, 0.1], [0, 1, 1, 1, 1, 1, 1, 0]
    cs = one_tick(planned, phase, down, depth=0.012)
    np.testing.assert_allclose(cs.feet_p[0], [0.0, 0.0, -0.012])  # from where it is ...
    np.testing.assert_allclose(cs.feet_v[0], [0.0, 0.0, -RULES.descent_speed])  # ... down at the descent speed
    assert not cs.bottomed[0]
    cs = one_tick(planned, phase, down, depth=0.05)
    np.testing.assert_allclose(cs.feet_p[0], [0.0, 0.0, -RULES.descent_bound])  # never below the bound
    np.testing.assert_allclose(cs.feet_v[0], 0.0)
    assert cs.bottomed[0]
    np.testing.assert_allclose(cs.feet_p[1:, 2], 0.0)  # the others keep the plan's targets
    np.testing.assert_allclose(cs.feet_v[1:], 1.0)


def test_a_module_short_of_support_gets_its_late_feet_back() -> None:
    # module 2: leg 7 swings, legs 5 and 6 late -> one foot down: legs 5, 6 back in the set, pressed down
    cs = one_tick([1, 1, 1, 1, 1, 1, 0, 1], [0, 0, 0, 0, 0, 0, 0.3, 0], [1, 1, 1, 1, 0, 0, 0, 1], depth=0.002)
    np.testing.assert_array_equal(cs.support, [0, 0, 0, 0, 1, 1, 0, 0])
    np.testing.assert_array_equal(cs.stance, [1, 1, 1, 1, 1, 1, 0, 1])
    assert not cs.late.any()
    np.testing.assert_allclose(cs.feet_p[4:6, 2], -(0.002 + RULES.press))


def test_a_landing_swing_reaches_below_the_plan() -> None:
    cs = one_tick([0, 1, 1, 1, 1, 1, 1, 1], [0.75, 0, 0, 0, 0, 0, 0, 0], [0, 1, 1, 1, 1, 1, 1, 1])
    s = (0.75 - RULES.landing_phase) / (1.0 - RULES.landing_phase)
    np.testing.assert_allclose(cs.feet_p[0], [0.0, 0.0, -RULES.reach * s**2])


def test_without_sensing_the_plan_decides() -> None:
    rules = TouchdownRules(sensed=False)
    p = np.zeros((8, 3))
    planned = np.array([0, 1, 1, 1, 1, 1, 1, 1], bool)
    cs = contact_set(planned, np.full(8, 0.9), np.zeros(8, bool), p, (p, p, p), np.tile(Z, (8, 1)), rules)
    np.testing.assert_array_equal(cs.stance, planned)
    assert not (cs.early.any() or cs.late.any() or cs.support.any())


def test_batch_form_equals_the_ticks() -> None:
    rng = np.random.default_rng(3)
    planned, down = rng.random((6, 8)) < 0.7, rng.random((6, 8)) < 0.7
    phase = np.where(planned, 0.0, rng.random((6, 8)))
    feet, p = rng.normal(size=(6, 8, 3)) * 0.01, rng.normal(size=(6, 8, 3))
    normals = np.tile(Z, (6, 8, 1))
    batch = contact_set(planned, phase, down, feet, (p, p, p), normals, RULES)
    for k in range(6):
        tick = contact_set(planned[k], phase[k], down[k], feet[k], (p[k], p[k], p[k]), normals[k], RULES)
        for a, b in zip(batch, tick, strict=True):
            np.testing.assert_array_equal(a[k], b)


@pytest.mark.parametrize(('field', 'value'), [('descent_speed', 0.0), ('descent_bound', -1.0),
                                              ('landing_phase', 1.5), ('min_support', 5), ('reach', float('nan'))])
def test_bad_rules_are_named(field: str, value: Any) -> None:
    with pytest.raises(ParameterError, match=field):
        TouchdownRules(**{field: value})


# ---------------------------------------------------------------- through the plant: a step of known height
LEG, STEP_HALF, SPACING = 0, 0.02, 0.005  # leg 1's second foothold on a 4 cm square plateau (5 mm grid)


@functools.cache
def short() -> Any:
    """The balanced style on 0.15 m of the thesis line in 2 s (0.5 s ramps): leg 1 swings on ticks 44–62."""
    gait = gait_style('balanced').gait
    plan = plan_walk(WalkConfig(gait=gait, timing=BodyTiming(law='cruise', ramp=0.5), duration=2.0, gamma_f=0.15))
    return build_model(default_params()), plan


def stepped_ground(plan: Any, step: float) -> Any:
    """The flat ground as a 5 mm height field with a square ``step`` [m] (+: a block, −: a pit)
    centred on leg 1's foothold after its first swing."""
    base = plan_ground(plan, roughness=Roughness(amplitude=1e-4, wavelength=0.3))  # a height field of z = 0
    assert isinstance(base, GroundHeightField)
    r = base.region
    nx, ny = round(r.size[0] / SPACING) + 1, round(r.size[1] / SPACING) + 1
    x, y = np.linspace(r.x_min, r.x_max, nx), np.linspace(r.y_min, r.y_max, ny)
    land = first_landing(plan)
    centre = plan.feet_p[land, LEG, :2]
    inside = (np.abs(x[None, :] - centre[0]) <= STEP_HALF) & (np.abs(y[:, None] - centre[1]) <= STEP_HALF)
    elevation = np.where(inside, step, 0.0) - base.foot_radius  # S_r: the ground lowered by the foot radius
    return dataclasses.replace(base, elevation=elevation, vertex_slope=np.zeros((ny, nx, 2)))


def first_landing(plan: Any) -> int:
    swing = ~plan.stance[:, LEG]
    return int(np.flatnonzero(swing[:-1] & ~swing[1:])[0] + 1)


@pytest.mark.plant
@pytest.mark.parametrize('step', [0.006, -0.015])
def test_touchdown_on_a_step_of_known_height(step: float) -> None:
    model, plan = short()
    land = first_landing(plan)
    lift = int(np.flatnonzero(~plan.stance[:, LEG])[0])
    assert np.abs(plan.feet_p[lift, LEG, :2] - plan.feet_p[land, LEG, :2]).max() > STEP_HALF  # lifts off the step
    res = run_closed_loop(model, plan, gains=DriveGains(kp=30.0, kd=1.0), ground=stepped_ground(plan, step),
                          ticks=land + 30)
    assert res.failure == ''
    td = touchdowns(res.run.stance, res.run.in_contact, res.feet, lambda p: p[..., 2])
    (i,) = np.flatnonzero((td.leg == LEG) & (td.planned == land))
    k = int(td.detected[i])
    assert k >= 0  # detected
    assert td.height_at_detected[i] == pytest.approx(step, abs=1e-3)  # the tip on the step's top (or the pit's floor)
    if step > 0:  # a block: down before the plan's touchdown, stance from then on (the contact report of k)
        assert k < land
        assert res.early[k + 1, LEG] and res.stance[k + 1:land, LEG].all()
    else:  # a pit deeper than the swing's reach: still descending after the plan's touchdown (late, or
        assert k >= land + 2  # pressed down for its module's support as leg 4 lifts), then down within the bound
        assert (res.late | res.support)[land + 1:k + 1, LEG].all() and not res.bottomed[:, LEG].any()
        assert res.stance[k + 1:, LEG].all()
    assert res.run.in_contact[1:].sum(axis=1).min() >= 5


def test_the_loop_debounces_the_contact_report() -> None:
    a, b = np.array([1, 0, 0, 1, 0, 0, 0, 0], bool), np.array([0, 0, 1, 1, 0, 0, 0, 0], bool)
    np.testing.assert_array_equal(debounced([b, a, b]), [1, 0, 1, 1, 0, 0, 0, 0])  # the last two
    np.testing.assert_array_equal(debounced([a]), a)


def test_swing_phase_counts_each_swing() -> None:
    stance = np.ones((7, 8), dtype=bool)
    stance[2:5, 3] = False  # a swing of 3 ticks
    stance[6:, 3] = False  # a swing still open at the end: 1 tick
    np.testing.assert_allclose(swing_phase(stance)[:, 3], [0, 0, 1 / 3, 2 / 3, 1, 0, 1])
    np.testing.assert_array_equal(swing_phase(stance)[:, [0, 1, 2, 4, 5, 6, 7]], 0.0)
    for k in range(7):
        np.testing.assert_array_equal(swing_phase_at(stance, k), swing_phase(stance)[k])
