"""Topic names come from one module per robot (no rclpy) and are what the graphs record."""

from __future__ import annotations

import subprocess
import sys

from diamond_ros import topics as diamond_topics
from diamond_ros.graph import DYNAMIC_TOPICS as DIAMOND_RECORDED
from octopod_ros import topics as octopod_topics
from octopod_ros.core import ACTUATED_JOINT_NAMES, JOINT_NAMES
from octopod_ros.graph import BALANCE_TOPICS, FEEDBACK_TOPICS

OCTOPOD_RECORDED = {*FEEDBACK_TOPICS, *BALANCE_TOPICS}  # the plant graphs: baseline + controller, balance


def test_topic_modules_need_no_rclpy() -> None:
    code = ('import sys, diamond_ros.topics, octopod_ros.topics\n'
            'print(sorted(m for m in sys.modules if m.split(".")[0] in ("rclpy", "rosbags")))')
    proc = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True, timeout=60, check=False)
    assert proc.returncode == 0 and proc.stdout.strip() == '[]', proc.stderr


def test_the_graphs_record_every_topic_of_the_robot() -> None:
    assert set(DIAMOND_RECORDED) == {'/clock', *diamond_topics.TOPICS.values()}
    assert set(OCTOPOD_RECORDED) == {'/clock', *octopod_topics.TOPICS.values()}
    assert len(octopod_topics.TOPICS) == 2 + 1 + 1 + 1 + 4 + 1 + 1 + 2 + 1 + 1 + 2 + 5  # + command, plant, visuals,
    # the balance loop (2 twists, the feedback joint states, the controller's dynamics and report)


def test_octopod_leg_names_are_the_cores() -> None:
    assert tuple(dict.fromkeys(n.split('_')[0] for n in JOINT_NAMES)) == octopod_topics.LEG_NAMES
    assert tuple(dict.fromkeys(n.split('_')[0] for n in ACTUATED_JOINT_NAMES)) == octopod_topics.LEG_NAMES


def test_figures_read_the_same_names() -> None:
    from diamond_ros.visuals import figures as diamond_figures
    from octopod_ros.visuals import figures as octopod_figures
    from octopod_ros.visuals import plant_figures

    assert set(diamond_figures.TOPICS) <= set(diamond_topics.TOPICS.values())
    assert set(octopod_figures.TOPICS) <= set(octopod_topics.TOPICS.values())
    assert set(plant_figures.TOPICS) <= set(octopod_topics.TOPICS.values())
