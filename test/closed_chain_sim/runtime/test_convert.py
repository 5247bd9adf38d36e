"""rclpy <-> rosbags conversion: CDR from field values equals what rclpy itself decodes."""

from __future__ import annotations

import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message

from closed_chain_sim.runtime.wire.convert import from_bag_message, serialize, to_bag_message, typename_of
from closed_chain_sim.runtime.wire.typestore import suite_typestore


def sample_messages() -> list[object]:
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
    from geometry_msgs.msg import PoseStamped
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import JointState

    from closed_chain_sim_msgs.msg import (
        BodyReferences,
        DynamicsResult,
        FootTargets,
        GaitPhase,
        JointKinematics,
        ReferencePoint,
    )

    rng = np.random.default_rng(7)
    js = JointState(name=['theta2', 'theta3'], position=rng.normal(size=2).tolist(),
                    velocity=rng.normal(size=2).tolist(), effort=[])
    js.header.stamp.sec, js.header.stamp.nanosec, js.header.frame_id = 3, 10_000_000, 'world'
    pose = PoseStamped()
    pose.pose.position.x, pose.pose.orientation.w = 0.25, 1.0
    ref = ReferencePoint(s=0.5, s_dot=-1.25, s_ddot=3.0, trajectory='T2_right_to_left')
    ref.acceleration.angular.z = -2.0
    dyn = DynamicsResult(joint_name=['theta2', 'theta4'], effort=[-0.25, 0.23],
                         reaction_name=['F12'], reaction_force=[1.0, 2.0, 3.0],
                         reaction_moment=[-1.0, 0.0, 0.0], mass_matrix=[1.0, 0.1, 0.1, 2.0],
                         residual=1e-12)
    gait = GaitPhase(step_index=7, leg_name=['leg1', 'leg2'], stance=[True, False],
                     swing_progress=[0.0, 0.4])
    kin = JointKinematics(name=['a'], position=[1.0], velocity=[2.0], acceleration=[3.0])
    bodies = BodyReferences(body_name=['module1'], position=[1.0, 2.0, 3.0], orientation=[0.0, 0.0, 0.0, 1.0],
                            linear_velocity=[0.5, 0.0, 0.0], angular_velocity=[0.0, 0.0, 0.25],
                            linear_acceleration=[], angular_acceleration=[-1.0, 0.0, 0.0], s=0.5,
                            trajectory='line_z')
    feet = FootTargets(leg_name=['leg1', 'leg2'], position=rng.normal(size=6).tolist(),
                       velocity=rng.normal(size=6).tolist(), acceleration=rng.normal(size=6).tolist())
    diag = DiagnosticArray(status=[DiagnosticStatus(level=DiagnosticStatus.ERROR, name='n', message='m',
                                                    values=[KeyValue(key='k', value='v')])])
    clock = Clock()
    clock.clock.sec = 12
    empty = JointState()  # empty sequences: the case where rclpy's own bytes carry junk
    return [js, pose, ref, dyn, gait, kin, bodies, feet, diag, clock, empty]


@pytest.mark.parametrize('msg', sample_messages(), ids=lambda m: type(m).__name__)
def test_cdr_from_field_values_decodes_in_rclpy_to_the_same_message(msg: object) -> None:
    store = suite_typestore()
    data = serialize(store, msg)
    assert deserialize_message(data, type(msg)) == msg          # rclpy (rosidl) decodes our bytes
    back = from_bag_message(store, store.deserialize_cdr(data, typename_of(msg)), typename_of(msg))
    assert back == msg                                           # and the round trip is exact


def _has_empty_sequence(msg: object) -> bool:
    return any((isinstance(v, (list, tuple)) and len(v) == 0) or (hasattr(v, 'typecode') and len(v) == 0)
               for v in (getattr(msg, f) for f in msg.get_fields_and_field_types()))


@pytest.mark.parametrize('msg', [m for m in sample_messages() if not _has_empty_sequence(m)],
                         ids=lambda m: type(m).__name__)
def test_rosbags_decodes_rclpy_serialised_bytes_to_the_same_fields(msg: object) -> None:
    store = suite_typestore()
    name = typename_of(msg)
    decoded = store.deserialize_cdr(serialize_message(msg), name)
    assert from_bag_message(store, decoded, name) == msg
    assert to_bag_message(store, msg).__msgtype__ == name


def test_rclpy_bytes_with_empty_sequences_carry_junk_that_rosbags_rejects() -> None:
    """The pitfall of DEVELOPERS.md "Pitfalls" (the recorder checks each topic's first message): keep it pinned."""
    from rosbags.serde import SerdeError
    from sensor_msgs.msg import JointState

    store = suite_typestore()
    msg = JointState(name=['theta2'], position=[1.0], velocity=[], effort=[])
    ours = serialize(store, msg)
    theirs = serialize_message(msg)
    assert deserialize_message(ours, JointState) == msg
    if len(theirs) != len(ours):  # the wheels in use append junk: rosbags must refuse it
        assert len(theirs) > len(ours)
        with pytest.raises(SerdeError, match='size mismatch'):
            store.deserialize_cdr(theirs, 'sensor_msgs/msg/JointState')
