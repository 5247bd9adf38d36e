"""The Foxglove layouts open the recorded topics, and each plot line is what its label says."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from diamond_ros.core import ACTUATED_JOINT_NAMES as DIAMOND_ACTUATED
from diamond_ros.core import JOINT_NAMES as DIAMOND_JOINTS
from diamond_ros.graph import diamond_graph
from diamond_ros.runspec import DiamondRun
from octopod_ros.core import ACTUATED_JOINT_NAMES, JOINT_NAMES
from octopod_ros.graph import octopod_graph

REPO = Path(__file__).resolve().parents[1]
NAMES = {'joint_states.position': (JOINT_NAMES, DIAMOND_JOINTS), 'torque_command.effort': (ACTUATED_JOINT_NAMES,
                                                                                           DIAMOND_ACTUATED)}


@pytest.mark.parametrize(('robot', 'graph'), [('octopod', octopod_graph()),
                                             ('diamond', diamond_graph(DiamondRun.of(controller='pd')))])
def test_layout_matches_the_graph(robot: str, graph: object) -> None:
    layout = json.loads((REPO / f'foxglove/{robot}.json').read_text(encoding='utf-8'))
    three_d = layout['configById']['3D!main']
    assert three_d['followTf'] == 'world' and list(three_d['topics']) == [f'/{robot}/markers']
    panels = set(layout['configById'])
    assert json.dumps(layout['layout']).count('!') == len(panels)          # every panel is placed
    recorded = set(graph.record_topics)                                   # type: ignore[attr-defined]
    assert f'/{robot}/markers' in recorded
    for pid, cfg in layout['configById'].items():
        for path in cfg.get('paths', []):
            parts = re.fullmatch(r'(/[a-z0-9_/]+)\.(.*)', path['value'])
            assert parts is not None, path
            topic, field = parts.groups()
            assert topic in recorded, (pid, topic)
            m = re.match(r'(joint_states\.position|torque_command\.effort)\[(\d+)\]', f'{topic.split("/")[-1]}.{field}')
            if m:
                names = NAMES[m.group(1)][robot == 'diamond']
                name = names[int(m.group(2))]
                leg_ok = robot == 'diamond' or name.split('_')[0] in path['label']
                assert name.split('_')[-1] in path['label'] and leg_ok
