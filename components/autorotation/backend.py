"""Array namespaces, so the rotor and inflow math is written once for numpy and casadi.

The physics functions in :mod:`autorotation.rotor` and :mod:`autorotation.inflow` take ``xp`` as
an argument and only use the operations listed in :class:`Numpy`.  ``xp=NUMPY`` evaluates them on
numpy arrays (sections along the last axis, designs or time samples along the leading axes);
``xp=CASADI`` (see :mod:`autorotation.flare`) builds the very same expressions symbolically with
the sections as a casadi column vector.
"""
from __future__ import annotations

import numpy as np


class Numpy:
    """numpy namespace: sections on the last axis."""

    name = "numpy"
    sin = staticmethod(np.sin)
    cos = staticmethod(np.cos)
    arctan2 = staticmethod(np.arctan2)
    sqrt = staticmethod(np.sqrt)
    abs = staticmethod(np.abs)
    maximum = staticmethod(np.maximum)
    minimum = staticmethod(np.minimum)
    where = staticmethod(np.where)

    @staticmethod
    def sum_sections(a):
        """Sum over the blade sections (eqs. 10-11)."""
        return np.sum(a, axis=-1)


NUMPY = Numpy()


class Scalar:
    """Plain-float namespace for one rotor at one instant (the scalar simulation's hot path):
    the same expressions as with numpy, without numpy's per-call overhead on 0-d arrays."""

    name = "scalar"
    import math as _m

    sin = staticmethod(_m.sin)
    cos = staticmethod(_m.cos)
    arctan2 = staticmethod(_m.atan2)
    sqrt = staticmethod(_m.sqrt)
    abs = staticmethod(abs)
    maximum = staticmethod(max)
    minimum = staticmethod(min)

    @staticmethod
    def where(cond, a, b):
        return a if cond else b

    @staticmethod
    def sum_sections(a):  # pragma: no cover - sections are always arrays
        return sum(a)


SCALAR = Scalar()
