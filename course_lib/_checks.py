"""Argument checks shared across ``course_lib``: one validator per kind of argument, one message style.

Every check raises with a message of the form ``"<name> must <expectation>; got <what it got>"``:

>>> check_real("gamma", 1.5, low=0, high=1)
Traceback (most recent call last):
...
ValueError: gamma must satisfy 0 <= gamma <= 1; got 1.5

A value of the wrong *kind* (a string for a number, a float for a count, an array with
the wrong number of axes) raises :class:`ArgumentTypeError`, which is both a
``TypeError`` and a ``ValueError`` (NumPy's ``AxisError`` is both a ``ValueError`` and an
``IndexError`` for the same reason): callers that catch either keep working.  A value of
the right kind outside its range raises ``ValueError``.

==========================  ==========================================================
check                       accepts
==========================  ==========================================================
:func:`check_real`          a finite real (Python or NumPy), optionally in a range
:func:`check_int`           an integer (Python or NumPy, never ``bool``) in a range
:func:`check_bool`          ``True`` / ``False`` (NumPy ``bool_`` too)
:func:`check_choice`        one of a fixed set of values
:func:`check_array`         a finite real array of a given shape (``None`` = any size)
:func:`check_index`         integer index(es) in ``[0, n)`` -- never ``-1`` for "the last"
:func:`check_distribution`  non-negative entries summing to 1 along the last axis
:func:`check_finite_state`  a learner's parameters: finite and below a divergence limit
==========================  ==========================================================
"""
from __future__ import annotations

import numbers

import numpy as np

__all__ = ["ArgumentTypeError", "DIVERGENCE_LIMIT", "check_array", "check_bool", "check_choice",
           "check_distribution", "check_finite_state", "check_index", "check_int", "check_real"]

#: A learner whose parameters exceed this in magnitude has diverged (no problem in the book
#: comes within ten orders of magnitude of it; a soft-max saturates completely long before).
DIVERGENCE_LIMIT = 1e12


class ArgumentTypeError(TypeError, ValueError):
    """An argument of the wrong kind: both a ``TypeError`` and a ``ValueError``."""


def _show(x) -> str:
    """A short description of ``x`` for an error message."""
    if isinstance(x, np.ndarray):
        return f"an array of dtype {x.dtype} and shape {x.shape}"
    text = repr(x)
    return text if len(text) <= 80 else text[:77] + "..."


def check_real(name: str, x, *, low=None, high=None, low_open=False, high_open=False) -> float:
    """A finite real number in ``[low, high]`` (ends open on request), returned as ``float``.

    ``x`` may be a Python or NumPy real or a 0-d real array; never ``bool``.
    """
    if isinstance(x, np.ndarray) and x.ndim == 0 and np.issubdtype(x.dtype, np.number):
        x = x[()]
    if isinstance(x, (bool, np.bool_)) or not isinstance(x, numbers.Real):
        raise ArgumentTypeError(f"{name} must be a finite real number; got {_show(x)}")
    if not np.isfinite(x):
        raise ValueError(f"{name} must be a finite real number; got {x!r}")
    lo_ok = low is None or (x > low if low_open else x >= low)
    hi_ok = high is None or (x < high if high_open else x <= high)
    if not (lo_ok and hi_ok):
        lo = "" if low is None else f"{low} {'<' if low_open else '<='} "
        hi = "" if high is None else f" {'<' if high_open else '<='} {high}"
        raise ValueError(f"{name} must satisfy {lo}{name}{hi}; got {x!r}")
    return float(x)


def check_int(name: str, n, *, low: int | None = 1, high: int | None = None) -> int:
    """An integer in ``[low, high]`` (Python or NumPy integer, never ``bool``), returned as ``int``."""
    if isinstance(n, (bool, np.bool_)) or not isinstance(n, numbers.Integral):
        raise ArgumentTypeError(f"{name} must be an integer{_range(low, high)}; got {_show(n)}")
    if (low is not None and n < low) or (high is not None and n > high):
        raise ValueError(f"{name} must be an integer{_range(low, high)}; got {n!r}")
    return int(n)


def _range(low, high) -> str:
    if low is not None and high is not None:
        return f" in [{low}, {high}]"
    if low is not None:
        return f" >= {low}"
    return "" if high is None else f" <= {high}"


def check_bool(name: str, x) -> bool:
    """``True`` or ``False`` (a NumPy ``bool_`` too), returned as ``bool``."""
    if not isinstance(x, (bool, np.bool_)):
        raise ArgumentTypeError(f"{name} must be True or False; got {_show(x)}")
    return bool(x)


def check_choice(name: str, x, choices):
    """One of ``choices`` (compared with ``==``), returned unchanged."""
    choices = tuple(choices)
    ok = isinstance(x, (str, numbers.Number, type(None))) and any(
        type(x) is type(c) and x == c for c in choices)
    if not ok:
        raise ValueError(f"{name} must be one of {', '.join(map(repr, choices))}; got {_show(x)}")
    return x


def check_array(name: str, x, shape=None, *, finite: bool = True, allow_complex: bool = False) -> np.ndarray:
    """A real (optionally complex) array of a given shape, as a float (or complex) ``ndarray``.

    Parameters
    ----------
    name : str
    x : array_like
    shape : tuple of (int or None), optional
        Expected shape; ``None`` in a position accepts any length there. ``None`` as a whole
        accepts any shape.
    finite : bool
        Reject NaN and infinities.
    allow_complex : bool
        Keep a complex array complex (for complex-step derivatives) instead of rejecting it.

    Returns
    -------
    ndarray of float (or complex)
    """
    if isinstance(x, (str, bytes, dict, set)) or x is None:
        raise ArgumentTypeError(f"{name} must be a real array; got {_show(x)}")
    try:
        arr = np.asarray(x)
    except Exception as err:   # ragged nested lists
        raise ArgumentTypeError(f"{name} must be a real array; got {_show(x)} ({err})") from None
    kind = arr.dtype.kind           # 'f' float, 'i'/'u' integer, 'c' complex, 'b' bool, ... (cheap: hot paths)
    if kind == "c" and allow_complex:
        arr = arr.astype(complex)
    elif kind not in "fiu":
        raise ArgumentTypeError(f"{name} must be a real array; got {_show(arr)}")
    else:
        arr = arr.astype(float)
    if shape is not None:
        shape = tuple(shape)
        if arr.ndim != len(shape) or any(e is not None and e != g for e, g in zip(shape, arr.shape)):
            want = "(" + ", ".join("any" if e is None else str(e) for e in shape) + ("," if len(shape) == 1 else "") + ")"
            raise ValueError(f"{name} must have shape {want}; got shape {arr.shape}")
    if finite and not np.isfinite(arr.sum()) and not np.isfinite(arr).all():   # sum first: one pass, no temporary
        raise ValueError(f"{name} must be finite; got {int((~np.isfinite(arr)).sum())} NaN/inf entries")
    return arr


def check_index(name: str, i, n: int, shape=None) -> np.ndarray | int:
    """Integer index(es) in ``[0, n)``: a scalar comes back as ``int``, an array as ``int64``.

    A negative index is refused: in this library ``-1`` never means "the last state".
    """
    if isinstance(i, (bool, np.bool_)):
        raise ArgumentTypeError(f"{name} must be an integer index in [0, {n}); got {i!r}")
    if isinstance(i, numbers.Integral):
        if not 0 <= i < n:
            raise ValueError(f"{name} must be an integer index in [0, {n}); got {i!r}")
        return int(i)
    arr = np.asarray(i)
    if not np.issubdtype(arr.dtype, np.integer):
        raise ArgumentTypeError(f"{name} must be integer index(es) in [0, {n}); got {_show(arr)}")
    if shape is not None and arr.shape != tuple(shape):
        raise ValueError(f"{name} must have shape {tuple(shape)}; got shape {arr.shape}")
    if arr.size and (arr.min() < 0 or arr.max() >= n):
        raise ValueError(f"{name} must be integer index(es) in [0, {n}); got values in [{arr.min()}, {arr.max()}]")
    return arr.astype(np.int64)


def check_distribution(name: str, p, shape=None, *, atol: float = 1e-8) -> np.ndarray:
    """Non-negative entries that sum to 1 along the last axis (a vector or a stochastic matrix).

    The message names the first offending row: ``"P[2, 1] sums to 0.93"``.
    """
    p = check_array(name, p, shape)
    if p.ndim == 0:
        raise ValueError(f"{name} must be a distribution (at least one axis); got a scalar")
    if (p < 0).any():
        where = tuple(int(k) for k in np.argwhere(p < 0)[0])
        raise ValueError(f"{name} must have non-negative entries; {name}{list(where)} = {p[where]:.3g}")
    sums = p.sum(axis=-1)
    bad = np.abs(sums - 1.0) > atol
    if bad.any():
        where = tuple(int(k) for k in np.argwhere(np.atleast_1d(bad))[0]) if p.ndim > 1 else ()
        total = float(np.atleast_1d(sums)[where] if where else sums)
        label = f"{name}[{', '.join(map(str, where))}]" if where else name
        raise ValueError(f"{name} must sum to 1 along its last axis; {label} sums to {total:.6g}")
    return p


def check_finite_state(x, *, step, learner: str, cause: str = "reduce the step size alpha",
                       limit: float = DIVERGENCE_LIMIT, name: str = "parameters") -> None:
    """Stop a learner whose parameters blew up: NaN, inf or ``|x| > limit``; names the runs and the step.

    ``x`` has a leading run axis (R, ...); a 1-run learner passes ``x[None]``.
    """
    x = np.asarray(x)
    if x.size and np.abs(x).max() <= limit:     # the common case in one reduction (NaN compares False)
        return
    flat = np.abs(x.reshape(x.shape[0], -1)) if x.ndim else np.abs(x).reshape(1, 1)
    bad = ~(np.isfinite(flat) & (flat <= limit)).all(axis=1)
    if bad.any():
        raise FloatingPointError(
            f"{learner} diverged at step {step}: {name} of runs {np.flatnonzero(bad)[:10].tolist()} are "
            f"NaN/inf or exceed {limit:g} in magnitude; {cause}")
