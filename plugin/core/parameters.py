"""Checks of the numeric parameters every algorithm shares (K, TIME_LIMIT), with clear errors:
whole numbers of any numeric type are taken, anything else is an InputError."""
import math

import numpy as np

from .errors import InputError

_NUMBERS = (int, float, np.integer, np.floating)


def whole_number(value):
    """``value`` as an int when it is a finite whole number (not a bool), else None."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, _NUMBERS):
        return None
    return int(value) if math.isfinite(value) and float(value).is_integer() else None


def check_k(k, smallest=0):
    """K as an int, or InputError (``smallest`` -1 where -1 means unrestricted)."""
    number = whole_number(k)
    if number is None or number < smallest:
        what = "a non-negative integer" if smallest == 0 else f"an integer >= {smallest}"
        raise InputError(f"K must be {what}, got {k!r}")
    return number


def check_time_limit(time_limit):
    """InputError unless TIME_LIMIT is a positive finite number of seconds."""
    number = isinstance(time_limit, _NUMBERS) and not isinstance(time_limit, (bool, np.bool_))
    if not (number and math.isfinite(time_limit) and time_limit > 0):
        raise InputError(f"TIME_LIMIT must be a positive number of seconds, got {time_limit!r}")
