"""Body trajectories of modules 1 and 2 along a curve on a surface (Silva Rico 2009, ch. IV).

One job per module:

* :mod:`.description` — :class:`BodyPathParams`, the inputs of a body path;
* :mod:`.build` — :func:`build_body_path`: sympy derivatives, the arc-length table, input checks;
* :mod:`.body_path` — :class:`BodyPath`: the CG path, γ(s), modules 1 and 2 at any time;
* :mod:`.motion` — the :class:`ModuleMotion` / :class:`BodyMotion` records and their checks;
* :mod:`.moving_frame` — derivatives of unit vectors, cross products and frames in closed form.

Every public name is re-exported here (``from octopod_ros.core.planning.path import ...``).
"""

from .body_path import BodyPath
from .build import MAX_BACK_PANELS, MAX_BACK_SPAN, build_body_path
from .description import BodyPathParams
from .motion import BodyMotion, ModuleMotion, check_motion_finite

__all__ = [
    'MAX_BACK_PANELS',
    'MAX_BACK_SPAN',
    'BodyMotion',
    'BodyPath',
    'BodyPathParams',
    'ModuleMotion',
    'build_body_path',
    'check_motion_finite',
]
