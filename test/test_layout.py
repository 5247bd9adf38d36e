"""Package layout as ``ros2 run`` / ``ros2 launch`` find it in a ROS workspace, the package
metadata, and the import boundaries (core/runtime; the shared package names no robot)."""

from __future__ import annotations

import ast
import configparser
import os
import re
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
EXECUTABLES = ('sim_clock', 'bag_recorder', 'bag_player', 'bag_recover', 'run_graph', 'diamond_trajectory',
               'diamond_ik', 'diamond_dynamics', 'diamond_plant', 'diamond_visuals', 'octopod_trajectory',
               'octopod_gait', 'octopod_ik', 'octopod_dynamics', 'octopod_controller', 'octopod_plant',
               'octopod_visuals')
ROBOT_PACKAGES = ('diamond_ros', 'octopod_ros')


def _tracked_copy(dest: Path) -> Path:
    """The tracked files of the repository, as a fresh clone has them (no metadata, no venv, no
    build)."""
    if not (REPO / '.git').exists():
        pytest.skip('not a git checkout')
    files = subprocess.run(['git', 'ls-files'], cwd=REPO, capture_output=True, text=True, check=True).stdout.split()
    for name in files:
        if (REPO / name).is_file():
            (dest / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(REPO / name, dest / name)
    return dest


def _msgs_build_env() -> dict[str, str]:
    """Environment of a colcon build against the PyPI wheels (scripts/setup.sh, DEVELOPERS.md)."""
    venv = Path(sys.prefix)
    env = {k: v for k, v in os.environ.items() if k not in ('PYTHONPATH', 'AMENT_PREFIX_PATH', 'CMAKE_PREFIX_PATH')}
    env.update(PATH=f"{venv / 'bin'}{os.pathsep}{env.get('PATH', '')}", AMENT_PREFIX_PATH=str(venv),
               CMAKE_PREFIX_PATH=str(venv))
    return env


@pytest.fixture(scope='module')
def workspace(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A ROS user's workspace: the repository cloned into ``ws/src/closed_chain_sim``, then the
    README's ``colcon build --base-paths src/closed_chain_sim src/closed_chain_sim/msg_defs``
    (both packages: closed_chain_sim_msgs with ament_cmake, then closed_chain_sim)."""
    ws = tmp_path_factory.mktemp('ws')
    _tracked_copy(ws / 'src' / 'closed_chain_sim')
    cmd = ['colcon', '--log-base', 'log', 'build', '--base-paths', 'src/closed_chain_sim',
           'src/closed_chain_sim/msg_defs', '--cmake-args', f'-DPython3_EXECUTABLE={sys.executable}',
           '-DBUILD_TESTING=OFF']
    proc = subprocess.run(cmd, cwd=ws, capture_output=True, text=True, timeout=600, env=_msgs_build_env(),
                          check=False)
    assert proc.returncode == 0, proc.stdout[-4000:] + proc.stderr[-4000:]
    return ws


@pytest.fixture(scope='module')
def installed(workspace: Path) -> Path:
    """The install space of closed_chain_sim in that workspace."""
    return workspace / 'install' / 'closed_chain_sim'


@pytest.mark.slow
@pytest.mark.ros
def test_workspace_build_finds_both_packages(workspace: Path) -> None:
    for package in ('closed_chain_sim_msgs', 'closed_chain_sim'):
        assert (workspace / 'install' / package / 'share' / package / 'package.xml').is_file(), package
    assert (workspace / 'install' / 'setup.sh').is_file()


@pytest.mark.slow
@pytest.mark.ros
def test_workspace_install_runs_a_graph_on_its_own(workspace: Path, tmp_path: Path) -> None:
    """After ``. install/setup.sh`` (nothing from the source tree on the path): the installed
    run_graph lists the robots (entry points installed) and runs a short graph with the installed
    messages."""
    from helpers.rosutil import next_domain_id

    env = {k: v for k, v in os.environ.items() if k not in ('PYTHONPATH', 'AMENT_PREFIX_PATH')}
    # keep the wheels' libraries (the venv bootstrap already ran), drop the source tree's messages
    env['LD_LIBRARY_PATH'] = os.pathsep.join(p for p in os.environ.get('LD_LIBRARY_PATH', '').split(os.pathsep)
                                             if p and 'closed_chain_sim_msgs' not in p)
    env['ROS_DOMAIN_ID'] = str(next_domain_id())
    script = ('. install/setup.sh && run=install/closed_chain_sim/lib/closed_chain_sim/run_graph && '
              '$run --help && $run diamond --graph kinematics --duration 0.2 --output-dir "$1" && '
              'python -c "import closed_chain_sim, closed_chain_sim_msgs.msg; print(closed_chain_sim.__file__)"')
    proc = subprocess.run(['bash', '-c', script, 'ws', str(tmp_path)], cwd=workspace, env=env,
                          capture_output=True, text=True, timeout=300, check=False)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert 'diamond ' in proc.stdout and 'octopod ' in proc.stdout
    assert 'T2_right_to_left_0.2s: sim 0.200 s (21 ticks)' in proc.stdout
    assert str(workspace / 'install') in proc.stdout.strip().splitlines()[-1]  # not the source tree


@pytest.mark.slow
def test_a_fresh_source_checkout_sees_the_robots_after_the_setup_metadata_step(tmp_path: Path) -> None:
    """A clone has no metadata: run_graph says how to get it (exit 2); after the metadata step of
    scripts/setup.sh (scripts/metadata.sh: `setup.py egg_info`), `run_graph --help` lists both robots."""
    src = _tracked_copy(tmp_path / 'clone')
    msgs = [p for p in os.environ.get('PYTHONPATH', '').split(os.pathsep) if 'closed_chain_sim_msgs' in p]
    env = {**os.environ, 'PYTHONPATH': os.pathsep.join([str(src), *msgs])}  # the clone, not this worktree
    probe = subprocess.run([sys.executable, '-c', 'import importlib.metadata as m; '
                            'print(len(m.entry_points(group="closed_chain_sim.robots")))'], env=env, cwd=src,
                           capture_output=True, text=True, timeout=60, check=False)
    if probe.stdout.strip() == '0':  # no installed copy of the package elsewhere on the path
        before = subprocess.run([sys.executable, '-m', 'closed_chain_sim.runtime.runner', '--help'], env=env,
                                cwd=src, capture_output=True, text=True, timeout=120, check=False)
        assert before.returncode == 2
        assert 'no robot is registered (entry-point group closed_chain_sim.robots)' in before.stderr
        assert 'scripts/setup.sh' in before.stderr
    setup_step = subprocess.run(['bash', 'scripts/metadata.sh'], env={**env, 'PYTHON': sys.executable}, cwd=src,
                                capture_output=True, text=True, timeout=120, check=False)
    assert setup_step.returncode == 0, setup_step.stderr
    assert 'bash scripts/metadata.sh' in (REPO / 'scripts/setup.sh').read_text()  # setup.sh runs that step
    after = subprocess.run([sys.executable, '-m', 'closed_chain_sim.runtime.runner', '--help'], env=env,
                           cwd=src, capture_output=True, text=True, timeout=120, check=False)
    assert after.returncode == 0, after.stderr
    assert 'diamond ' in after.stdout and 'octopod ' in after.stdout


@pytest.mark.slow
def test_ament_index_marker_and_share(installed: Path) -> None:
    assert (installed / 'share/ament_index/resource_index/packages/closed_chain_sim').is_file()
    assert (installed / 'share/closed_chain_sim/package.xml').read_text() == (REPO / 'package.xml').read_text()
    for name in ('launch/diamond.launch.py', 'launch/octopod.launch.py', 'config/octopod.yaml',
                 'config/diamond_params.yaml', 'config/octopod_params.yaml', 'urdf/diamond.urdf',
                 'urdf/octopod.urdf', 'foxglove/diamond.json', 'foxglove/octopod.json'):
        assert (installed / 'share/closed_chain_sim' / name).is_file(), name


@pytest.mark.slow
def test_executables_where_ros2_run_looks(installed: Path) -> None:
    lib = installed / 'lib' / 'closed_chain_sim'
    assert sorted(p.name for p in lib.iterdir()) == sorted(EXECUTABLES)
    for name in EXECUTABLES:
        assert os.access(lib / name, os.X_OK), name
    env = {**os.environ, 'PYTHONPATH': os.pathsep.join(
        [str(installed / 'lib/python3.11/site-packages'), os.environ.get('PYTHONPATH', '')])}
    proc = subprocess.run([str(lib / 'run_graph'), '--help'], capture_output=True, text=True, env=env,
                          cwd=installed, timeout=60, check=False)
    assert proc.returncode == 0 and 'diamond' in proc.stdout


def test_package_metadata_is_ros2_ready() -> None:
    cfg = configparser.ConfigParser()
    cfg.read(REPO / 'setup.cfg')
    assert cfg['develop']['script_dir'] == '$base/lib/closed_chain_sim'
    assert cfg['install']['install_scripts'] == '$base/lib/closed_chain_sim'
    xml = (REPO / 'package.xml').read_text()
    assert '<package format="3">' in xml and '<build_type>ament_python</build_type>' in xml
    for launch_file in ('diamond', 'octopod'):
        ast.parse((REPO / f'launch/{launch_file}.launch.py').read_text())


def test_setup_installs_only_what_exists() -> None:
    """Every data-file glob of setup.py matches a file (no line that points at nothing)."""
    tree = ast.parse((REPO / 'setup.py').read_text())
    patterns = [n.args[0].value for n in ast.walk(tree) if isinstance(n, ast.Call)
                and getattr(n.func, 'id', '') == 'glob' and isinstance(n.args[0], ast.Constant)]
    assert patterns, 'no data_files globs found'
    for pattern in patterns:
        assert list(REPO.glob(pattern)), pattern


def _entry_points(group: str) -> dict[str, str]:
    """``name = target`` lines of an entry-point group in setup.py."""
    tree = ast.parse((REPO / 'setup.py').read_text())
    table = next(n for n in ast.walk(tree) if isinstance(n, ast.Dict)
                 and any(getattr(k, 'value', None) == group for k in n.keys))
    items = next(v for k, v in zip(table.keys, table.values, strict=True) if getattr(k, 'value', None) == group)
    return dict((t.strip() for t in e.value.split('=')) for e in items.elts)


def test_console_scripts_are_named_after_their_nodes() -> None:
    """The launch files start each node by the executable of its node name."""
    import importlib

    scripts = _entry_points('console_scripts')
    assert sorted(scripts) == sorted(EXECUTABLES)
    for name, target in scripts.items():
        module = importlib.import_module(target.split(':')[0])
        if name.startswith(('diamond_', 'octopod_')) or name in ('sim_clock', 'bag_recorder', 'bag_player'):
            names = {getattr(c, 'NODE_NAME', '') for c in vars(module).values()
                     if isinstance(c, type) and c.__module__ == module.__name__}
            assert names - {''} == {name}, f'{target}: node classes named {names}'
    assert _entry_points('closed_chain_sim.robots') == {'diamond': 'diamond_ros.robot:ROBOT',
                                                        'octopod': 'octopod_ros.robot:ROBOT'}


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text())
    out = {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
    out |= {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) and n.module and not n.level}
    return out


def _strings(path: Path) -> list[tuple[int, str]]:
    """String constants that are not docstrings (module paths spelled as text)."""
    tree = ast.parse(path.read_text())
    docs = {id(n.body[0].value) for n in ast.walk(tree)
            if isinstance(n, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef))
            and n.body and isinstance(n.body[0], ast.Expr) and isinstance(n.body[0].value, ast.Constant)}
    return [(n.lineno, n.value) for n in ast.walk(tree)
            if isinstance(n, ast.Constant) and isinstance(n.value, str) and id(n) not in docs]


def test_shared_package_names_no_robot() -> None:
    """No module of closed_chain_sim imports a robot package, or names one in a string (a module
    path for importlib): robots come from the registry (entry points)."""
    modules = sorted((REPO / 'closed_chain_sim').rglob('*.py'))
    assert len(modules) > 20
    for path in modules:
        bad = sorted(m for m in _imports(path) if m.split('.')[0] in ROBOT_PACKAGES)
        assert not bad, f'{path.relative_to(REPO)} imports {bad}'
        named = [(line, text) for line, text in _strings(path) if re.search(r'\b(diamond|octopod)_ros\b', text)]
        assert not named, f'{path.relative_to(REPO)} names a robot package: {named}'


# The Python modules the package imports -> their rosdep keys (rosdistro rosdep/python.yaml).
PYTHON_KEYS = {'numpy': 'python3-numpy', 'scipy': 'python3-scipy', 'sympy': 'python3-sympy',
               'yaml': 'python3-yaml', 'matplotlib': 'python3-matplotlib', 'rosbags': 'python3-rosbags-pip',
               'zstandard': 'python3-zstandard', 'PIL': 'python3-pil', 'mujoco': 'python3-mujoco-pip',
               'imageio': 'python3-imageio'}
# Imported libraries without a rosdep key: installed with pip, as the README's workspace section says
# (module -> pip package name).
PIP_ONLY = {'daqp': 'daqp', 'mcap': 'mcap', 'foxglove': 'foxglove-sdk', 'ruckig': 'ruckig', 'toppra': 'toppra',
            'pyarrow': 'pyarrow', 'tqdm': 'tqdm'}
# Libraries imported only by an optional feature (the sweep's Ray backend), pinned in requirements-test.txt.
OPTIONAL_PIP = {'ray'}
# ROS packages imported only by optional code paths (launch files) or present in every ROS install.
LAUNCH_ONLY = {'launch', 'launch_ros'}
# ROS packages imported only where a full ROS install has them (the visuals nodes' /tf).
OPTIONAL_ROS = {'tf2_msgs'}


def _package_deps(kind: str) -> set[str]:
    root = ET.parse(REPO / 'package.xml').getroot()
    return {e.text.strip() for e in root if e.tag in (kind, 'depend') and e.text}


def test_package_xml_declares_what_the_code_imports() -> None:
    """Every ROS package and third-party module imported by the installed code (and the launch
    files) is an exec_depend of package.xml, under its rosdep key."""
    import importlib.util

    ament = [Path(p) for p in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep) if p]
    folders = ('closed_chain_sim', 'diamond_ros', 'octopod_ros', 'launch')
    sources = [p for d in folders for p in (REPO / d).rglob('*.py')]
    top = {m.split('.')[0] for path in sources for m in _imports(path)}
    ros = {m for m in top if any((a / 'share' / m / 'package.xml').is_file() for a in ament)}
    ros |= top & (LAUNCH_ONLY | OPTIONAL_ROS)
    third = {m for m in top - ros if m in PYTHON_KEYS}
    unknown = {m for m in top - ros - third - set(PIP_ONLY) - OPTIONAL_PIP - {'closed_chain_sim', *ROBOT_PACKAGES}
               if (spec := importlib.util.find_spec(m)) is not None and 'site-packages' in str(spec.origin)}
    assert not unknown, f'imported modules without a rosdep key here: {sorted(unknown)}'
    exec_deps = _package_deps('exec_depend')
    assert ros - exec_deps == set(), sorted(ros - exec_deps)
    assert {PYTHON_KEYS[m] for m in third} - exec_deps == set()
    assert {'closed_chain_sim_msgs', 'rclpy', 'launch', 'launch_ros', 'rcl_interfaces', 'builtin_interfaces',
            'ros2launch'} <= exec_deps
    assert {'python3-pytest', 'python3-hypothesis'} <= _package_deps('test_depend')
    readme = (REPO / 'README.md').read_text()
    for module in set(PIP_ONLY) & top:
        name = PIP_ONLY[module]
        assert re.search(rf'pip install [^\n]*\b{name}==', readme), f'README: pip install {name}'


def test_readme_workspace_commands_name_both_packages() -> None:
    readme = (REPO / 'README.md').read_text()
    assert 'colcon build --base-paths src/closed_chain_sim src/closed_chain_sim/msg_defs' in readme
    assert 'rosdep install --from-paths src/closed_chain_sim src/closed_chain_sim/msg_defs --ignore-src' in readme


def test_cores_never_import_rclpy_or_rosbags() -> None:
    code = ('import sys, importlib, pkgutil\n'
            'import closed_chain_sim.core, diamond_ros.core, octopod_ros.core\n'
            'for pkg in (closed_chain_sim.core, diamond_ros.core, octopod_ros.core):\n'
            '    for m in pkgutil.iter_modules(pkg.__path__):\n'
            '        importlib.import_module(f"{pkg.__name__}.{m.name}")\n'
            'bad = sorted(m for m in sys.modules if m.split(".")[0] in ("rclpy", "rosbags"))\n'
            'print(bad)\n')
    proc = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True, cwd=REPO, timeout=120,
                          env={**os.environ, 'PYTHONPATH': str(REPO)}, check=False)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == '[]'
