"""Argument checks shared across ``course_lib``: each raises a ValueError naming the argument and what was expected."""
from __future__ import annotations

import numbers

import numpy as np

__all__ = ["check_real", "check_int"]


def check_real(name: str, x, *, low=None, high=None, low_open=False, high_open=False) -> float:
    """A real hyperparameter in a range, or a ValueError that says which and why."""
    if isinstance(x, bool) or not isinstance(x, numbers.Real) or not np.isfinite(x):
        raise ValueError(f"{name} must be a finite real number; got {x!r}")
    lo_ok = low is None or (x > low if low_open else x >= low)
    hi_ok = high is None or (x < high if high_open else x <= high)
    if not (lo_ok and hi_ok):
        lo = "" if low is None else f"{low} {'<' if low_open else '<='} "
        hi = "" if high is None else f" {'<' if high_open else '<='} {high}"
        raise ValueError(f"{name} must satisfy {lo}{name}{hi}; got {x!r}")
    return float(x)


def check_int(name: str, n, *, low: int = 1) -> int:
    """An integer hyperparameter ``>= low``, or a ValueError that names it."""
    if isinstance(n, bool) or not isinstance(n, numbers.Integral) or n < low:
        raise ValueError(f"{name} must be an integer >= {low}; got {n!r}")
    return int(n)
