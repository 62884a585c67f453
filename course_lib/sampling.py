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

A bad argument raises a ``ValueError``/``TypeError`` naming it, never a NumPy-internal error.
They also sit on every learner's per-step path, where their arguments are valid by
construction (logits of checked parameters, rows of a checked transition table, uniforms
from ``rng.random``); there the library calls them with ``check=False``, which skips the
checks and nothing else -- the arithmetic is the same.
"""
from __future__ import annotations

import numpy as np

from ._checks import ArgumentTypeError

__all__ = ["softmax", "log_softmax", "inverse_cdf", "categorical_from_uniforms"]


def _numeric(name: str, x, *, complex_ok: bool = False, min_ndim: int = 0) -> np.ndarray:
    """``x`` as an array of a numeric dtype with finite entries (cheap: one sum), or an error naming it."""
    a = np.asarray(x)
    if a.dtype.kind not in ("fiuc" if complex_ok else "fiu"):
        raise ArgumentTypeError(f"{name} must be a real{' or complex' if complex_ok else ''} array; "
                                f"got dtype {a.dtype}")
    if a.ndim < min_ndim:
        raise ValueError(f"{name} must have at least {min_ndim} axis; got a scalar")
    if a.size == 0 or (min_ndim and a.shape[-1] == 0):
        raise ValueError(f"{name} must not be empty; got shape {a.shape}")
    with np.errstate(over="ignore", invalid="ignore"):
        total = a.sum()
    if not np.isfinite(total) and not np.isfinite(a).all():
        raise ValueError(f"{name} must be finite; got {int((~np.isfinite(a)).sum())} NaN/inf entries")
    return a


def _uniforms(u, lead_shape, of: str) -> np.ndarray:
    u = _numeric("u", u)
    if u.shape != tuple(lead_shape):
        raise ValueError(f"u must have one uniform per row of {of}: shape {tuple(lead_shape)} = {of}.shape[:-1]; "
                         f"got shape {u.shape}")
    if (u < 0).any() or (u >= 1).any():
        raise ValueError(f"u must lie in [0, 1); got values in [{u.min()}, {u.max()}]")
    return u


def softmax(z, *, check: bool = True) -> np.ndarray:
    """:math:`\\mu = e^{z - m} / \\sum e^{z - m}` along the last axis; shape of ``z``.

    >>> softmax(np.array([0.0, np.log(3.0)])).round(12).tolist()
    [0.25, 0.75]
    >>> softmax(np.array([1000.0, 0.0])).tolist()     # no overflow
    [1.0, 0.0]
    """
    z = _numeric("z", z, complex_ok=True, min_ndim=1) if check else np.asarray(z)
    e = np.exp(z - z.real.max(axis=-1, keepdims=True))
    return e / e.sum(axis=-1, keepdims=True)


def log_softmax(z, *, check: bool = True) -> np.ndarray:
    """:math:`\\ln \\mu = z - m - \\ln \\sum e^{z - m}` (log-sum-exp) along the last axis; shape of ``z``."""
    z = _numeric("z", z, complex_ok=True, min_ndim=1) if check else np.asarray(z)
    m = z.real.max(axis=-1, keepdims=True)
    return z - (m + np.log(np.exp(z - m).sum(axis=-1, keepdims=True)))


def inverse_cdf(cdf, u, *, check: bool = True) -> np.ndarray:
    """Index of the first entry of each row of ``cdf`` exceeding ``u``: shapes (..., K), (...) -> (...).

    ``cdf`` is normalised by its last entry first, so a zero-probability tail is never drawn
    even when the cumulative sum ends at ``1 - 1e-16``.
    """
    if check:
        cdf = _numeric("cdf", cdf, min_ndim=1)
        u = _uniforms(u, cdf.shape[:-1], "cdf")
        if (cdf[..., -1] <= 0).any() or (cdf[..., 0] < 0).any() or (np.diff(cdf, axis=-1) < 0).any():
            raise ValueError("cdf must be non-decreasing along its last axis, from >= 0 to a last entry > 0")
    cdf = np.asarray(cdf)
    u = np.asarray(u)
    cdf = cdf / cdf[..., -1:]
    idx = (cdf <= u[..., None]).sum(axis=-1)
    return np.minimum(idx, cdf.shape[-1] - 1)


def categorical_from_uniforms(probs, u, *, check: bool = True) -> np.ndarray:
    """Draw from the categorical ``probs`` (..., K) by inverting its CDF at ``u`` (...); integer (...).

    >>> categorical_from_uniforms(np.array([[0.2, 0.8], [0.2, 0.8]]), np.array([0.1, 0.5])).tolist()
    [0, 1]
    """
    if not check:
        return inverse_cdf(np.cumsum(probs, axis=-1), u, check=False)
    probs = _numeric("probs", probs, min_ndim=1)
    _uniforms(u, probs.shape[:-1], "probs")
    if (probs < 0).any():
        raise ValueError("probs must have non-negative entries")
    cdf = np.cumsum(probs, axis=-1)
    if (np.abs(cdf[..., -1] - 1.0) > 1e-8).any():
        raise ValueError(f"probs must sum to 1 along its last axis; got sums in "
                         f"[{cdf[..., -1].min():.6g}, {cdf[..., -1].max():.6g}]")
    return inverse_cdf(cdf, u)
