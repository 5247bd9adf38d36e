"""MP4 video of an octopod plant run, rendered by MuJoCo's own offscreen renderer from its bag alone.

The robot is the run's URDF (``/robot_description``, recorded in every bag) loaded by MuJoCo's
URDF importer with a free joint on ``module1``; each frame places it from the recorded *measured*
state — ``/octopod/module{1,2}/measured_pose`` (module 1's pose, the spherical joint from both)
and ``/octopod/measured_joint_states`` (the 72 joint angles) — and draws the measured contact
forces of ``/octopod/contacts`` as red arrows at the feet. The ground is the one the run's
visuals node drew (the ``surface`` triangles of ``/octopod/markers``: the terrain under the walk),
so the video, the GIF and Foxglove show the same ground. Rendering is headless (``MUJOCO_GL=egl``,
set here before MuJoCo is imported unless the caller chose a backend) and the frames are encoded
to H.264 by imageio's ffmpeg plugin (the ``imageio-ffmpeg`` wheel ships its binary: no system
ffmpeg).

CLI: ``python -m octopod_ros.visuals.video <bag_dir> [--out run.mp4] [--fps 20] [--speed 2]
[--size 480 360]``; exit 2 for a path that is not a plant run's bag.
"""

from __future__ import annotations

import argparse
import os
import sys
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any, NamedTuple

os.environ.setdefault('MUJOCO_GL', 'egl')

import mujoco
import numpy as np
from numpy.typing import NDArray
from rosbags.highlevel import AnyReader

from closed_chain_sim.core.types import F64
from octopod_ros.core import JOINT_NAMES
from octopod_ros.topics import (
    CONTACTS,
    LEG_NAMES,
    MARKERS,
    MEASURED_JOINT_STATES,
    MEASURED_POSE_TOPICS,
    ROBOT_DESCRIPTION,
)
from octopod_ros.visuals.urdf import SPHERICAL_JOINTS, module_joint_positions

__all__ = ['RunFrames', 'main', 'read_run', 'write_video']

FORCE_SCALE = 0.002  # arrow length per newton [m/N] (the markers' default)
FORCE_RGBA = np.array([0.9, 0.1, 0.1, 1.0], dtype=np.float32)
GROUND_RGBA = (0.55, 0.50, 0.42, 1.0)


class RunFrames(NamedTuple):
    """The selected ticks of a plant run, as arrays (world frame) [m, rad, N]."""

    t_ns: NDArray[np.int64]  # (F,)
    x: F64  # (F, 2, 3) module CGs
    quat: F64  # (F, 2, 4) module orientations (x, y, z, w)
    theta: F64  # (F, 72) joint angles in JOINT_NAMES order
    feet: F64  # (F, 8, 3) foot tips
    force: F64  # (F, 8, 3) ground → foot forces
    urdf: str
    ground: F64 | None  # (3 T, 3) triangle vertices of the drawn ground, or None


def _stamp(msg: Any) -> int:
    return int(msg.header.stamp.sec) * 1_000_000_000 + int(msg.header.stamp.nanosec)


def read_run(bag_dir: Path | str, fps: float, speed: float) -> RunFrames:
    """The ticks of a plant run's bag nearest to ``fps`` frames per second of video at ``speed``.

    Raises:
        ValueError: the bag lacks a topic a plant run records (named), or the names do not match.
        FileNotFoundError, rosbags errors: ``bag_dir`` is not a readable bag.
    """
    bag_dir = Path(bag_dir)
    wanted = (ROBOT_DESCRIPTION, MEASURED_JOINT_STATES, CONTACTS, MARKERS, *MEASURED_POSE_TOPICS)
    with AnyReader([bag_dir]) as reader:
        conns = {c.topic: c for c in reader.connections if c.topic in wanted}
        missing = [t for t in wanted if t not in conns and t != MARKERS]
        if missing:
            msg = f'{bag_dir}: not a plant run with its robot description: no {missing} recorded'
            raise ValueError(msg)
        raw: dict[str, list[tuple[int, Any]]] = {t: [] for t in conns}
        for conn, t_ns, data in reader.messages(connections=list(conns.values())):
            raw[conn.topic].append((t_ns, data))

        def decode(topic: str, data: Any) -> Any:
            return reader.deserialize(data, conns[topic].msgtype)

        urdf = str(decode(ROBOT_DESCRIPTION, raw[ROBOT_DESCRIPTION][0][1]).data)
        ground = None
        if raw.get(MARKERS):
            surface = [m for m in decode(MARKERS, raw[MARKERS][0][1]).markers if m.ns == 'surface']
            if surface:
                ground = np.array([[p.x, p.y, p.z] for p in surface[0].points], dtype=np.float64)
        joints = [decode(MEASURED_JOINT_STATES, d) for _, d in raw[MEASURED_JOINT_STATES]]
        stamps = np.array([_stamp(m) for m in joints], dtype=np.int64)
        duration = (stamps[-1] - stamps[0]) * 1e-9
        count = max(2, round(duration / speed * fps) + 1)
        pick = np.unique(np.searchsorted(stamps, np.linspace(stamps[0], stamps[-1], count)).clip(0, stamps.size - 1))
        t_ns = stamps[pick]
        by_stamp = {topic: {_stamp(m): m for m in (decode(topic, d) for _, d in raw[topic])}
                    for topic in (CONTACTS, *MEASURED_POSE_TOPICS)}
    theta, x, quat, feet, force = [], [], [], [], []
    for k in pick:
        js = joints[k]
        if list(js.name) != list(JOINT_NAMES):
            msg = f'{bag_dir}: {MEASURED_JOINT_STATES} names do not match the octopod description'
            raise ValueError(msg)
        t = int(stamps[k])
        try:
            poses = [by_stamp[topic][t].pose for topic in MEASURED_POSE_TOPICS]
            contacts = by_stamp[CONTACTS][t]
        except KeyError:
            msg = f'{bag_dir}: the measured poses or contacts lack the tick t = {t * 1e-9:.3f} s'
            raise ValueError(msg) from None
        theta.append(np.asarray(js.position, dtype=np.float64))
        x.append([[p.position.x, p.position.y, p.position.z] for p in poses])
        quat.append([[p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w] for p in poses])
        if list(contacts.name) != list(LEG_NAMES):
            msg = f'{bag_dir}: {CONTACTS} names {list(contacts.name)} are not the eight feet'
            raise ValueError(msg)
        feet.append(np.reshape(contacts.position, (8, 3)))
        force.append(np.reshape(contacts.force, (8, 3)))
    return RunFrames(t_ns, np.array(x), np.array(quat), np.array(theta), np.array(feet), np.array(force), urdf,
                     ground)


def _model(frames: RunFrames, size: tuple[int, int]) -> mujoco.MjModel:
    """The URDF robot (free joint on module1, every visual kept) on the drawn ground, lit."""
    root = ET.fromstring(frames.urdf)
    ext = ET.SubElement(root, 'mujoco')
    ET.SubElement(ext, 'compiler', discardvisual='false', fusestatic='false', boundmass='1e-6',
                  boundinertia='1e-10')
    spec = mujoco.MjSpec.from_string(ET.tostring(root, encoding='unicode'))
    spec.body('module1').add_freejoint()
    spec.visual.global_.offwidth, spec.visual.global_.offheight = size
    spec.visual.headlight.ambient = [0.35, 0.35, 0.35]
    spec.worldbody.add_light(pos=[0.0, 0.0, 4.0], dir=[0.2, 0.3, -1.0], type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL,
                             diffuse=[0.7, 0.7, 0.7], castshadow=False)
    if frames.ground is not None and len(frames.ground) >= 3:
        tri = frames.ground.reshape(-1, 3, 3)
        both = np.concatenate([tri, tri[:, ::-1]])  # both faces: seen from above whatever the winding
        spec.add_mesh(name='ground', uservert=both.reshape(-1).tolist(),
                      userface=np.arange(both.shape[0] * 3).tolist(),
                      inertia=mujoco.mjtMeshInertia.mjMESH_INERTIA_SHELL)
        spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_MESH, meshname='ground', rgba=list(GROUND_RGBA),
                                contype=0, conaffinity=0)
    return spec.compile()


def _qpos(m: mujoco.MjModel, frames: RunFrames, k: int) -> F64:
    """MuJoCo qpos of frame k: module 1's free joint, the spherical joint, the 72 joint angles."""
    from scipy.spatial.transform import Rotation

    qpos = m.qpos0.copy()
    free = int(m.jnt_qposadr[0])
    qpos[free:free + 3] = frames.x[k, 0]
    q = frames.quat[k, 0]
    qpos[free + 3:free + 7] = (q[3], q[0], q[1], q[2])
    R = Rotation.from_quat(frames.quat[k]).as_matrix()
    for name, angle in zip(SPHERICAL_JOINTS, module_joint_positions(R), strict=True):
        qpos[m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)]] = angle
    for n, name in enumerate(JOINT_NAMES):
        j = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)
        if j >= 0:
            qpos[m.jnt_qposadr[j]] = frames.theta[k, n]
    return qpos


def _arrows(scene: mujoco.MjvScene, feet: F64, force: F64, scale: float) -> None:
    """Add the contact forces to a scene as arrows from the feet."""
    for p, f in zip(feet, force, strict=True):
        if scene.ngeom >= scene.maxgeom or not np.linalg.norm(f) > 0.0:
            continue
        g = scene.geoms[scene.ngeom]
        mujoco.mjv_initGeom(g, mujoco.mjtGeom.mjGEOM_ARROW, np.zeros(3), np.zeros(3), np.eye(3).ravel(), FORCE_RGBA)
        mujoco.mjv_connector(g, mujoco.mjtGeom.mjGEOM_ARROW, 0.006, p, p + scale * f)
        scene.ngeom += 1


def write_video(bag_dir: Path | str, out: Path | str | None = None, *, fps: float = 20.0, speed: float = 2.0,
                size: tuple[int, int] = (480, 360), force_scale: float = FORCE_SCALE) -> Path:
    """Render the plant run of ``bag_dir`` to an MP4 (default ``<bag_dir>.mp4``); returns its path.

    Args:
        bag_dir: a plant run's bag.
        out: the video file.
        fps: frames per second of the video.
        speed: sim seconds per video second.
        size: (width, height) [px].
        force_scale: contact-force arrow length [m/N].
    """
    import imageio.v2 as imageio
    from PIL import Image, ImageDraw

    frames = read_run(bag_dir, fps, speed)
    target = Path(out) if out is not None else Path(bag_dir).with_suffix('.mp4')
    m = _model(frames, size)
    d = mujoco.MjData(m)
    cam = mujoco.MjvCamera()
    cam.distance, cam.azimuth, cam.elevation = 1.9, -58.0, -22.0
    renderer = mujoco.Renderer(m, size[1], size[0])
    try:
        writer: Any = imageio.get_writer(target, fps=fps, codec='libx264', quality=7, macro_block_size=8)
        with writer:
            for k in range(frames.t_ns.size):
                d.qpos[:] = _qpos(m, frames, k)
                mujoco.mj_kinematics(m, d)
                cam.lookat[:] = frames.x[k].mean(axis=0)
                renderer.update_scene(d, cam)
                _arrows(renderer.scene, frames.feet[k], frames.force[k], force_scale)
                image = Image.fromarray(renderer.render())
                ImageDraw.Draw(image).text((8, 6), f't = {frames.t_ns[k] * 1e-9:.2f} s  (plant, measured)',
                                           fill=(255, 255, 255))
                writer.append_data(np.asarray(image))
    finally:
        renderer.close()
    return target


def main(argv: list[str] | None = None) -> int:
    """``python -m octopod_ros.visuals.video <bag_dir> [--out FILE.mp4]``: 0, or 2 for a bad bag."""
    ap = argparse.ArgumentParser(prog='octopod_ros.visuals.video', description=__doc__.split('\n')[0])
    ap.add_argument('bag', type=Path, help='a plant run bag directory')
    ap.add_argument('--out', type=Path, default=None, help='MP4 file (default: <bag>.mp4)')
    ap.add_argument('--fps', type=float, default=20.0, help='video frames per second (default 20)')
    ap.add_argument('--speed', type=float, default=2.0, help='sim seconds per video second (default 2)')
    ap.add_argument('--size', type=int, nargs=2, default=(480, 360), metavar=('W', 'H'), help='pixels (480 360)')
    args = ap.parse_args(argv)
    if not (args.fps > 0 and args.speed > 0 and min(args.size) >= 16):
        print('octopod_ros.visuals.video: --fps and --speed must be > 0 and --size at least 16 px', file=sys.stderr)
        return 2
    try:
        path = write_video(args.bag, args.out, fps=args.fps, speed=args.speed, size=tuple(args.size))
    except (ValueError, FileNotFoundError, OSError) as err:
        print(f'octopod_ros.visuals.video: {err}', file=sys.stderr)
        return 2
    print(path)
    return 0


if __name__ == '__main__':
    sys.exit(main())
