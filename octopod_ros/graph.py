"""The octopod's node graphs: an :class:`~octopod_ros.runspec.OctopodRun` -> the graph that runs it.

``kinematics``: clock -> trajectory generator + gait scheduler -> IK.
``dynamics``: the same -> dynamics (static or dynamic Newton–Euler; minimum-norm torques, or the
contact QP with ``force_distribution='contact_qp'``).
``plant``: by default (``controller='balance'``) clock -> trajectory + gait -> IK -> the balance
controller node <-> the MuJoCo plant: the plant publishes its state before each tick's command,
the controller answers with the drives' whole command (no dynamics node: the controller solves the
Newton–Euler system at the measured state; docs/octopod-balance.md). The other drive modes
(:data:`~octopod_ros.runspec.CONTROLLERS`: the baseline feedforward + joint PD, PD only,
feedforward only) run ... -> dynamics -> the plant; with ``feedback='swing_pose'`` a controller
node between the plan and the plant closes the loop on the measured module poses.
All end with the visuals node (``/robot_description``, one MarkerArray per tick, the foot forces
in the dynamics and plant graphs), which draws the plan in the kinematics and dynamics graphs and
the plant's measured state in the plant graphs (``visuals_source`` chooses the other). Everything
the nodes publish is recorded, with ``/clock``.

A graph is a chain of :class:`~closed_chain_sim.runtime.graph.robot_graph.GraphNode` entries, each a
node declaration of :mod:`octopod_ros.specs` with the topics it publishes; a new node is one more
entry (its parameters reach it by name from the run spec, its topics are recorded).
"""

from __future__ import annotations

from dataclasses import replace

from closed_chain_sim.runtime.graph.graph import GraphSpec
from closed_chain_sim.runtime.graph.robot_graph import GraphNode, assemble, node_values, record_topics, tick_topics
from closed_chain_sim.spec.param import ParamValue

from . import specs, topics
from .runspec import CONTROLLERS, OctopodRun

TRAJECTORY = GraphNode(specs.TRAJECTORY, (topics.MODULE_POSE['module1'], topics.MODULE_POSE['module2'],
                                          topics.MODULE_REFERENCES))
GAIT = GraphNode(specs.GAIT, (topics.GAIT_PHASE, topics.FOOT_TARGETS))
# the cmdvel drive: one node plans the modules and the gait online from /octopod/cmd_vel (an input
# from outside the graph, recorded as received) and publishes the commands as applied
TRAJECTORY_CMDVEL = GraphNode(specs.TRAJECTORY_CMDVEL, (*TRAJECTORY.publishes, *GAIT.publishes),
                              sporadic=(topics.BODY_COMMAND, topics.CMD_VEL))
# ... replaying a recorded command stream (parameter commands): no /octopod/cmd_vel
TRAJECTORY_REPLAY = replace(TRAJECTORY_CMDVEL, sporadic=(topics.BODY_COMMAND,))
IK = GraphNode(specs.IK, (topics.JOINT_STATES, topics.JOINT_KINEMATICS))
DYNAMICS = GraphNode(specs.DYNAMICS, (topics.TORQUE_COMMAND, topics.DYNAMICS))
DRAWN = ((topics.MARKERS,), (topics.ROBOT_DESCRIPTION,))
VISUALS_IK = GraphNode(specs.VISUALS, *DRAWN, {'forces': False})
VISUALS_DYNAMICS = GraphNode(specs.VISUALS, *DRAWN, {'forces': True})  # with the foot forces F07
VISUALS_PLANT = GraphNode(specs.VISUALS, *DRAWN, {'forces': True, 'source': 'measured'})  # what the plant did
CONTROLLER = GraphNode(specs.CONTROLLER, (topics.JOINT_COMMAND,))
PLANT = GraphNode(specs.PLANT, (topics.MEASURED_JOINT_STATES, *topics.MEASURED_POSE_TOPICS, topics.CONTACTS,
                                topics.TRACKING_ERROR))
# the balance controller's loop: the plant's whole state before each command, the controller's answer
BALANCE_CONTROLLER = GraphNode(specs.CONTROLLER, (topics.JOINT_COMMAND, topics.CONTROL_DYNAMICS,
                                                  topics.CONTROL_REPORT), fixed={'law': 'balance'})
BALANCE_PLANT = GraphNode(specs.PLANT, (*PLANT.publishes, *topics.MEASURED_TWIST_TOPICS, topics.FEEDBACK_JOINT_STATES),
                          fixed={'drive_targets': 'controller'})

CHAINS = {'kinematics': (TRAJECTORY, GAIT, IK, VISUALS_IK),
          'dynamics': (TRAJECTORY, GAIT, IK, DYNAMICS, VISUALS_DYNAMICS),
          'plant': (TRAJECTORY, GAIT, IK, DYNAMICS, PLANT, VISUALS_PLANT)}
FEEDBACK_CHAIN = (TRAJECTORY, GAIT, IK, DYNAMICS, CONTROLLER, PLANT, VISUALS_PLANT)
BALANCE_CHAIN = (TRAJECTORY, GAIT, IK, BALANCE_CONTROLLER, BALANCE_PLANT, VISUALS_PLANT)
# the plant's tracking error of tick k is its last output of that tick (its measured pose of
# tick k + 1 is published earlier, so it cannot gate)
LOCKSTEP = {'kinematics': (topics.JOINT_STATES, topics.JOINT_KINEMATICS),
            'dynamics': (topics.TORQUE_COMMAND, topics.DYNAMICS),
            'plant': (topics.TRACKING_ERROR,)}
KINEMATIC_TOPICS = record_topics(CHAINS['kinematics'])
DYNAMIC_TOPICS = record_topics(CHAINS['dynamics'])
#: the recorded topics with one message per tick (all but ``/robot_description``)
KINEMATIC_TICK_TOPICS = tick_topics(CHAINS['kinematics'])
DYNAMIC_TICK_TOPICS = tick_topics(CHAINS['dynamics'])
PLANT_TOPICS = record_topics(CHAINS['plant'])
FEEDBACK_TOPICS = record_topics(FEEDBACK_CHAIN)
#: the inputs a cmdvel graph takes from outside (topic -> accepted types), e.g. from a live viewer
CMDVEL_INPUTS: dict[str, tuple[str, ...]] = {topics.CMD_VEL: ('geometry_msgs/msg/Twist',)}
CMDVEL_STAMPED_INPUTS: dict[str, tuple[str, ...]] = {topics.CMD_VEL: ('geometry_msgs/msg/TwistStamped',)}


def cmdvel_chain(chain: tuple[GraphNode, ...], replay: bool) -> tuple[GraphNode, ...]:
    """``chain`` driven by velocity commands: the cmdvel trajectory node instead of the trajectory
    and gait nodes (``replay``: of a recorded command stream); the visuals node keeps its default
    walk for its static path patch."""
    first = TRAJECTORY_REPLAY if replay else TRAJECTORY_CMDVEL
    out = (first, *(n for n in chain if n not in (TRAJECTORY, GAIT)))
    visuals = out[-1]
    return (*out[:-1], replace(visuals, fixed={**visuals.fixed, 'duration': specs.DURATION.default}))
BALANCE_TOPICS = record_topics(BALANCE_CHAIN)


def octopod_graph(run: OctopodRun | None = None) -> GraphSpec:
    """The graph of ``run`` (default: the thesis walk, dynamics graph), named
    :meth:`~octopod_ros.runspec.OctopodRun.run_name`: every node gets the run's values of the
    parameters it declares and the run's gait style; the plant also the values of the drive mode
    and its gains, and the targets of the controller node with a feedback."""
    run = run or OctopodRun()
    kind, ctrl = run.graph.graph, run.controller
    values: dict[str, ParamValue] = node_values(run)
    values['gait_style'] = run.plan.style(run.balanced)
    chain = CHAINS[kind]
    if kind == 'plant':
        kp, kd = run.plant.gains(ctrl.controller)
        values.update(kp=kp, kd=kd)
        values.update(CONTROLLERS[ctrl.controller])
        if run.balanced:
            chain = BALANCE_CHAIN
        elif ctrl.feedback != 'none':
            values.update(drive_targets='joint_command', feedback=ctrl.feedback)
            chain = FEEDBACK_CHAIN
    source = run.visuals.visuals_source
    if source and source != ('measured' if kind == 'plant' else 'plan'):
        visuals = chain[-1]
        chain = (*chain[:-1], replace(visuals, fixed={**visuals.fixed, 'source': source}))
    inputs: dict[str, tuple[str, ...]] = {}
    if run.drive.drive == 'cmdvel':
        replay = bool(run.drive.commands)
        chain = cmdvel_chain(chain, replay)
        if not replay:
            inputs = CMDVEL_STAMPED_INPUTS if run.drive.twist_stamped else CMDVEL_INPUTS
    return replace(assemble(run.run_name(), chain, values, rate_hz=run.plan.rate_hz, duration=run.simulated,
                            lockstep_topics=LOCKSTEP[kind]), inputs=inputs)
