"""Parameters and conversions shared by the diamond nodes (the thesis plane -> REP-103 world).

The thesis works in its (x, y) plane with y up; the world frame is x forward, z up, so the
mechanism lies in the world x-z plane: thesis (x, y) -> world (x, 0, y) (docs/decisions.md).
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.runtime.sim_node import ParamSpec
from diamond_ros.core import APPENDIX_B, DiamondParams, SemiEllipse, semi_ellipse, trajectory_set
from diamond_ros.core import validate_trajectory

NS = '/diamond'
TOPICS = {
    'reference': f'{NS}/reference',
    'reference_point': f'{NS}/reference_point',
    'joint_states': f'{NS}/joint_states',
    'joint_kinematics': f'{NS}/joint_kinematics',
    'torque_command': f'{NS}/torque_command',
    'dynamics': f'{NS}/dynamics',
    'measured_pose': f'{NS}/measured_pose',
    'measured_joint_states': f'{NS}/measured_joint_states',
    'tracking_error': f'{NS}/tracking_error',
}

ROBOT_PARAMS = (
    ParamSpec('inertia_about', 'cg', "Tabulated inertias about 'cg' (thesis) or 'pivot' (spec Q8)"),
    ParamSpec('payload_mass', 0.0, 'Payload held at the tool [kg], >= 0 (spec Q10)'),
)
TRAJECTORY_PARAMS = (
    ParamSpec('trajectory_set', 'T2', "Semi-ellipse parameter set: 'T1' (thesis-literal) or 'T2'"),
    ParamSpec('direction', 'right_to_left', "'right_to_left' (case 1) or 'left_to_right' (case 2)"),
    ParamSpec('duration', 3.0, 'Traversal time T [s], > 0'),
)


def robot_params(values: dict[str, Any]) -> DiamondParams:
    """The robot description with the node's overrides (validated by DiamondParams)."""
    return replace(APPENDIX_B, inertia_about=values['inertia_about'],
                   payload_mass=float(values['payload_mass']))


def reference_trajectory(values: dict[str, Any], p: DiamondParams) -> SemiEllipse:
    """The semi-ellipse named by the node parameters, checked against the workspace.

    Raises:
        ParameterError: non-positive duration, unknown set or direction.
        UnreachableError, SingularityError: the trajectory leaves the workspace (time named).
    """
    duration = float(values['duration'])
    if not (np.isfinite(duration) and duration > 0.0):
        msg = f'parameter duration = {duration!r} s: must be > 0'
        raise ParameterError(msg)
    traj = semi_ellipse(replace(trajectory_set(values['trajectory_set']), T=duration), values['direction'])
    validate_trajectory(p, traj)
    return traj


def to_world(q: Any) -> tuple[float, float, float]:
    """Thesis plane (x, y) -> world (x, 0, y) [m]."""
    return float(q[0]), 0.0, float(q[1])
