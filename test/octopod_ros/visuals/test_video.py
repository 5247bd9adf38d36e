"""The MP4 of a plant run, from its bag alone: the MuJoCo scene places the recorded robot where the
plant measured it (feet at the recorded foot tips), the CLI renders every frame headless (EGL), and
a path that is no plant bag exits 2 with one line."""

from __future__ import annotations

import functools
import os
import subprocess
import sys
from pathlib import Path

import mujoco
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from closed_chain_sim.runtime.runner import RunResult, run_graph
from closed_chain_sim.spec.execution import Execution
from octopod_ros.core import J9, ModuleState, default_params, joint_points
from octopod_ros.graph import octopod_graph
from octopod_ros.runspec import OctopodRun
from octopod_ros.topics import LEG_NAMES

pytestmark = [pytest.mark.ros, pytest.mark.plant]
DURATION = 0.5
P = default_params()


@pytest.fixture(scope='module')
def run(tmp_path_factory: pytest.TempPathFactory) -> RunResult:
    """A short closed-loop plant run on the plane (the thesis walk's first half second)."""
    from helpers.rosutil import next_domain_id

    graph = octopod_graph(OctopodRun.of(duration=DURATION, gamma_f=3.0 * DURATION / 40.0, graph='plant',
                                        controller='closed_loop'))
    return run_graph(graph, tmp_path_factory.mktemp('video'),
                     execution=Execution(domain_id=next_domain_id(), timeout=300.0))


def test_the_scene_puts_the_robot_where_the_plant_measured_it(run: RunResult) -> None:
    from octopod_ros.visuals.video import _model, _qpos, read_run

    frames = read_run(run.bag, fps=20.0, speed=1.0)
    assert frames.t_ns.size == 11  # 0.5 s at 20 frames per sim second, both ends
    assert frames.ground is not None and frames.ground.shape[1] == 3  # the drawn ground patch
    m = _model(frames, (320, 240))
    d = mujoco.MjData(m)
    body = functools.partial(mujoco.mj_name2id, m, mujoco.mjtObj.mjOBJ_BODY)
    for k in range(frames.t_ns.size):
        d.qpos[:] = _qpos(m, frames, k)
        mujoco.mj_kinematics(m, d)
        # the modules exactly where the plant measured them (module 2 through the spherical joint)
        for j, name in enumerate(('module1', 'module2')):
            np.testing.assert_allclose(d.xpos[body(name)], frames.x[k, j], rtol=0, atol=1e-9)
            R = Rotation.from_quat(frames.quat[k, j]).as_matrix()
            np.testing.assert_allclose(d.xmat[body(name)].reshape(3, 3), R, rtol=0, atol=1e-9)
        # the legs from the recorded angles: the upper arm's joint 9 as the core FK puts it
        pts = joint_points(P, ModuleState(x_c=frames.x[k], R=Rotation.from_quat(frames.quat[k]).as_matrix()),
                           frames.theta[k].reshape(8, 9))
        np.testing.assert_allclose([d.xpos[body(f'{leg}_coupler')] for leg in LEG_NAMES], pts[:, J9], rtol=0,
                                   atol=1e-9)
        # the URDF reaches the foot through the lower arm (θ19, θ21), the plant's foot ends the upper
        # chain (θ6, θ9, θ12): they agree as far as the plant's soft five-bar closure holds (its
        # joint-21 sites part by millimetres under load and up to ~2 cm in the first fast swings)
        feet = np.array([d.xpos[body(f'{leg}_foot')] for leg in LEG_NAMES])
        np.testing.assert_allclose(feet, frames.feet[k], rtol=0, atol=3e-2)


def test_the_cli_renders_an_mp4_headless(run: RunResult, tmp_path: Path) -> None:
    import imageio.v3 as iio

    out = tmp_path / 'run.mp4'
    env = {**os.environ, 'MUJOCO_GL': 'egl'}
    done = subprocess.run([sys.executable, '-m', 'octopod_ros.visuals.video', str(run.bag), '--out', str(out),
                           '--fps', '10', '--speed', '1', '--size', '160', '120'],
                          capture_output=True, text=True, env=env, timeout=120, check=False)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == str(out)
    frames = np.stack(list(iio.imiter(out)))
    assert frames.shape == (6, 120, 160, 3)
    assert frames[:, 40:, :, :].std() > 5.0  # the robot and the ground, not an empty frame


def test_a_path_that_is_no_plant_bag_exits_2(tmp_path: Path) -> None:
    done = subprocess.run([sys.executable, '-m', 'octopod_ros.visuals.video', str(tmp_path / 'nothing')],
                          capture_output=True, text=True, timeout=120, check=False)
    assert done.returncode == 2
    assert done.stderr.count('\n') == 1 and done.stderr.startswith('octopod_ros.visuals.video: ')
