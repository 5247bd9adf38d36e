"""Topic names come from one module per robot (no rclpy) and are what the graphs record."""

from __future__ import annotations

import subprocess
import sys

from diamond_ros import topics as diamond_topics
from diamond_ros.graph import CYCLE_TOPICS as DIAMOND_CYCLE
from diamond_ros.graph import DYNAMIC_TOPICS as DIAMOND_RECORDED
from octopod_ros import topics as octopod_topics
from octopod_ros.core import ACTUATED_JOINT_NAMES, JOINT_NAMES
from octopod_ros.graph import BALANCE_TOPICS, FEEDBACK_TOPICS, octopod_graph
from octopod_ros.runspec import OctopodRun

OCTOPOD_RECORDED = {*FEEDBACK_TOPICS, *BALANCE_TOPICS}  # the plant graphs: baseline + controller, balance


def test_topic_modules_need_no_rclpy() -> None:
    code = ('import sys, diamond_ros.topics, octopod_ros.topics\n'
            'print(sorted(m for m in sys.modules if m.split(".")[0] in ("rclpy", "rosbags")))')
    proc = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True, timeout=60, check=False)
    assert proc.returncode == 0 and proc.stdout.strip() == '[]', proc.stderr


def test_the_graphs_record_every_topic_of_the_robot() -> None:
    # the diamond's dynamics graph records all but the plant's applied torque of the cycle mode
    assert set(DIAMOND_RECORDED) | set(DIAMOND_CYCLE) == {'/clock', *diamond_topics.TOPICS.values()}
    assert set(DIAMOND_RECORDED) == {'/clock', *diamond_topics.TOPICS.values()} - {diamond_topics.APPLIED_TORQUE}
    # the planned-walk plant graphs record all but the velocity commands; the cmdvel drive's
    # graph records those (as received and as applied) instead of nothing
    commands = {octopod_topics.CMD_VEL, octopod_topics.BODY_COMMAND}
    assert {'/clock', *octopod_topics.TOPICS.values()} - commands == OCTOPOD_RECORDED
    driven = octopod_graph(OctopodRun.of(graph='plant', drive='cmdvel', controller='closed_loop',
                                         feedback='swing_pose'))
    assert set(driven.record_topics) == {*FEEDBACK_TOPICS, *commands}
    assert set(driven.sporadic_topics) == commands and driven.inputs == {
        octopod_topics.CMD_VEL: ('geometry_msgs/msg/Twist',)}
    replay = octopod_graph(OctopodRun.of(graph='plant', drive='cmdvel', commands='bag', controller='closed_loop',
                                         feedback='swing_pose'))
    assert set(replay.record_topics) == {*FEEDBACK_TOPICS, octopod_topics.BODY_COMMAND}
    assert replay.inputs == {}
    # plan 2 + 1 + 1 + 1, IK and dynamics 4, controller 1, plant 1 + 2 + 1 + 1, visuals 2, commands 2, the
    # balance loop 5 (2 twists, the feedback joint states, the controller's dynamics and report)
    assert len(octopod_topics.TOPICS) == 2 + 1 + 1 + 1 + 4 + 1 + 1 + 2 + 1 + 1 + 2 + 2 + 5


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
