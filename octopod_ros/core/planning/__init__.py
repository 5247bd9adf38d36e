"""Octopod motion planning (Silva Rico 2009, chapter IV and Appendix B; the gait of chapter II).

expressions (user formulas parsed without executing code) → surface F(x, y, z) = 0 and curve r(γ)
→ path (body trajectories of modules 1 and 2) → gait (contact table, footholds, swings) → plan
(the whole walk sampled on integer-ns ticks, ready for the batch kinematics).

Online (docs/live.md): commands (body twists) → a jerk-limited profile → module 1 integrated on
F = 0 → module 2 on the trail walked so far → the online wave gait, tick by tick.
"""

from .commands import BodyCommand, CommandLimits
from .curve import Curve, circle, helix, line, on_height_field
from .expressions import compile_expression, parse_expression
from .gait import WAVE_ORDER, FootMotion, GaitParams, GaitSchedule, SwingEvent, feet_motion, schedule, wave_contact
from .online import OnlineConfig, OnlinePlan, OnlinePlanner, OnlineSample, plan_online
from .online_gait import OnlineGaitParams
from .path import BodyMotion, BodyPath, BodyPathParams, ModuleMotion, build_body_path
from .plan import Plan, PlanSample, WalkConfig, plan_walk
from .styles import GAIT_STYLES, GaitStyle, gait_style
from .surface import Surface, cylinder, paraboloid, plane, sinusoidal_terrain, tilted_plane
from .timing import TIME_LAWS, BodyTiming

__all__ = [
    'GAIT_STYLES',
    'TIME_LAWS',
    'WAVE_ORDER',
    'BodyCommand',
    'BodyMotion',
    'BodyPath',
    'BodyPathParams',
    'BodyTiming',
    'CommandLimits',
    'Curve',
    'FootMotion',
    'GaitParams',
    'GaitSchedule',
    'GaitStyle',
    'ModuleMotion',
    'OnlineConfig',
    'OnlineGaitParams',
    'OnlinePlan',
    'OnlinePlanner',
    'OnlineSample',
    'Plan',
    'PlanSample',
    'Surface',
    'SwingEvent',
    'WalkConfig',
    'build_body_path',
    'circle',
    'compile_expression',
    'cylinder',
    'feet_motion',
    'gait_style',
    'helix',
    'line',
    'on_height_field',
    'paraboloid',
    'parse_expression',
    'plan_online',
    'plan_walk',
    'plane',
    'schedule',
    'sinusoidal_terrain',
    'tilted_plane',
    'wave_contact',
]
