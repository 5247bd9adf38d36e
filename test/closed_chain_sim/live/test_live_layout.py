"""The live-driving layout: its plots read topics the plant graph records, its Teleop panel drives
the planner's command topic, every panel is placed."""

from __future__ import annotations

import json
import re
from pathlib import Path

from octopod_ros.graph import octopod_graph
from octopod_ros.runspec import OctopodRun
from octopod_ros.topics import CMD_VEL, MARKERS

REPO = Path(__file__).resolve().parents[3]


def test_live_layout_drives_cmd_vel_and_plots_recorded_topics() -> None:
    layout = json.loads((REPO / 'foxglove/octopod_live.json').read_text(encoding='utf-8'))
    panels = layout['configById']
    assert json.dumps(layout['layout']).count('!') == len(panels)  # every panel is placed
    assert list(panels['3D!main']['topics']) == [MARKERS]
    teleop = panels['Teleop!drive']
    assert teleop['topic'] == CMD_VEL
    buttons = {teleop[b]['field']: teleop[b]['value'] for b in ('upButton', 'leftButton')}
    assert buttons == {'linear-x': 0.075, 'angular-z': 0.1}  # the turning command
    recorded = set(octopod_graph(OctopodRun.of(graph='plant', controller='closed_loop')).record_topics)
    plotted = {re.fullmatch(r'(/[a-z0-9_/]+)\..*', p['value']).group(1)  # type: ignore[union-attr]
               for cfg in panels.values() for p in cfg.get('paths', [])}
    assert plotted <= recorded, plotted - recorded
    assert {'/octopod/tracking_error', '/octopod/torque_command'} <= plotted
