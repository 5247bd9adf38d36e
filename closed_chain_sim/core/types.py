"""Array type aliases shared by the cores.

numpy's types cannot carry array shapes, so every function states its shapes in its docstring
(e.g. ``theta (..., 8, 9)``) and uses these aliases for the element type.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

F64 = NDArray[np.float64]
"""Array of float64 (the only float type of the cores)."""
I64 = NDArray[np.int64]
"""Array of int64 (ticks, indices)."""
Bool = NDArray[np.bool_]
"""Array of booleans (masks)."""
