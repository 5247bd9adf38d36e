"""The typed description of a run (plain Python: no rclpy, no rosbags).

- :mod:`.param`: :class:`ParamSpec`, one declaration of a node parameter (or run option), and
  :class:`ParamValues`, a node's validated values read by declaration;
- :mod:`.nodes`: :class:`NodeDecl`, a node declared outside rclpy (name, class, parameters);
- :mod:`.fields`, :mod:`.run`, :mod:`.execution`: a run spec as frozen sections of typed
  fields (:class:`RunSpec`, :class:`Section`, :func:`param`, :func:`option`), and the two
  sections every run has;
- :mod:`.cli`: the command line generated from a spec class; :mod:`.names`: run-name tokens and
  their parse; :mod:`.files`: the spec as YAML beside a bag; :mod:`.sweep`: the grid of a sweep.
"""

from .cli import add_spec_arguments, spec_from_args
from .execution import Execution, Output
from .fields import Section, option, optional, param
from .files import SPEC_FILE, read_spec_file, spec_from_data, spec_text
from .names import Digest, digest, name_token
from .nodes import COMMON_PARAMS, MAX_BATCH, NodeDecl
from .param import ParamSpec, ParamValue, ParamValues, validate_values
from .run import RunSpec, changed, fields_of, flat, with_values
from .sweep import SweepError, grid

__all__ = ['COMMON_PARAMS', 'MAX_BATCH', 'SPEC_FILE', 'Digest', 'Execution', 'NodeDecl', 'Output', 'ParamSpec',
           'ParamValue', 'ParamValues', 'RunSpec', 'Section', 'SweepError', 'add_spec_arguments', 'changed',
           'digest', 'fields_of', 'flat', 'grid', 'name_token', 'option', 'optional', 'param', 'read_spec_file',
           'spec_from_args', 'spec_from_data', 'spec_text', 'validate_values', 'with_values']
