"""Octopod robot description: geometry, mass properties, the numbers the thesis omits, branch flags.

Thesis: Silva Rico (UNAM 2009), Table 2.1 "Geometría del Robot" (§2.2) and the mass properties of
section 3.3.2 (after eq. 3.68); the choices the thesis leaves open are recorded in
docs/decisions/octopod-kinematics-*.md. One job per module:

* :mod:`.names` — joint names, angle indices and the leg topology (the naming interface);
* :mod:`.description` — the frozen, validated :class:`OctopodParams` and its parts, with the
  per-leg arrays ``OctopodParams.geom`` and the inertia-reference conversion;
* :mod:`.thesis_data` — Table 2.1 and section 3.3.2 verbatim, :func:`default_params`;
* :mod:`.yaml_io` — the YAML schema, :func:`params_to_yaml` and :func:`load_params`.

Every public name is re-exported here, so ``from octopod_ros.core.params import ...`` is the one
import callers use.
"""

from .description import (
    BODY_HEIGHT,
    GEOMETRY_FIELDS,
    L_S,
    BodyMass,
    LegArrays,
    LegParams,
    OctopodParams,
    replace,
)
from .names import (
    ACTUATED,
    ACTUATED_INDEX,
    ACTUATED_JOINT_NAMES,
    BODY_FRAMES,
    BODY_NAMES,
    IK_ORDER,
    JOINT_NAMES,
    LEG_MODULE,
    LONG_LEGS,
    MODULE_LEGS,
    N_LEGS,
    N_MODULES,
    THETA2,
    THETA6,
    THETA9,
    THETA12,
    THETA15,
    THETA16,
    THETA17,
    THETA19,
    THETA21,
    check_leg,
    joint_index,
    joint_name,
)
from .thesis_data import default_params, mirror_body6, thesis_legs
from .yaml_io import load_params, params_from_dict, params_to_dict, params_to_yaml

__all__ = [
    'ACTUATED',
    'ACTUATED_INDEX',
    'ACTUATED_JOINT_NAMES',
    'BODY_FRAMES',
    'BODY_HEIGHT',
    'BODY_NAMES',
    'GEOMETRY_FIELDS',
    'IK_ORDER',
    'JOINT_NAMES',
    'LEG_MODULE',
    'LONG_LEGS',
    'L_S',
    'MODULE_LEGS',
    'N_LEGS',
    'N_MODULES',
    'THETA2',
    'THETA6',
    'THETA9',
    'THETA12',
    'THETA15',
    'THETA16',
    'THETA17',
    'THETA19',
    'THETA21',
    'BodyMass',
    'LegArrays',
    'LegParams',
    'OctopodParams',
    'check_leg',
    'default_params',
    'joint_index',
    'joint_name',
    'load_params',
    'mirror_body6',
    'params_from_dict',
    'params_to_dict',
    'params_to_yaml',
    'replace',
    'thesis_legs',
]
