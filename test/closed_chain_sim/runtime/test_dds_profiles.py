"""The suite's Fast DDS profiles (docs/decisions/reliability-dds-history-memory.md): Fast DDS reads
them without an error, a user's own profile variables are kept, they name every robot's marker
topic, and a transient-local writer on such a topic, whose samples vary in size, holds the memory
of the samples it keeps, not of its largest sample in every slot of its history (rmw_fastrtps's
PREALLOCATED_WITH_REALLOC, measured beside).

The writer runs in a child process of its own (this file run as a script): Fast DDS reads its
profiles once per process, at the first participant.
"""

from __future__ import annotations

import os
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from closed_chain_sim.runtime.nodes import env
from diamond_ros import topics as diamond_topics
from octopod_ros import topics as octopod_topics

DEPTH = 200          # the writer's transient-local history (the graph's is 1000)
SMALL, BIG = 1_000, 200_000  # [bytes] of the samples: one BIG every PERIOD-th
PERIOD = 7           # prime to DEPTH and DEPTH + 1: the big sample visits every slot of the pool
WARM, MORE = 2 * (DEPTH + 1), 2_000  # publishes before the first RSS reading, and after it


def _rss_mb() -> float:
    return int(Path('/proc/self/statm').read_text().split()[1]) * os.sysconf('SC_PAGE_SIZE') / 1e6


def _publish() -> None:
    """Child: WARM + MORE samples on a transient-local topic without subscribers; prints the RSS growth
    [MB] over the last MORE."""
    env.ensure_local_dds()  # as every entry point of the suite
    import rclpy
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
    from std_msgs.msg import UInt8MultiArray

    rclpy.init()
    node = rclpy.create_node('dds_profile_probe')
    qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=DEPTH, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
    pub = node.create_publisher(UInt8MultiArray, diamond_topics.MARKERS, qos)  # a topic the profiles name
    small, big = UInt8MultiArray(data=bytes(SMALL)), UInt8MultiArray(data=bytes(BIG))
    rss0 = 0.0
    for k in range(WARM + MORE):
        if k == WARM:
            rss0 = _rss_mb()
        pub.publish(big if k % PERIOD == 0 else small)
    print(f'growth {_rss_mb() - rss0:.2f}')
    node.destroy_node()
    rclpy.shutdown()


def _growth(domain_id: int, **variables: str) -> tuple[float, str]:
    """The child's RSS growth [MB] and its stderr, with ``variables`` set (the suite's unless one of
    :data:`env.PROFILE_VARIABLES` is given)."""
    child_env = {k: v for k, v in os.environ.items() if k not in env.PROFILE_VARIABLES}
    child_env.update(variables, ROS_DOMAIN_ID=str(domain_id))
    proc = subprocess.run([sys.executable, __file__], env=child_env, capture_output=True, text=True, timeout=120,
                          check=False)
    assert proc.returncode == 0, proc.stderr[-2000:]
    return float(proc.stdout.split()[-1]), proc.stderr


def test_the_profiles_are_set_unless_the_user_set_their_own(monkeypatch: pytest.MonkeyPatch) -> None:
    for name in env.PROFILE_VARIABLES:
        monkeypatch.delenv(name, raising=False)
    env.ensure_dds_profiles()
    assert os.environ['FASTRTPS_DEFAULT_PROFILES_FILE'] == str(env.FASTDDS_PROFILES)
    assert os.environ['RMW_FASTRTPS_USE_QOS_FROM_XML'] == '1'
    assert env.FASTDDS_PROFILES.is_file()
    for name in env.PROFILE_VARIABLES:
        for other in env.PROFILE_VARIABLES:
            monkeypatch.delenv(other, raising=False)
        monkeypatch.setenv(name, 'mine')
        env.ensure_dds_profiles()
        assert {k: os.environ.get(k) for k in env.PROFILE_VARIABLES} == {
            k: ('mine' if k == name else None) for k in env.PROFILE_VARIABLES}


def test_the_profiles_make_the_marker_topics_dynamic_and_leave_the_others_to_rmw_fastrtps() -> None:
    ns = {'dds': 'http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles'}
    root = ET.parse(env.FASTDDS_PROFILES).getroot()
    for kind in ('data_writer', 'data_reader'):
        policies = {p.get('profile_name'): (p.get('is_default_profile'),
                                            p.findtext('dds:historyMemoryPolicy', None, ns))
                    for p in root.iterfind(f'dds:profiles/dds:{kind}', ns)}
        default = [policy for flag, policy in policies.values() if flag == 'true']
        assert default == ['PREALLOCATED_WITH_REALLOC'], policies
        named = {name: policy for name, (flag, policy) in policies.items() if flag != 'true'}
        assert named == {diamond_topics.MARKERS: 'DYNAMIC', octopod_topics.MARKERS: 'DYNAMIC'}, policies


def test_a_writer_keeps_the_memory_of_its_samples_not_of_its_largest_in_every_slot(domain_id: int) -> None:
    suite, errors = _growth(domain_id)
    assert 'XMLPARSER' not in errors and 'Error' not in errors, errors  # Fast DDS took the profiles as they are
    rmw_default, _ = _growth(domain_id, RMW_FASTRTPS_USE_QOS_FROM_XML='0')
    # rmw_fastrtps's pool: every slot not yet holding a big sample grows to BIG (~ DEPTH * (1 - 1/PERIOD) * BIG)
    assert rmw_default > 0.5 * DEPTH * (1 - 1 / PERIOD) * BIG / 1e6, rmw_default
    # the suite's: the kept samples only (~ DEPTH / PERIOD big ones, already there after the warm-up)
    assert suite < 0.1 * rmw_default, (suite, rmw_default)


if __name__ == '__main__':
    _publish()
