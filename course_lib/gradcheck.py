"""Reference derivatives every hand-written gradient in the course is tested against.

* :func:`numerical_gradient` — central finite differences, error :math:`O(h^2)` plus rounding;
  good to about ``1e-8``.
* :func:`complex_step_gradient` — the complex step, exact to machine precision for a function
  that is real-analytic and written with operations that accept complex input (``np.exp``,
  ``np.tanh``, ``np.linalg.solve`` ...; not ``abs``, ``max`` or comparisons).  The book's
  theorem checks (tolerance ``1e-10``) use it.
"""
from __future__ import annotations

import numpy as np

from ._checks import ArgumentTypeError, check_array, check_real

__all__ = ["numerical_gradient", "complex_step_gradient"]


def _check_args(f, x, h):
    """``x`` as a finite real float array and ``h`` as a step in ``(0, 1]``; ``f`` must be callable."""
    if not callable(f):
        raise ArgumentTypeError(f"f must be a callable; got {type(f).__name__}")
    return check_array("x", x), check_real("h", h, low=0, high=1, low_open=True)


def numerical_gradient(f, x, h: float = 1e-6) -> np.ndarray:
    r""":math:`\partial f/\partial x_i \approx (f(x + h e_i) - f(x - h e_i)) / 2h` for every entry of ``x`` (any shape).

    The error is :math:`O(h^2)` plus rounding of order :math:`\epsilon_{mach}|f|/h`; ``h = 1e-6``
    balances the two for smooth functions of order 1.

    Parameters
    ----------
    f : callable
        Maps a float array of ``x``'s shape to a real scalar.
    x : array_like, real and finite, any shape
    h : float, 0 < h <= 1
        Step (a difference over a longer step is no derivative).

    Returns
    -------
    ndarray of float, the shape of ``x``

    >>> float(numerical_gradient(lambda v: (v ** 3).sum(), np.array([2.0]))[0])  # doctest: +ELLIPSIS
    12.000000...
    """
    x, h = _check_args(f, x, h)
    g = np.zeros_like(x)
    for i in np.ndindex(x.shape):
        e = np.zeros_like(x)
        e[i] = h
        g[i] = (_scalar_value(f(x + e)) - _scalar_value(f(x - e))) / (2 * h)
    return g


def _scalar_value(y) -> float:
    """``f``'s value as a finite real scalar, or an error naming ``f``."""
    y = np.asarray(y)
    if y.shape != () or y.dtype.kind not in "fiu":
        raise ValueError(f"f must return a real scalar; got {y.dtype} of shape {y.shape}")
    if not np.isfinite(y):
        raise ValueError(f"f must return a finite value; got {y[()]!r}")
    return float(y)


def complex_step_gradient(f, x, h: float = 1e-20) -> np.ndarray:
    r""":math:`\partial f/\partial x_i = \operatorname{Im} f(x + i h e_i) / h + O(h^2)` for every entry of ``x``.

    For real-analytic :math:`f`, :math:`f(x + ihe_i) = f(x) + ih\,\partial_i f(x) - O(h^2)`: the
    imaginary part carries the derivative with no subtraction, so there is no cancellation and
    ``h = 1e-20`` gives it to machine precision (Squire and Trapp 1998).

    Parameters
    ----------
    f : callable
        Maps a complex array of ``x``'s shape to a complex scalar or array of shape ``out``.
    x : array_like, real and finite, any shape
    h : float
        Step, ``0 < h <= 1``; the default suits any :math:`f` of moderate size.

    Returns
    -------
    ndarray, shape ``out + x.shape``
        The Jacobian, outputs first (for scalar ``f``, the gradient, shape of ``x``).

    Raises
    ------
    TypeError
        If ``x`` is complex (the step would mix with its imaginary part) or not numeric, or
        ``f`` is not callable.
    ValueError
        If ``x`` has NaN/inf entries or ``h`` is outside ``(0, 1]``.

    >>> g = complex_step_gradient(lambda v: (np.exp(v) * v).sum(), np.array([0.0, 1.0]))
    >>> bool(np.allclose(g, [1.0, 2 * np.e], rtol=0, atol=1e-15))
    True
    """
    if np.iscomplexobj(x):
        raise ArgumentTypeError("x must be real: the complex step is taken along the imaginary axis")
    x, h = _check_args(f, x, h)
    out = np.shape(f(x.astype(complex)))
    g = np.zeros(out + x.shape)
    for i in np.ndindex(x.shape):
        e = np.zeros(x.shape, dtype=complex)
        e[i] = 1j * h
        g[(...,) + i] = np.imag(f(x + e)) / h
    return g
