"""Checks of the numeric parameters every algorithm shares (K, TIME_LIMIT), with clear errors:
whole numbers of any numeric type are taken, anything else is an InputError."""
import math

import numpy as np

from .errors import InputError


def _finite_number(value):
    """Whether ``value`` is a finite int or float of any numeric type (not a bool)."""
    if isinstance(value, (bool, np.bool_)):
        return False
    return isinstance(value, (int, np.integer)) or (isinstance(value, (float, np.floating))
                                                   and math.isfinite(value))


def whole_number(value):
    """``value`` as an int when it is a finite whole number (not a bool), else None."""
    if not _finite_number(value):
        return None
    if isinstance(value, (int, np.integer)):
        return int(value)  # exact, however large
    return int(value) if float(value).is_integer() else None


def check_k(k, smallest=0):
    """K as an int, or InputError (``smallest`` -1 where -1 means unrestricted)."""
    number = whole_number(k)
    if number is None or number < smallest:
        what = "a non-negative integer" if smallest == 0 else f"an integer >= {smallest}"
        raise InputError(f"K must be {what}, got {k!r}")
    return number


def check_time_limit(time_limit):
    """InputError unless TIME_LIMIT is a positive finite number of seconds."""
    if not (_finite_number(time_limit) and time_limit > 0):
        raise InputError(f"TIME_LIMIT must be a positive number of seconds, got {time_limit!r}")
