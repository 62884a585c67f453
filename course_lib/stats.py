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

from ._checks import check_int, check_real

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
    x = np.asarray(x, dtype=float)
    axis = check_int("axis", axis, low=-x.ndim, high=x.ndim - 1) if x.ndim else 0
    n = x.shape[axis] if x.ndim else 0
    if n < 2:
        raise ValueError(f"x must have at least 2 runs along axis {axis} for a standard error; got {n}")
    return x.mean(axis=axis), x.std(axis=axis, ddof=1) / np.sqrt(n)


def ci95(x, axis: int = 0):
    """Mean and the 95 % normal interval ``mean ± 1.96 SE`` over ``axis``: returns ``(mean, lo, hi)``."""
    m, se = mean_se(x, axis)
    return m, m - Z95 * se, m + Z95 * se


def z_score(estimate, target, se):
    """:math:`(\\hat x - x^\\star)/\\mathrm{SE}`, elementwise."""
    return (np.asarray(estimate, dtype=float) - np.asarray(target, dtype=float)) / np.asarray(se, dtype=float)


def within_se(estimate, target, se, *, z: float = 4.0) -> bool:
    """``True`` when every ``|estimate - target| <= z * se`` (a two-sided z-test at level ``z``).

    >>> within_se(1.03, 1.0, 0.01), within_se(1.05, 1.0, 0.01)
    (True, False)
    """
    z = check_real("z", z, low=0, low_open=True)
    se = np.asarray(se, dtype=float)
    if (se < 0).any() or not np.isfinite(se).all():
        raise ValueError(f"se must be finite and non-negative; got {se}")
    return bool(np.all(np.abs(np.asarray(estimate, dtype=float) - np.asarray(target, dtype=float)) <= z * se))
