"""Plant ground planes and the validation of the plant and drive settings (curved grounds: test_ground.py)."""

from __future__ import annotations

import numpy as np
import pytest

from closed_chain_sim.core.errors import ParameterError
from octopod_ros.core import default_params, tilted_plane
from octopod_ros.core.plant import DriveGains, PlantSettings, build_plant_model, ground_plane

pytestmark = [pytest.mark.plant]


def test_thesis_plane_and_a_slope():
    flat = ground_plane('z')
    np.testing.assert_array_equal(flat.normal, [0.0, 0.0, 1.0])
    assert flat.offset == 0.0
    slope = ground_plane('z - 0.1*x')
    n = np.array([-0.1, 0.0, 1.0]) / np.sqrt(1.01)
    np.testing.assert_allclose(slope.normal, n, rtol=0, atol=1e-15)
    assert slope.offset == 0.0
    raised = ground_plane(tilted_plane(slope_y=0.2, z0=0.3))
    pts = np.array([[0.0, 0.0, 0.3], [1.0, 2.0, 0.7], [-3.0, 1.0, 0.5]])  # z = 0.3 + 0.2 y
    np.testing.assert_allclose(raised.height(pts), 0.0, atol=1e-15)
    np.testing.assert_allclose(raised.height(raised.origin + 0.01 * raised.normal), 0.01, atol=1e-15)


@pytest.mark.parametrize(('surface', 'message', 'model_message'), [
    ('z - 0.05*sin(2*x)', r"surface 'z - 0\.05\*sin\(2\*x\)': not a plane a\*x \+ b\*y",
     r"surface 'z - 0\.05\*sin\(2\*x\)': not a plane; the plant builds curved and rough grounds"),
    ('z - x**2', 'not a plane a\\*x', 'not a plane; the plant builds'),
    ('-z', r'must point up \(positive z component\)', r'must point up \(positive z component\)'),
    ('x', r'normal .* \[1\.0, 0\.0, 0\.0\] must point up', r'\[1\.0, 0\.0, 0\.0\] must point up'),
])
def test_other_surfaces_are_refused(surface, message, model_message):
    """ground_plane takes planes only; a curved expression without its walk cannot be a ground."""
    with pytest.raises(ParameterError, match=message):
        ground_plane(surface)
    with pytest.raises(ParameterError, match=model_message):
        build_plant_model(default_params(), surface)


def test_ground_plane_lies_below_the_feet_by_the_foot_radius():
    pm = build_plant_model(default_params(), 'z - 0.1*x', PlantSettings(foot_radius=0.004))
    pos = pm.model.geom_pos[pm.ground_geom]
    assert float(pos @ pm.ground.normal) == pytest.approx(-0.004, abs=1e-15)
    assert float(pm.model.geom_size[pm.foot_geom[0], 0]) == 0.004


@pytest.mark.parametrize(('kwargs', 'message'), [
    ({'rate_hz': 0.0}, r'rate_hz: expected a finite number > 0, got 0\.0'),
    ({'integrator': 'RK4'}, r"integrator: expected one of \['implicitfast', 'implicit', 'Euler'\], got 'RK4'"),
    ({'cone': 'round'}, r"cone: expected one of \['elliptic', 'pyramidal'\]"),
    ({'impratio': 0.5}, r'impratio: expected >= 1, got 0\.5'),
    ({'friction': -0.1}, r'friction: expected a finite number >= 0, got -0\.1'),
    ({'foot_radius': 0.0}, 'foot_radius: expected a finite number > 0'),
    ({'contact_solref': (0.001, 1.0)}, r'contact_solref\[0\] = 0\.001 s: the constraint time constant must be '
                                       r'>= 2 timesteps \(2/rate_hz = 0\.002 s\)'),
    ({'loop_solref': (0.004,)}, r'loop_solref: expected \(time constant \[s\], damping ratio\)'),
    ({'loop_solref': (0.004, -1.0)}, r'loop_solref\[1\] \(damping ratio\): expected a finite number > 0'),
    ({'contact_solimp': (0.95, 0.9, 0.001)}, 'contact_solimp: expected 0 < dmin <= dmax < 1'),
    ({'loop_solimp': (0.9, 1.0, 0.001)}, 'loop_solimp: expected 0 < dmin <= dmax < 1, got dmin = 0.9, dmax = 1.0'),
    ({'loop_solimp': (0.9, 0.95)}, r'loop_solimp: expected \(dmin, dmax, width \[m\]\)'),
    ({'solver_iterations': 0}, 'solver_iterations: expected an integer >= 1, got 0'),
    ({'solver_tolerance': float('nan')}, 'solver_tolerance: expected a finite number > 0, got nan'),
])
def test_plant_settings_errors(kwargs, message):
    with pytest.raises(ParameterError, match=message):
        PlantSettings(**kwargs)


def test_a_faster_rate_allows_stiffer_constraints():
    s = PlantSettings(rate_hz=2000.0, contact_solref=(0.001, 1.0))
    assert s.timestep == 0.0005


@pytest.mark.parametrize(('kwargs', 'message'), [
    ({'kp': (1.0, 2.0)}, r'kp: expected one number or three \(theta2, theta6, theta19\), got \(1\.0, 2\.0\)'),
    ({'kd': -1.0}, r'kd\[0\]: expected a finite number >= 0, got -1\.0'),
    ({'feedforward': 1}, 'feedforward: expected True or False, got 1'),
    ({'target': 'cubic'}, r"target: expected one of \['linear', 'hold'\], got 'cubic'"),
    ({'effort_limit': 0.0}, 'effort_limit: expected a finite number > 0, got 0.0'),
])
def test_drive_gains_errors(kwargs, message):
    with pytest.raises(ParameterError, match=message):
        DriveGains(**kwargs)


def test_drive_gains_per_type_reach_the_actuators():
    pm = build_plant_model(default_params(), 'z', gains=DriveGains(kp=(10.0, 20.0, 30.0), kd=2.0, effort_limit=40.0))
    bias = pm.model.actuator_biasprm[pm.actuator]
    np.testing.assert_array_equal(bias[:, 1], -np.tile([10.0, 20.0, 30.0], 8))
    np.testing.assert_array_equal(bias[:, 2], -2.0)
    np.testing.assert_array_equal(pm.model.actuator_forcerange[pm.actuator], np.tile([-40.0, 40.0], (24, 1)))
    assert DriveGains(kp=0.0, kd=0.0).open_loop
    assert not DriveGains().open_loop
