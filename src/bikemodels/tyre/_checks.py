"""Input checks shared by the tyre modules: bad numbers fail loudly, by name."""
from __future__ import annotations

import numpy as np

from ..errors import ParameterError


def finite(name, value):
    """``value`` as a float array; ParameterError naming it if any element is NaN or inf."""
    array = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(array)):
        raise ParameterError(name, "contains NaN or infinite values")
    return array


def positive_scalar(name, value, unit=""):
    """``value`` as a float; ParameterError unless it is finite and > 0."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ParameterError(name, f"must be a number, got {value!r}") from None
    if not (np.isfinite(number) and number > 0.0):
        where = f" ({unit})" if unit else ""
        raise ParameterError(name, f"must be finite and positive{where}, got {value!r}")
    return number
