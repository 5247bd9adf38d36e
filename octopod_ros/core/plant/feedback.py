"""The drives' body-pose feedback (``swing_pose``): re-exported from :mod:`octopod_ros.core.control.swing`.

The law lives with the balance controller, which uses it for its swing legs; the plant graph's
``feedback = 'swing_pose'`` controller node imports it from here.
"""

from ..control.swing import FEEDBACKS, SwingTargets, swing_pose_targets

__all__ = ['FEEDBACKS', 'SwingTargets', 'swing_pose_targets']
