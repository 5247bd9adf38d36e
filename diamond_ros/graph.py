"""The diamond robot's node graphs: a :class:`~diamond_ros.runspec.DiamondRun` -> the graph that runs it.

``kinematics``: clock -> trajectory generator -> IK.
``dynamics``: clock -> trajectory generator -> IK -> dynamics -> plant, open loop or with a
feedback controller in the dynamics node. Both end with the visuals node (``/robot_description``
and one MarkerArray per tick of the IK's joint states, or of the plant's with the torque arrows).
Everything the nodes publish is recorded.

A graph is a chain of :class:`~closed_chain_sim.runtime.graph.robot_graph.GraphNode` entries, each a
node declaration of :mod:`diamond_ros.specs` with the topics it publishes; a new node is one more
entry (its parameters reach it by name from the run spec, its topics are recorded).
"""

from __future__ import annotations

from closed_chain_sim.runtime.graph.graph import GraphSpec
from closed_chain_sim.runtime.graph.robot_graph import GraphNode, assemble, node_values, record_topics, tick_topics

from . import specs, topics
from .runspec import DiamondRun

TRAJECTORY = GraphNode(specs.TRAJECTORY, (topics.REFERENCE, topics.REFERENCE_POINT))
IK = GraphNode(specs.IK, (topics.JOINT_STATES, topics.JOINT_KINEMATICS))
DYNAMICS = GraphNode(specs.DYNAMICS, (topics.TORQUE_COMMAND, topics.DYNAMICS))
PLANT = GraphNode(specs.PLANT, (topics.MEASURED_POSE, topics.MEASURED_JOINT_STATES, topics.MEASURED_POINT,
                                topics.TRACKING_ERROR))
DRAWN = ((topics.MARKERS,), (topics.ROBOT_DESCRIPTION,))
VISUALS_IK = GraphNode(specs.VISUALS, *DRAWN, {'source': 'reference', 'torques': False})  # the IK's joint states
VISUALS_PLANT = GraphNode(specs.VISUALS, *DRAWN, {'source': 'measured', 'torques': True})  # the plant's, with torques

CHAINS = {'kinematics': (TRAJECTORY, IK, VISUALS_IK), 'dynamics': (TRAJECTORY, IK, DYNAMICS, PLANT, VISUALS_PLANT)}
LOCKSTEP = {'kinematics': (topics.JOINT_STATES,), 'dynamics': (topics.JOINT_STATES, topics.MEASURED_JOINT_STATES)}
KINEMATIC_TOPICS = record_topics(CHAINS['kinematics'])
DYNAMIC_TOPICS = record_topics(CHAINS['dynamics'])
#: the recorded topics with one message per tick (all but ``/robot_description``)
KINEMATIC_TICK_TOPICS = tick_topics(CHAINS['kinematics'])
DYNAMIC_TICK_TOPICS = tick_topics(CHAINS['dynamics'])


def diamond_graph(run: DiamondRun | None = None) -> GraphSpec:
    """The graph of ``run`` (default: T2 right to left, open loop), named
    :meth:`~diamond_ros.runspec.DiamondRun.run_name`: every node gets the run's values of the
    parameters it declares; the dynamics node the gains (the controller's defaults unless
    given), the plant the torque hold of the loop (interpolated for the thesis' open-loop
    replay, held with feedback)."""
    run = run or DiamondRun()
    kind = run.graph.graph
    values = node_values(run)
    if kind == 'dynamics':
        kp, kd = run.controller.gains()
        values.update(kp=kp, kd=kd, torque_hold='linear' if run.controller.controller == 'none' else 'zoh')
    return assemble(run.run_name(), CHAINS[kind], values, rate_hz=run.graph.rate_hz, duration=run.plan.duration,
                    lockstep_topics=LOCKSTEP[kind])
