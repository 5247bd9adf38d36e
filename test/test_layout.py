"""Package layout as ``ros2 run`` finds it, and the core/runtime import boundary."""

from __future__ import annotations

import ast
import configparser
import os
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
EXECUTABLES = ('sim_clock', 'bag_recorder', 'bag_player', 'run_graph', 'diamond_trajectory', 'diamond_ik',
               'diamond_dynamics', 'diamond_plant', 'octopod_trajectory', 'octopod_gait', 'octopod_ik',
               'octopod_dynamics', 'octopod_plant')


@pytest.fixture(scope='module')
def installed(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """``colcon build`` of the ament_python package into a fresh install space."""
    base = tmp_path_factory.mktemp('colcon')
    cmd = ['colcon', '--log-base', str(base / 'log'), 'build', '--base-paths', str(REPO),
           '--packages-select', 'closed_chain_sim', '--build-base', str(base / 'build'),
           '--install-base', str(base / 'install')]
    proc = subprocess.run(cmd, cwd=base, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return base / 'install' / 'closed_chain_sim'


def test_ament_index_marker_and_share(installed: Path) -> None:
    assert (installed / 'share/ament_index/resource_index/packages/closed_chain_sim').is_file()
    assert (installed / 'share/closed_chain_sim/package.xml').read_text() == (REPO / 'package.xml').read_text()
    assert (installed / 'share/closed_chain_sim/launch/diamond.launch.py').is_file()
    assert (installed / 'share/closed_chain_sim/config/octopod.yaml').is_file()


def test_executables_where_ros2_run_looks(installed: Path) -> None:
    lib = installed / 'lib' / 'closed_chain_sim'
    assert sorted(p.name for p in lib.iterdir()) == sorted(EXECUTABLES)
    for name in EXECUTABLES:
        assert os.access(lib / name, os.X_OK), name
    env = {**os.environ, 'PYTHONPATH': os.pathsep.join(
        [str(installed / 'lib/python3.11/site-packages'), os.environ.get('PYTHONPATH', '')])}
    proc = subprocess.run([str(lib / 'run_graph'), '--help'], capture_output=True, text=True, env=env,
                          cwd=installed, timeout=60)
    assert proc.returncode == 0 and 'diamond' in proc.stdout


def test_package_metadata_is_ros2_ready() -> None:
    cfg = configparser.ConfigParser()
    cfg.read(REPO / 'setup.cfg')
    assert cfg['develop']['script_dir'] == '$base/lib/closed_chain_sim'
    assert cfg['install']['install_scripts'] == '$base/lib/closed_chain_sim'
    xml = (REPO / 'package.xml').read_text()
    assert '<package format="3">' in xml and '<build_type>ament_python</build_type>' in xml
    ast.parse((REPO / 'launch/diamond.launch.py').read_text())


def test_cores_never_import_rclpy_or_rosbags() -> None:
    code = ('import sys, importlib, pkgutil\n'
            'import closed_chain_sim.core, diamond_ros.core, octopod_ros.core\n'
            'for pkg in (closed_chain_sim.core, diamond_ros.core, octopod_ros.core):\n'
            '    for m in pkgutil.iter_modules(pkg.__path__):\n'
            '        importlib.import_module(f"{pkg.__name__}.{m.name}")\n'
            'bad = sorted(m for m in sys.modules if m.split(".")[0] in ("rclpy", "rosbags"))\n'
            'print(bad)\n')
    proc = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True, cwd=REPO, timeout=120,
                          env={**os.environ, 'PYTHONPATH': str(REPO)})
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == '[]'
