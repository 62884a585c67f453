r"""Returns: the quantity every method in the book tries to maximise.

.. math::

    R_t = r_{t+1} + r_{t+2} + \dots + r_T                                  \qquad (2.5)

    R_t = \sum_{k=0}^{\infty} \gamma^k r_{t+k+1}                            \qquad (2.6)

Both obey the backward recursion :math:`R_t = r_{t+1} + \gamma R_{t+1}` (with
:math:`\gamma = 1` for (2.5)), which is how :func:`returns_to_go` computes them in one
pass, and which is the sample version of the Bellman expectation equation.
"""
from __future__ import annotations

import numpy as np

from ._checks import check_array, check_real

__all__ = ["discounted_return", "returns_to_go"]


def _check(rewards, gamma):
    r = check_array("rewards", rewards)
    if r.ndim < 1 or r.shape[-1] == 0:
        raise ValueError(f"rewards must have a time axis of length >= 1 (last axis); got shape {r.shape}")
    return r, check_real("gamma", gamma, low=0, high=1)


def discounted_return(rewards, gamma: float = 1.0) -> np.ndarray:
    """:math:`R_0 = \\sum_k \\gamma^k r_{k+1}` of eq. (2.6); ``gamma=1`` gives eq. (2.5).

    Parameters
    ----------
    rewards : array_like, shape (..., T), real and finite
        ``rewards[..., k]`` is :math:`r_{k+1}`; leading axes are independent runs.
    gamma : float in [0, 1]

    Returns
    -------
    ndarray, shape (...)
    """
    r, g = _check(rewards, gamma)
    return r @ (g ** np.arange(r.shape[-1]))


def returns_to_go(rewards, gamma: float = 1.0) -> np.ndarray:
    """All :math:`R_t` at once by :math:`R_t = r_{t+1} + \\gamma R_{t+1}`, :math:`R_T = 0`.

    Parameters
    ----------
    rewards : array_like, shape (..., T)
    gamma : float in [0, 1]

    Returns
    -------
    ndarray, shape (..., T)
        ``out[..., t]`` is :math:`R_t`.
    """
    r, g = _check(rewards, gamma)
    out = np.empty_like(r)
    acc = np.zeros(r.shape[:-1])
    for t in range(r.shape[-1] - 1, -1, -1):
        acc = r[..., t] + g * acc
        out[..., t] = acc
    return out
