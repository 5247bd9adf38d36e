"""The visuals nodes in the robots' chains: one entry each, the description latched, the drawn
inputs fixed per chain, and what the graphs record and wait for."""

from __future__ import annotations

import pytest

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.runtime.graph.robot_graph import GraphNode, latched_topics, record_topics, tick_topics
from diamond_ros import specs as diamond_specs
from diamond_ros import topics as diamond_topics
from diamond_ros.graph import CHAINS as DIAMOND_CHAINS
from diamond_ros.graph import diamond_graph
from diamond_ros.runspec import DiamondRun
from octopod_ros import topics as octopod_topics
from octopod_ros.graph import octopod_graph
from octopod_ros.runspec import OctopodRun


def _visuals(graph: object) -> dict[str, object]:
    (spec,) = (n for n in graph.nodes if 'visuals' in n.factory)  # type: ignore[attr-defined]
    return dict(spec.parameters)


def test_each_chain_draws_its_own_inputs() -> None:
    assert _visuals(diamond_graph(DiamondRun.of(graph='kinematics'))) == {
        'inertia_about': 'cg', 'payload_mass': 0.0, 'trajectory_set': 'T2', 'direction': 'right_to_left',
        'duration': 3.0, 'source': 'reference', 'torques': False}  # the run's values it declares, then its own
    assert _visuals(diamond_graph(DiamondRun.of(controller='pd')))['source'] == 'measured'
    assert _visuals(diamond_graph(DiamondRun.of(controller='pd')))['torques'] is True
    assert _visuals(octopod_graph(OctopodRun.of(duration=2.0, graph='kinematics')))['forces'] is False
    surface = _visuals(octopod_graph(OctopodRun.of(duration=2.0, surface='z - 0.1')))['surface']
    assert surface == 'z - 0.1'  # run values reach it
    assert _visuals(octopod_graph(OctopodRun.of(duration=2.0)))['forces'] is True


@pytest.mark.parametrize(('graph', 'markers'), [(diamond_graph(), diamond_topics.MARKERS),
                                                (octopod_graph(OctopodRun.of(duration=2.0)), octopod_topics.MARKERS)])
def test_markers_recorded_and_description_latched(graph: object, markers: str) -> None:
    assert markers in graph.record_topics and '/robot_description' in graph.record_topics  # type: ignore[attr-defined]
    assert graph.latched_topics == ('/robot_description',)  # type: ignore[attr-defined]
    assert markers not in graph.lockstep_topics  # type: ignore[attr-defined]  # drawn beside the chain


def test_latched_and_tick_topics_of_a_chain() -> None:
    chain = DIAMOND_CHAINS['kinematics']
    assert record_topics(chain)[-2:] == (diamond_topics.MARKERS, diamond_topics.ROBOT_DESCRIPTION)
    assert latched_topics(chain) == (diamond_topics.ROBOT_DESCRIPTION,)
    assert tick_topics(chain) == record_topics(chain)[:-1]
    assert hash(chain[-1]) == hash(GraphNode(chain[-1].decl, chain[-1].publishes, chain[-1].latched))


def test_a_fixed_value_the_node_does_not_declare_is_refused() -> None:
    with pytest.raises(ParameterError, match=r"diamond_visuals: fixed parameter\(s\) \['colour'\] not declared; "
                                             r"valid: \[.*'source'.*\]"):
        GraphNode(diamond_specs.VISUALS, (), (), {'colour': 'red'})
