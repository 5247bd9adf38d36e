"""The settings of every run driven by velocity commands (the goals' and the demo's scripted runs,
``python -m closed_chain_sim.live --robot octopod``; docs/live.md): the baseline drives (the
balance controller follows a planned walk) with the swing legs re-solved at the measured module
poses, the balanced gait's swing pairs and footholds, and the feedforward of the contact QP with a
minimum normal force on every stance foot, so that no stance foot unloads when a phase starts
(docs/decisions/live-driven-no-fall.md), at 50 ticks a second: the graph then needs less CPU than
real time gives it, so a live run paced at rate 1 keeps up (docs/decisions/live-driven-pace.md).
On the sphere (:data:`SPHERE`) the body stands 2 cm lower: module 2 shares module 1's tangent plane
online, so its feet are 27 mm further below it than on the plane and leg 6 leaves its reach in a
crab at h = 0.20 m; and it ticks at 100 Hz: at 50 Hz two of module 2's stance feet lift in a turn
in place (4 feet in contact on 22 ticks of the goals run).
"""

from __future__ import annotations

from closed_chain_sim.spec.run import field_named

from .runspec import OctopodRun

__all__ = ['DRIVEN', 'SPHERE', 'driven_options']

#: the run options of every driven run (module docstring; flat field names of :class:`OctopodRun`)
DRIVEN: dict[str, object] = {
    'graph': 'plant', 'controller': 'closed_loop', 'drive': 'cmdvel',  # the baseline: see OctopodRun.check
    'feedback': 'swing_pose',  # the swing feet land on the planned footholds whatever the body's error
    'gait_style': 'balanced',  # its swing pairs and footholds (the online gait's own swing and timing)
    'force_distribution': 'contact_qp', 'f_min': 10.0,  # every stance foot pushes with >= 10 N
    'rate_hz': 50.0,  # faster than real time on this machine's cores (docs/decisions/live-driven-pace.md)
}
#: the sphere of radius 4 m the driven goals are measured on too, its top at the start (the
#: origin), and a great circle through the start along x on it: the plant's ground and the
#: viewer's surface patch come from a planned walk on the surface (docs/live.md)
SPHERE: dict[str, object] = {'surface': 'sqrt(x**2 + y**2 + (z + 4)**2) - 4',
                             'curve': ('4*sin(gamma/4)', '0', '4*cos(gamma/4) - 4'), 'gamma_f': 3.0,
                             'body_height': 0.18, 'rate_hz': 100.0}


def driven_options() -> tuple[str, ...]:
    """:data:`DRIVEN` as ``run_graph`` options (the live command's)."""
    out: list[str] = []
    for key, value in DRIVEN.items():
        out += [field_named(OctopodRun, key).info.flag, f'{value:g}' if isinstance(value, float) else str(value)]
    return tuple(out)
