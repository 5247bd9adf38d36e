"""The plant's ground from the walking surface: planes and spheres exact, height fields within their
stated bound (against closed forms and MuJoCo's own ray casts and distances), refusals with reasons."""

from __future__ import annotations

import functools

import mujoco
import numpy as np
import pytest

from closed_chain_sim.core.errors import ParameterError
from octopod_ros.core import (
    ModuleState,
    Surface,
    WalkConfig,
    circle,
    cylinder,
    default_params,
    helix,
    leg_ik,
    on_height_field,
    plan_walk,
)
from octopod_ros.core.planning.surface_forms import Region
from octopod_ros.core.plant import (
    GroundHeightField,
    GroundPlane,
    GroundSphere,
    PlantSettings,
    Roughness,
    build_plant_model,
    plan_ground,
    plant_ground,
    tree_state,
)

pytestmark = [pytest.mark.plant]

P = default_params()
RHO, RING = 4.0, 1.0  # sphere radius, radius of the circle of latitude walked [m]
SPHERE = f'sqrt(x**2 + y**2 + (z + {RHO})**2) - {RHO}'
WAVES = 'z - 0.05*sin(2*x)*cos(y)'


@functools.cache
def sphere_plan():
    """A circle of latitude on the sphere of radius 4 m centred 4 m below the origin (10 s)."""
    zc = float(np.sqrt(RHO**2 - RING**2) - RHO)
    return plan_walk(WalkConfig(surface=SPHERE, curve=circle(RING, center=(0.0, 0.0, zc)), gamma_f=0.5,
                                duration=10.0))


@functools.cache
def waves_plan():
    s = Surface(WAVES)
    return plan_walk(WalkConfig(surface=s, curve=on_height_field(s, 'gamma', '0'), gamma_f=1.5, duration=20.0))


def near(plan):
    return plan.feet_p[plan.stance][::40]


@pytest.mark.parametrize('text', [
    SPHERE,
    'x**2 + y**2 + (z + 4)**2 - 16',
    '(x**2 + y**2 + z**2 + 8*z + 16)/16 - 1',
    'exp(x)*(x**2 + y**2 + (z + 4)**2 - 16)',
    '2*sqrt(x**2 + y**2 + (z + 4)**2) - 8',
])
def test_a_sphere_is_found_in_any_equivalent_form(text):
    ground = plant_ground(text, near=near(sphere_plan()))
    assert isinstance(ground, GroundSphere)
    np.testing.assert_allclose(ground.centre, [0.0, 0.0, -RHO], rtol=0, atol=1e-12)
    assert ground.radius == pytest.approx(RHO, abs=1e-12)


def test_planes_and_nonspheres_are_not_spheres():
    plan = sphere_plan()
    assert isinstance(plant_ground('z - 0.1*x'), GroundPlane)
    # an ellipsoid through the same points is no sphere: a height field
    ellipsoid = plant_ground('x**2/16 + y**2/9 + (z + 4)**2/16 - 1', near=near(plan),
                             region=Region(-1.5, 1.5, -1.5, 1.5))
    assert isinstance(ellipsoid, GroundHeightField)


def test_the_inside_of_a_sphere_is_refused_with_the_reason():
    refusal = r"surface '4\.0 - sqrt.*not a graph z = h\(x, y\) over the walk.*points down"
    with pytest.raises(ParameterError, match=refusal):
        plant_ground(f'{RHO} - sqrt(x**2 + y**2 + (z + {RHO})**2)', near=near(sphere_plan()),
                     region=Region(-1.5, 1.5, -1.5, 1.5))


def _static_poses(plan, ticks):
    pose = ModuleState(x_c=plan.x[list(ticks)], R=plan.R[list(ticks)])
    return pose, leg_ik(P, pose, plan.feet_p[list(ticks)]).theta


@pytest.mark.parametrize('which', ['sphere', 'plane'])
def test_sphere_and_plane_grounds_are_exact(which):
    """Static planned poses: each stance foot sphere touches the ground geom (MuJoCo's distance 0),
    and the contact point raised by the foot radius lies on F = 0, both to 1e-9 m."""
    if which == 'sphere':
        plan = sphere_plan()
    else:
        plan = plan_walk(WalkConfig(surface='z - 0.1*x - 0.05*y', curve=('gamma', '0', '0.1*gamma'), gamma_f=0.5,
                                    duration=10.0))
    surface = plan.config.surface
    pm = build_plant_model(P, plan_ground(plan), PlantSettings(foot_radius=0.003))
    ticks = (0, 250, 500, 1000)
    pose, theta = _static_poses(plan, ticks)
    qpos, _, _ = tree_state(pm, pose, theta)
    m, d = pm.model, mujoco.MjData(pm.model)
    fromto = np.zeros(6)
    r = pm.settings.foot_radius
    for j, k in enumerate(ticks):
        d.qpos[:] = qpos[j]
        mujoco.mj_forward(m, d)
        for leg in np.flatnonzero(plan.stance[k]):
            dist = mujoco.mj_geomDistance(m, d, int(pm.foot_geom[leg]), pm.ground_geom, 0.1, fromto)
            assert abs(dist) <= 1e-9
            point = fromto[3:] + r * pm.ground.normal_at(fromto[3:])
            residual = surface.value(point) / np.linalg.norm(surface.gradient(point))
            assert abs(residual) <= 1e-9
            assert abs(pm.ground.height(d.site_xpos[pm.foot_site[leg]])) <= 1e-9


def _waves(xy):
    """The closed form of WAVES: height, slope (..., 2)."""
    x, y = xy[..., 0], xy[..., 1]
    h = 0.05 * np.sin(2 * x) * np.cos(y)
    return h, np.stack([0.1 * np.cos(2 * x) * np.cos(y), -0.05 * np.sin(2 * x) * np.sin(y)], axis=-1)


def _lowered_waves(xy, r):
    """Height of the WAVES surface lowered by r along its normal, above xy (closed form + fixed point)."""
    p = xy.copy()
    for _ in range(8):
        _, s = _waves(p)
        n = np.concatenate([-s, np.ones((*s.shape[:-1], 1))], axis=-1)
        n /= np.linalg.norm(n, axis=-1, keepdims=True)
        p = xy + r * n[..., :2]
    h, _ = _waves(p)
    return h - r * n[..., 2]


def test_height_field_meets_its_stated_bound():
    plan = waves_plan()
    ground = plan_ground(plan)
    assert isinstance(ground, GroundHeightField)
    assert ground.error <= ground.tol == 5e-4
    assert 0.5 * ground.bound <= ground.error <= ground.bound  # the a-priori bound holds and is not loose
    pm = build_plant_model(P, ground)
    m, d = pm.model, mujoco.MjData(pm.model)
    mujoco.mj_forward(m, d)
    rng = np.random.default_rng(21)
    reg = ground.region
    xy = np.stack([rng.uniform(reg.x_min, reg.x_max, 20000), rng.uniform(reg.y_min, reg.y_max, 20000)], axis=-1)
    exact = _lowered_waves(xy, ground.foot_radius)
    # the numpy interpolant equals the ground MuJoCo collides (ray casts; heights stored as float32)
    top = float(ground.elevation.max()) + 1.0
    down = np.array([0.0, 0.0, -1.0])
    rays = np.array([top - mujoco.mj_rayHfield(m, d, pm.ground_geom, np.array([x, y, top]), down, None)
                     for x, y in xy[:500]])
    np.testing.assert_allclose(rays, ground.interpolate(xy[:500]), rtol=0, atol=1e-7)
    # the bound against the exact surface on a dense random set (beyond the check grid)
    assert np.abs(ground.interpolate(xy) - exact).max() <= ground.error + 1e-6
    np.testing.assert_allclose(ground.lowered_height(xy), exact, rtol=0, atol=1e-12)
    # MuJoCo's own contact: a foot sphere whose tip is on F = 0 touches the height field within the bound
    fromto = np.zeros(6)
    pose, theta = _static_poses(plan, (0, 900))
    qpos, _, _ = tree_state(pm, pose, theta)
    for j, k in enumerate((0, 900)):
        d.qpos[:] = qpos[j]
        mujoco.mj_forward(m, d)
        for leg in np.flatnonzero(plan.stance[k]):
            dist = mujoco.mj_geomDistance(m, d, int(pm.foot_geom[leg]), pm.ground_geom, 0.1, fromto)
            assert abs(dist) <= ground.error + 1e-6


def test_the_bound_and_the_grid_are_stated():
    text = plan_ground(waves_plan()).describe()
    assert text.startswith("height field of surface 'z - 0.05*sin(2*x)*cos(y)': ")
    assert 'samples, spacing' in text and 'error <= ' in text and 'goal 0.500 mm' in text


def test_rough_ground_is_a_height_field_within_the_bound_of_the_bumps():
    plan = plan_walk(WalkConfig(gamma_f=1.0, duration=10.0))
    rough = Roughness(amplitude=0.01, wavelength=0.3, seed=3)
    ground = plan_ground(plan, roughness=rough)
    assert isinstance(ground, GroundHeightField)
    assert ground.error <= 5e-4
    xy = ground.region
    X, Y = np.meshgrid(np.linspace(xy.x_min, xy.x_max, 301), np.linspace(xy.y_min, xy.y_max, 201))
    H = ground.surface_height(np.stack([X, Y], axis=-1))
    assert np.abs(H).max() <= 0.01 and np.abs(H).max() > 0.007  # bounded by A, and A is used
    # the robot starts on the smooth surface: flat ground under the initial feet
    np.testing.assert_array_equal(ground.surface_height(plan.feet_p[0, :, :2]), 0.0)
    np.testing.assert_array_equal(ground.height(plan.feet_p[0]), 0.0)
    # the plan does not know the bumps: its surface stays the plane
    assert plan.config.surface.expression == 'z - (0.0)'


@pytest.mark.parametrize(('surface', 'curve', 'message'), [
    (cylinder(2.0), helix(2.0, 4.0),
     r"surface 'sqrt\(y\*\*2 \+ z\*\*2\) - \(2\.0\)': .*not a graph z = h\(x, y\) over the walk"),
])
def test_a_surface_that_is_no_graph_over_the_walk_is_refused(surface, curve, message):
    plan = plan_walk(WalkConfig(surface=surface, curve=curve, gamma_f=2 * np.pi, duration=20.0))
    with pytest.raises(ParameterError, match=message):
        plan_ground(plan)


@pytest.mark.parametrize(('text', 'message'), [
    ('z - sqrt(x**2)', r"surface 'z - sqrt\(x\*\*2\)': not smooth \(it holds \|\.\.\.\| or sign"),
    ('z - 0.01*sin(300*x)', r"surface 'z - 0\.01\*sin\(300\*x\)': curved on the scale of the feet"),
    ('z - 1/(x - 0.5)', r"surface 'z - 1/\(x - 0\.5\)': .*not finite at|no height z"),
])
def test_non_smooth_or_undefined_surfaces_are_refused(text, message):
    pts = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    with pytest.raises(ParameterError, match=message):
        plant_ground(text, near=pts, region=Region(-0.2, 1.2, -0.5, 0.5))
