"""Central finite differences, the reference every hand-written gradient in the course is tested against."""
from __future__ import annotations

import numpy as np

__all__ = ["numerical_gradient"]


def numerical_gradient(f, x, h: float = 1e-6) -> np.ndarray:
    r""":math:`\partial f/\partial x_i \approx (f(x + h e_i) - f(x - h e_i)) / 2h` for every entry of ``x`` (any shape).

    The error is :math:`O(h^2)` plus rounding of order :math:`\epsilon_{mach}|f|/h`; ``h = 1e-6``
    balances the two for smooth functions of order 1.

    >>> float(numerical_gradient(lambda v: (v ** 3).sum(), np.array([2.0]))[0])  # doctest: +ELLIPSIS
    12.000000...
    """
    x = np.asarray(x, dtype=float)
    g = np.zeros_like(x)
    for i in np.ndindex(x.shape):
        e = np.zeros_like(x)
        e[i] = h
        g[i] = (f(x + e) - f(x - e)) / (2 * h)
    return g
