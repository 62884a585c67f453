r"""Soft-max and categorical draws: the one implementation every policy, network and learner uses.

A soft-max policy (eq. (3.9)) turns logits :math:`z \in \mathbb{R}^A` into probabilities

.. math:: \mu_a = \frac{e^{z_a}}{\sum_b e^{z_b}}
          = \frac{e^{z_a - m}}{\sum_b e^{z_b - m}}, \qquad m = \max_b z_b,

the second form never overflows.  An action is drawn from :math:`\mu` by inverting its CDF
at a uniform :math:`u \sim U[0, 1)`: the action is the number of cumulative sums
:math:`\le u`.  Drawing from *given* uniforms (rather than from a generator inside) lets a
fused kernel and its NumPy twin consume the same random numbers and agree bit for bit.

All functions work along the last axis and broadcast over leading axes; ``z`` may be
complex (for complex-step derivatives), the maximum being taken over its real part.
"""
from __future__ import annotations

import numpy as np

__all__ = ["softmax", "log_softmax", "inverse_cdf", "categorical_from_uniforms"]


def softmax(z) -> np.ndarray:
    """:math:`\\mu = e^{z - m} / \\sum e^{z - m}` along the last axis; shape of ``z``.

    >>> softmax(np.array([0.0, np.log(3.0)])).round(12).tolist()
    [0.25, 0.75]
    >>> softmax(np.array([1000.0, 0.0])).tolist()     # no overflow
    [1.0, 0.0]
    """
    z = np.asarray(z)
    e = np.exp(z - z.real.max(axis=-1, keepdims=True))
    return e / e.sum(axis=-1, keepdims=True)


def log_softmax(z) -> np.ndarray:
    """:math:`\\ln \\mu = z - m - \\ln \\sum e^{z - m}` (log-sum-exp) along the last axis; shape of ``z``."""
    z = np.asarray(z)
    m = z.real.max(axis=-1, keepdims=True)
    return z - (m + np.log(np.exp(z - m).sum(axis=-1, keepdims=True)))


def inverse_cdf(cdf, u) -> np.ndarray:
    """Index of the first entry of each row of ``cdf`` exceeding ``u``: shapes (..., K), (...) -> (...).

    ``cdf`` is normalised by its last entry first, so a zero-probability tail is never drawn
    even when the cumulative sum ends at ``1 - 1e-16``.
    """
    cdf = np.asarray(cdf)
    cdf = cdf / cdf[..., -1:]
    idx = (cdf <= np.asarray(u)[..., None]).sum(axis=-1)
    return np.minimum(idx, cdf.shape[-1] - 1)


def categorical_from_uniforms(probs, u) -> np.ndarray:
    """Draw from the categorical ``probs`` (..., K) by inverting its CDF at ``u`` (...); integer (...).

    >>> categorical_from_uniforms(np.array([[0.2, 0.8], [0.2, 0.8]]), np.array([0.1, 0.5])).tolist()
    [0, 1]
    """
    return inverse_cdf(np.cumsum(probs, axis=-1), u)
