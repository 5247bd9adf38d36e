"""User errors of the recorder, the player and bag_recover: one line naming the parameter or path,
exit code 2, no traceback; an integer ``rate`` is accepted as a float.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import pytest
from helpers.rosutil import subprocess_env

pytestmark = [pytest.mark.slow, pytest.mark.ros]

RECORDER = [sys.executable, '-m', 'closed_chain_sim.runtime.bags.recorder_node', '--ros-args']
PLAYER = [sys.executable, '-m', 'closed_chain_sim.runtime.bags.player_node', '--ros-args']
RECOVER = [sys.executable, '-m', 'closed_chain_sim.runtime.bags.bag_recover']
RECOVER_HINT = (r'recover it with `python -m closed_chain_sim\.runtime\.bags\.bag_recover {path}` '
                r'\(ros2 run closed_chain_sim bag_recover\)')


def _good_bag(path: Path) -> Path:
    from sensor_msgs.msg import JointState

    from closed_chain_sim.runtime.bags.bag_writer import BagWriter

    writer = BagWriter(path)
    writer.add_topic('/js', 'sensor_msgs/msg/JointState')
    for k in range(300):
        msg = JointState(name=['a'], position=[float(k)])
        msg.header.stamp.nanosec = k * 1_000_000
        writer.write('/js', msg, k * 1_000_000)
    writer.close()
    return path


def _make(tmp: Path, what: str) -> Path:
    """Lay out one faulty input under ``tmp``; return the path to give the tool."""
    path = tmp / what
    if what == 'bag':
        return _good_bag(path)
    if what == 'crashed':       # a recording killed: the MCAP file without summary or metadata.yaml
        _good_bag(path)
        (path / 'metadata.yaml').unlink()
        data = (path / 'crashed.mcap').read_bytes()
        (path / 'crashed.mcap').write_bytes(data[:len(data) * 2 // 3])
    elif what == 'truncated':   # metadata.yaml intact, the file cut short
        _good_bag(path)
        data = (path / 'truncated.mcap').read_bytes()
        (path / 'truncated.mcap').write_bytes(data[:len(data) // 2])
    elif what == 'random':      # metadata.yaml intact, the file random bytes
        _good_bag(path)
        (path / 'random.mcap').write_bytes(os.urandom(5000))
    elif what == 'empty':
        path.mkdir()
    elif what == 'file':
        path.write_bytes(os.urandom(3000))
    elif what == 'readonly':    # the parent of the output is read-only (see _readonly)
        path.mkdir()
        return path / 'bag'
    elif what == 'missing_parent':
        return tmp / 'no' / 'such' / 'bag'
    return path


def _readonly(path: Path, cmd: list[str]) -> list[str]:
    """``cmd`` run with ``path`` read-only: a read-only bind mount for root (root ignores modes),
    mode 555 otherwise."""
    if os.geteuid() != 0:
        path.chmod(0o555)
        return cmd
    probe = subprocess.run(['unshare', '-m', 'true'], capture_output=True, check=False)
    if probe.returncode != 0:
        pytest.skip('root without mount namespaces: cannot make a read-only directory')
    script = f'mount --bind {path} {path} && mount -o remount,bind,ro {path} {path} && exec "$@"'
    return ['unshare', '-m', 'sh', '-c', script, 'sh', *cmd]


# (case id, input laid out, command given the path, expected stderr line)
CASES: list[tuple[str, str, Callable[[Path], list[str]], str]] = [
    ('recorder: output holds a bag', 'bag', lambda p: [*RECORDER, '-p', f'output:={p}'],
     r'bag_recorder: error: parameter output: {path}: holds a bag already: not overwriting \(choose another output\)'),
    ('recorder: output holds a crashed bag', 'crashed', lambda p: [*RECORDER, '-p', f'output:={p}'],
     r'bag_recorder: error: parameter output: {path}: holds a half-written bag \(no metadata.yaml: the recording '
     r'was killed\); ' + RECOVER_HINT + '; or choose another output'),
    ('recorder: output is a file', 'file', lambda p: [*RECORDER, '-p', f'output:={p}'],
     r'bag_recorder: error: parameter output: {path}: exists already \(a file\): not overwriting '
     r'\(choose another output\)'),
    ('recorder: output parent is read-only', 'readonly', lambda p: [*RECORDER, '-p', f'output:={p}'],
     r'bag_recorder: error: parameter output: {path}: parent directory {parent} is not writable'),
    ('recorder: output parent is missing', 'missing_parent', lambda p: [*RECORDER, '-p', f'output:={p}'],
     r'bag_recorder: error: parameter output: {path}: parent directory {parent} does not exist'),
    ('recorder: unknown storage', 'missing_parent', lambda _: [*RECORDER, '-p', 'storage:=zip'],
     r"bag_recorder: error: parameter storage = 'zip': expected one of \['mcap', 'sqlite3'\]"),
    ('recorder: chunk span 0', 'missing_parent', lambda _: [*RECORDER, '-p', 'chunk_span:=0'],
     r'bag_recorder: error: parameter chunk_span = 0.0 s: must be > 0'),
    ('player: bag missing', 'nothing', lambda p: [*PLAYER, '-p', f'bag:={p}'],
     r'bag_player: error: parameter bag: {path}: no such bag'),
    ('player: empty directory', 'empty', lambda p: [*PLAYER, '-p', f'bag:={p}'],
     r'bag_player: error: parameter bag: {path}: an empty directory, not a bag'),
    ('player: truncated bag', 'truncated', lambda p: [*PLAYER, '-p', f'bag:={p}'],
     r'bag_player: error: parameter bag: {path}: not a readable bag: File end magic is invalid\.; '
     r'if it was cut short, ' + RECOVER_HINT),
    ('player: random bytes in the bag', 'random', lambda p: [*PLAYER, '-p', f'bag:={p}'],
     r'bag_player: error: parameter bag: {path}: not a readable bag: File magic is invalid\.'),
    ('player: a file of random bytes', 'file', lambda p: [*PLAYER, '-p', f'bag:={p}'],
     r"bag_player: error: parameter bag: {path}: not a readable bag: Unrecognized storage format ''"),
    ('player: half-written bag', 'crashed', lambda p: [*PLAYER, '-p', f'bag:={p}'],
     r'bag_player: error: parameter bag: {path}: holds a half-written bag \(no metadata.yaml: the recording '
     r'was killed\); ' + RECOVER_HINT),
    ('player: negative rate', 'bag', lambda p: [*PLAYER, '-p', f'bag:={p}', '-p', 'rate:=-1'],
     r'bag_player: error: parameter rate = -1.0: must be >= 0'),
    ('player: rate not a number', 'bag', lambda p: [*PLAYER, '-p', f'bag:={p}', '-p', 'rate:=fast'],
     r"bag_player: error: parameter rate = 'fast': expected a number"),
    ('player: topic not in the bag', 'bag', lambda p: [*PLAYER, '-p', f'bag:={p}', '-p', 'topics:=[/nope]'],
     r"bag_player: error: parameter topics: \['/nope'\] not in the bag {path} \(it has \['/js'\]\)"),
    ('recover: no such directory', 'nothing', lambda p: [*RECOVER, str(p)],
     r'bag_recover: error: {path}: no such bag directory'),
    ('recover: random bytes', 'random', lambda p: [*RECOVER, str(p)],
     r'bag_recover: error: {path}: random.mcap is not an MCAP file: nothing to recover'),
]


@pytest.mark.parametrize(('what', 'command', 'expected'), [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_user_error_is_one_line_exit_2(tmp_path: Path, domain_id: int, what: str,
                                       command: Callable[[Path], list[str]], expected: str) -> None:
    path = _make(tmp_path, what)
    before = sorted(p.name for p in tmp_path.rglob('*'))
    cmd = command(path)
    if what == 'readonly':
        cmd = _readonly(path.parent, cmd)
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120, env=subprocess_env(domain_id),
                          cwd=tmp_path, check=False)
    lines = [line for line in proc.stderr.splitlines() if line.strip()]
    assert proc.returncode == 2, proc.stderr
    assert 'Traceback' not in proc.stderr
    assert len(lines) == 1, proc.stderr
    pattern = expected.format(path=re.escape(str(path)), parent=re.escape(str(path.parent)))
    assert re.fullmatch(pattern, lines[0]), lines[0]
    assert sorted(p.name for p in tmp_path.rglob('*')) == before      # nothing on disk was touched


def test_player_accepts_an_integer_rate(tmp_path: Path, domain_id: int) -> None:
    bag = _good_bag(tmp_path / 'bag')
    proc = subprocess.run([*PLAYER, '-p', f'bag:={bag}', '-p', 'rate:=2', '-p', 'wait_for_subscribers:=0'],
                          capture_output=True, text=True, timeout=120, env=subprocess_env(domain_id), check=False)
    assert proc.returncode == 0, proc.stderr
    assert 'Traceback' not in proc.stderr


def test_recover_then_record_again_elsewhere(tmp_path: Path, domain_id: int) -> None:
    """The path the recorder names in its refusal works: bag_recover rebuilds the bag, the player opens it."""
    bag = _make(tmp_path, 'crashed')
    proc = subprocess.run([*RECOVER, str(bag)], capture_output=True, text=True, timeout=120,
                          env=subprocess_env(domain_id), check=False)
    assert proc.returncode == 0, proc.stderr
    assert re.fullmatch(rf'{re.escape(str(bag))}: recovered (\d+) messages \(0\.000 s to 0\.\d+ s; /js: \1\); '
                        'an incomplete tail was dropped', proc.stdout.strip()), proc.stdout
    shutil.copytree(bag, tmp_path / 'copy')  # a plain copy of a recovered bag is a bag
    from closed_chain_sim.runtime.bags.bag_reader import check_bag

    assert check_bag(tmp_path / 'copy') == {'/js': 'sensor_msgs/msg/JointState'}
