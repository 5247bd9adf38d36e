"""The generated URDFs: committed files equal the generator, and an independent URDF library
(yourdfpy, pinned in requirements-test.txt) reproduces the project's forward kinematics and mass
properties from them; urdfdom (through Pinocchio) parses them as ROS does."""

from __future__ import annotations

import io
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from closed_chain_sim.visuals import generate
from closed_chain_sim.visuals.urdf import Link, Robot, Visual, to_xml
from diamond_ros.core import APPENDIX_B, JOINT_NAMES, ik_position, joint_points, semi_ellipse, trajectory_set
from diamond_ros.visuals.urdf import CLOSURES, diamond_urdf, fixed_offsets
from octopod_ros.core import (
    BODY_NAMES,
    ModuleAccel,
    ModuleState,
    ModuleTwist,
    WalkConfig,
    body_kinematics,
    circle,
    default_params,
    fk_foot,
    leg_ik,
    leg_rates_accelerations,
    plan_walk,
)
from octopod_ros.core import joint_points as octopod_points
from octopod_ros.visuals.urdf import LEG_LINKS, octopod_urdf, urdf_joint_positions

yourdfpy = pytest.importorskip('yourdfpy')
REPO = Path(__file__).resolve().parents[3]
TOL = 1e-9  # [m] (the differences found are ~1e-15)


def load(text: str) -> Any:
    """yourdfpy model of a URDF text (no meshes: the visuals are primitives)."""
    model = yourdfpy.URDF.load(io.BytesIO(text.encode()), build_scene_graph=True, load_meshes=False,
                               build_collision_scene_graph=False)
    assert model.validate()
    return model


@pytest.fixture(scope='module')
def diamond() -> Any:
    return load(diamond_urdf())


@pytest.fixture(scope='module')
def octopod() -> Any:
    return load(octopod_urdf())


# ---------------------------------------------------------------------------------------------
# committed files
# ---------------------------------------------------------------------------------------------
def test_committed_files_equal_the_generator() -> None:
    assert (REPO / 'urdf/diamond.urdf').read_text(encoding='utf-8') == diamond_urdf()
    assert (REPO / 'urdf/octopod.urdf').read_text(encoding='utf-8') == octopod_urdf()
    assert generate.main(['--check']) == 0


def test_check_reports_a_stale_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert generate.main(['--out-dir', str(tmp_path)]) == 0
    (tmp_path / 'octopod.urdf').write_text('<robot name="octopod"/>\n', encoding='utf-8')
    assert generate.main(['--check', '--out-dir', str(tmp_path)]) == 1
    assert f'stale URDF (regenerate with python -m closed_chain_sim.visuals.generate): {tmp_path}/octopod.urdf' \
        in capsys.readouterr().err


def test_unknown_visual_shape_is_named() -> None:
    robot = Robot('r', (Link('a', None, (Visual('cone', (1.0,)),)),), ())
    with pytest.raises(ValueError, match=r"visual of a: unknown shape 'cone' \(cylinder, box, sphere\)"):
        to_xml(robot)


def test_urdfdom_parses_both(diamond: Any, octopod: Any) -> None:
    """Pinocchio's parser is urdfdom, the one robot_state_publisher uses."""
    pin = pytest.importorskip('pinocchio')
    d = pin.buildModelFromXML(diamond_urdf())
    o = pin.buildModelFromXML(octopod_urdf(), pin.JointModelFreeFlyer())
    assert d.nq == len(diamond.actuated_joint_names) + len(diamond.joint_names) - len(diamond.actuated_joint_names) - 2
    assert o.nq == 7 + 75
    assert sum(i.mass for i in o.inertias) == pytest.approx(default_params().total_mass, rel=1e-12)


# ---------------------------------------------------------------------------------------------
# diamond
# ---------------------------------------------------------------------------------------------
def _diamond_samples() -> list[np.ndarray]:
    out = []
    for tset in ('T1', 'T2'):
        for direction in ('right_to_left', 'left_to_right'):
            traj = semi_ellipse(trajectory_set(tset), direction)
            out.append(traj.sample(np.linspace(0.0, traj.duration, 7)).q)
    return out


def _world(points_2d: np.ndarray) -> np.ndarray:
    """Thesis plane (x, y) -> world (x, 0, y) (docs/decisions/runtime-diamond-plane-in-world-xz.md)."""
    return np.array([points_2d[0], 0.0, points_2d[1]])


def test_diamond_joints_are_the_joint_states(diamond: Any) -> None:
    assert diamond.actuated_joint_names == list(JOINT_NAMES)
    assert diamond.base_link == 'world'


def test_diamond_fk_equals_the_core(diamond: Any) -> None:
    """Tool point, every pivot and the three cut closures, over T1 and T2 in both directions."""
    p = APPENDIX_B
    names = {'O2': 'bar2', 'O4': 'bar4', 'O9': 'bar9', 'E_L': 'body8', 'E_R': 'bar5', 'P3': 'body6',
             'E7': 'bar7', 'tool': 'tool'}
    off = fixed_offsets(p)
    for q in np.concatenate(_diamond_samples()):
        ik = ik_position(p, q)
        diamond.update_cfg(dict(zip(JOINT_NAMES, ik.theta.tolist(), strict=True)))
        pts = joint_points(p, ik)
        for key, link in names.items():
            got = diamond.get_transform(link, 'world')[:3, 3]
            np.testing.assert_allclose(got, _world(pts[key]), rtol=0, atol=TOL, err_msg=f'{key} at q = {q}')
        for closure, (link, key) in CLOSURES.items():   # the cut joints land where the loop closes
            T, Tc = diamond.get_transform(link, 'world'), diamond.get_transform(closure, 'world')
            np.testing.assert_allclose(Tc[:3, :3], T[:3, :3], rtol=0, atol=TOL)
            np.testing.assert_allclose(Tc[:3, 3], T[:3, :3] @ off[key] + T[:3, 3], rtol=0, atol=TOL)


def test_diamond_mass_properties(diamond: Any) -> None:
    """Masses as the description (payload included); bar CGs at x'_Gk along the bar."""
    p = replace(APPENDIX_B, payload_mass=0.2)
    model = load(diamond_urdf(p))
    masses = {name: link.inertial.mass for name, link in model.link_map.items() if link.inertial is not None}
    assert masses == pytest.approx({'bar2': p.m2, 'bar3': p.m3, 'bar4': p.m4, 'bar5': p.m5, 'bar7': p.m7,
                                    'bar9': p.m9, 'body6': p.m6 + 0.2, 'body8': p.m8}, rel=1e-15)
    q = np.array([0.04, -0.27])
    ik = ik_position(p, q)
    model.update_cfg(dict(zip(JOINT_NAMES, ik.theta.tolist(), strict=True)))
    pts = joint_points(p, ik)
    e = np.stack([np.cos(ik.theta), np.sin(ik.theta)], -1)
    want = {'bar2': pts['O2'] + p.x2g * e[0], 'bar3': pts['E_L'] + p.x3g * e[1], 'bar4': pts['O4'] + p.x4g * e[2],
            'bar5': pts['E_R'] + p.x5g * e[3], 'bar9': pts['O9'] + p.x2g * e[0], 'bar7': pts['E7'] + p.x3g * e[1],
            'body6': (p.m6 * pts['P6'] + 0.2 * pts['tool']) / (p.m6 + 0.2), 'body8': pts['E_L']}
    I_G = p.centroidal_inertias()
    for link, cg in want.items():
        T = model.get_transform(link, 'world')
        inertial = model.link_map[link].inertial
        np.testing.assert_allclose(T[:3, :3] @ inertial.origin[:3, 3] + T[:3, 3], _world(cg), rtol=0, atol=TOL)
        if link.startswith('bar'):   # the in-plane inertia is about the world -y axis (plane normal)
            I_world = T[:3, :3] @ inertial.inertia @ T[:3, :3].T
            assert I_world[1, 1] == pytest.approx(I_G[int(link[3])], rel=1e-12)


# ---------------------------------------------------------------------------------------------
# octopod
# ---------------------------------------------------------------------------------------------
@pytest.fixture(scope='module')
def walk_samples() -> list[tuple[Any, Any]]:
    """Planned samples of the thesis line and of a circle (module 2 yawed against module 1)."""
    out = []
    for cfg in (WalkConfig(duration=4.0, gamma_f=0.3), WalkConfig(curve=circle(1.5), duration=4.0, gamma_f=0.2)):
        plan = plan_walk(cfg)
        out += [(plan, k) for k in range(0, plan.n, 37)]
    return out


def _module1(plan: Any, k: int) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = plan.R[k, 0], plan.x[k, 0]
    return T


def test_octopod_joints_cover_the_joint_states(octopod: Any) -> None:
    from octopod_ros.core import JOINT_NAMES as OCTOPOD_JOINTS

    assert set(OCTOPOD_JOINTS) <= set(octopod.actuated_joint_names)
    assert len(octopod.actuated_joint_names) == 72 + 3 and octopod.base_link == 'module1'


def test_octopod_fk_equals_the_core(octopod: Any, walk_samples: list[tuple[Any, Any]]) -> None:
    """Feet (position, world axes), module 2, every joint point and the joint-12 cut per leg."""
    p = default_params()
    points = {'hip': 0, 'upper_arm': 1, 'lower_arm': 2, 'coupler': 3, 'foot_link': 5, 'foot': 6}
    spins = 0.0
    for plan, k in walk_samples:
        ms = ModuleState(plan.x[k], plan.R[k])
        ik = leg_ik(p, ms, plan.feet_p[k])
        cfg = urdf_joint_positions(ik.theta, plan.R[k])
        spins = max(spins, abs(float(cfg['spherical12_z'])))
        octopod.update_cfg({n: float(v) for n, v in cfg.items()})
        T0 = _module1(plan, k)
        T2 = T0 @ octopod.get_transform('module2', 'module1')
        np.testing.assert_allclose(T2[:3, :3], plan.R[k, 1], rtol=0, atol=TOL)
        np.testing.assert_allclose(T2[:3, 3], plan.x[k, 1], rtol=0, atol=TOL)
        feet = fk_foot(p, ms, ik.theta)
        pts = octopod_points(p, ms, ik.theta)
        for i in range(8):
            Tf = T0 @ octopod.get_transform(f'leg{i + 1}_foot', 'module1')
            np.testing.assert_allclose(Tf[:3, 3], feet[i], rtol=0, atol=TOL, err_msg=f'leg {i + 1} t = {plan.t[k]}')
            np.testing.assert_allclose(Tf[:3, :3], np.eye(3), rtol=0, atol=TOL)   # 17i parallel to the world
            for link, j in points.items():
                T = T0 @ octopod.get_transform(f'leg{i + 1}_{link}', 'module1')
                np.testing.assert_allclose(T[:3, 3], pts[i, j], rtol=0, atol=TOL, err_msg=f'leg {i + 1} {link}')
            Tc = T0 @ octopod.get_transform(f'leg{i + 1}_theta12_closure', 'module1')
            Tl = T0 @ octopod.get_transform(f'leg{i + 1}_foot_link', 'module1')
            np.testing.assert_allclose(Tc[:3, 3], pts[i, 4], rtol=0, atol=TOL)      # J12 of the lower chain
            np.testing.assert_allclose(Tc[:3, :3], Tl[:3, :3], rtol=0, atol=TOL)    # same axes as 12i
    assert spins > 0.01  # the circle walk really turns the spherical joint


def test_octopod_mass_properties(octopod: Any, walk_samples: list[tuple[Any, Any]]) -> None:
    """World CG and world inertia of every body equal the core's body kinematics (Silva Rico (2009) §3.2)."""
    p = default_params()
    plan, k = walk_samples[-1]
    ms = ModuleState(plan.x[k], plan.R[k])
    ik = leg_ik(p, ms, plan.feet_p[k])
    tw, ac = ModuleTwist(plan.v[k], plan.omega[k]), ModuleAccel(plan.a[k], plan.alpha[k])
    rates = leg_rates_accelerations(p, ik, tw, plan.feet_v[k], ac, plan.feet_a[k])
    kin = body_kinematics(p, ms, ik, tw, rates.theta_dot, ac, rates.theta_ddot)
    octopod.update_cfg({n: float(v) for n, v in urdf_joint_positions(ik.theta, plan.R[k]).items()})
    T0 = _module1(plan, k)
    total = 0.0
    for i in range(8):
        for b, name in enumerate(LEG_LINKS):
            link = octopod.link_map[f'leg{i + 1}_{name}']
            T = T0 @ octopod.get_transform(link.name, 'module1')
            total += link.inertial.mass
            assert link.inertial.mass == p.geom.m[i, b], (i, BODY_NAMES[b])
            np.testing.assert_allclose(T[:3, :3] @ link.inertial.origin[:3, 3] + T[:3, 3], kin.r_G[i, b],
                                       rtol=0, atol=TOL)
            R = kin.R[i, b]
            np.testing.assert_allclose(T[:3, :3] @ link.inertial.inertia @ T[:3, :3].T,
                                       R @ p.geom.I_cg[i, b] @ R.T, rtol=0, atol=1e-15)
    for j in range(2):
        link = octopod.link_map[f'module{j + 1}']
        total += link.inertial.mass
        np.testing.assert_array_equal(link.inertial.inertia, p.module_inertia()[j])
    assert total == pytest.approx(p.total_mass, rel=1e-14)
