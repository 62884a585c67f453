r"""Statistics over independent runs: the mean, its standard error, a 95 % interval, a z-test.

Every experiment in the book repeats a learner over :math:`n` independent runs (streams from
:func:`course_lib.rng.spawn`) and reports, for a per-run quantity :math:`x_1, \dots, x_n`,

.. math:: \bar x = \frac1n \sum_i x_i, \qquad
          \mathrm{SE} = \frac{s}{\sqrt n}, \quad s^2 = \frac{1}{n-1}\sum_i (x_i - \bar x)^2,

and the normal-approximation 95 % interval :math:`\bar x \pm 1.96\,\mathrm{SE}`.  The book's
asserts test hypotheses with :func:`within_se`: an estimate agrees with an exact value when
:math:`|\bar x - x^\star| \le z\,\mathrm{SE}` (the book uses :math:`z = 4`, a false alarm
about once in 16 000 runs of a notebook).
"""
from __future__ import annotations

import numpy as np

from ._checks import check_array, check_int, check_real

__all__ = ["Z95", "mean_se", "ci95", "within_se", "z_score"]

#: The two-sided 95 % quantile of the standard normal, as the book uses it.
Z95 = 1.96


def mean_se(x, axis: int = 0):
    """Mean and standard error (``ddof=1``) of ``x`` over ``axis`` (the run axis).

    Parameters
    ----------
    x : array_like, shape (n, ...) with ``n >= 2`` along ``axis``
    axis : int

    Returns
    -------
    mean, se : ndarray (or float), the shape of ``x`` without ``axis``

    >>> m, se = mean_se([1.0, 2.0, 3.0, 4.0])
    >>> float(m), round(float(se), 12)
    (2.5, 0.645497224368)
    """
    x = check_array("x", x)
    if x.ndim == 0:
        raise ValueError("x must have a run axis (at least 2 runs); got a scalar")
    axis = check_int("axis", axis, low=-x.ndim, high=x.ndim - 1)
    n = x.shape[axis]
    if n < 2:
        raise ValueError(f"x must have at least 2 runs along axis {axis} for a standard error; got {n}")
    return x.mean(axis=axis), x.std(axis=axis, ddof=1) / np.sqrt(n)


def ci95(x, axis: int = 0):
    """Mean and the 95 % normal interval ``mean ± 1.96 SE`` over ``axis``: returns ``(mean, lo, hi)``."""
    m, se = mean_se(x, axis)
    return m, m - Z95 * se, m + Z95 * se


def _broadcast(estimate, target, se, *, se_positive: bool):
    """The three arguments as finite float arrays that broadcast together (``se >= 0`` or ``> 0``)."""
    estimate, target, se = check_array("estimate", estimate), check_array("target", target), check_array("se", se)
    if (se <= 0).any() if se_positive else (se < 0).any():
        raise ValueError(f"se must be {'> 0' if se_positive else '>= 0'}; got min(se) = {se.min()!r}")
    try:
        np.broadcast_shapes(estimate.shape, target.shape, se.shape)
    except ValueError:
        raise ValueError(f"estimate, target and se must broadcast together; got shapes {estimate.shape}, "
                         f"{target.shape}, {se.shape}") from None
    return estimate, target, se


def z_score(estimate, target, se):
    """:math:`(\\hat x - x^\\star)/\\mathrm{SE}`, elementwise; the arguments broadcast, ``se > 0``."""
    estimate, target, se = _broadcast(estimate, target, se, se_positive=True)
    return (estimate - target) / se


def within_se(estimate, target, se, *, z: float = 4.0) -> bool:
    """``True`` when every ``|estimate - target| <= z * se`` (a two-sided z-test at level ``z``).

    The three arguments are finite reals or arrays that broadcast together; ``se >= 0``.

    >>> within_se(1.03, 1.0, 0.01), within_se(1.05, 1.0, 0.01)
    (True, False)
    """
    z = check_real("z", z, low=0, low_open=True)
    estimate, target, se = _broadcast(estimate, target, se, se_positive=False)
    return bool(np.all(np.abs(estimate - target) <= z * se))
