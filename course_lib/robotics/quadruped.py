r"""Kohl & Stone's finite-difference policy gradient for a fast walk (thesis section 4.3).

**The objective** is synthetic, standing in for AIBO's measured walking speed: a smooth
function of 12 gait parameters with interacting terms and a single best gait, measured
with noise (each evaluation adds :math:`N(0, \sigma^2)`, as timing a walk on a field does):

.. math:: v(\theta) = v_{\max}\exp\big(-\tfrac12(\theta - \theta^*)^T H(\theta - \theta^*)\big),

with a fixed positive-definite :math:`H` (correlated parameters, condition number ~20).

**The method** ({cite}`kohl2004`): each iteration evaluates ``n_policies`` random
perturbations of the current :math:`\theta`, every parameter independently moved by
:math:`+\epsilon_j`, 0 or :math:`-\epsilon_j`.  For each parameter the scores are averaged
within the three groups, :math:`A_{+}, A_0, A_{-}`; the adjustment is 0 if :math:`A_0` beats
both, else :math:`A_{+} - A_{-}`; the adjustment vector is scaled to length ``eta`` (in units
of :math:`\epsilon`) and added.  No model and no gradient formula — only noisy scores.

**Interface** (as every body in :mod:`course_lib.robotics`): :class:`GaitSpeed` holds parameters
and no state; ``speed`` is the pure noise-free objective and ``measure(theta, rng)`` one noisy
evaluation of a batch.  Used by chapter 7.
"""
from __future__ import annotations

import numpy as np

from .._checks import check_array, check_int, check_real
from ..rng import as_generator

__all__ = ["GaitSpeed", "finite_difference_pg"]


class GaitSpeed:
    """Noisy synthetic walking speed of 12 parameters; ``speed(theta)`` is the noise-free value.

    Parameters
    ----------
    v_max : float
        The best speed, > 0.
    noise : float
        Standard deviation of one measurement, >= 0.
    seed : int
        Fixes the landscape (``H`` and the optimum), >= 0: the "robot", not a run's randomness.
    """

    n_params = 12

    def __init__(self, *, v_max: float = 0.45, noise: float = 0.01, seed: int = 2004):
        v_max = check_real("v_max", v_max, low=0.0, low_open=True)
        noise = check_real("noise", noise, low=0.0)
        g = np.random.default_rng(check_int("seed", seed, low=0))     # the "robot": fixed, not a run's randomness
        A = g.standard_normal((12, 12))
        Q, _ = np.linalg.qr(A)
        self.H = Q @ np.diag(np.geomspace(0.05, 1.0, 12)) @ Q.T
        self.optimum = g.uniform(-1, 1, 12)
        self.v_max, self.noise = v_max, noise

    def speed(self, theta) -> np.ndarray:
        """Noise-free speed of parameters ``theta`` (..., 12), shape (...)."""
        theta = check_array("theta", theta)
        if theta.ndim == 0 or theta.shape[-1] != self.n_params:
            raise ValueError(f"theta must have shape (..., {self.n_params}); got shape {theta.shape}")
        d = theta - self.optimum
        return self.v_max * np.exp(-0.5 * np.einsum("...i,ij,...j->...", d, self.H, d))

    def measure(self, theta, rng=None) -> np.ndarray:
        """One noisy measurement of each parameter vector in ``theta`` (..., 12), shape (...)."""
        v = self.speed(theta)
        return v + self.noise * as_generator(rng).standard_normal(np.shape(v))


def finite_difference_pg(objective, theta0, *, n_iters: int, epsilon=0.1, n_policies: int = 15, eta: float = 2.0,
                         n_runs: int = 1, rng=None) -> np.ndarray:
    """Kohl & Stone's method, ``n_runs`` at once; returns theta per iteration, shape (n_iters + 1, R, P).

    ``objective`` has ``measure(theta (R, n, P), rng) -> scores (R, n)``; ``theta0`` (P,), with
    ``P = objective.n_params`` where the objective says (as :class:`GaitSpeed` does);
    ``epsilon`` > 0 a scalar or (P,); ``n_policies >= 1`` trials per iteration; ``eta > 0``.
    """
    if not callable(getattr(objective, "measure", None)):
        raise TypeError(f"objective must have a measure(theta, rng) method (e.g. GaitSpeed); "
                        f"got {type(objective).__name__}")
    n_params = getattr(objective, "n_params", None)
    theta0 = check_array("theta0", theta0, (n_params if isinstance(n_params, int) else None,))
    n_iters, n_policies = check_int("n_iters", n_iters, low=0), check_int("n_policies", n_policies)
    n_runs = check_int("n_runs", n_runs)
    eta = check_real("eta", eta, low=0.0, low_open=True)
    eps = check_array("epsilon", epsilon)
    if eps.shape not in ((), theta0.shape) or not (eps > 0).all():
        raise ValueError(f"epsilon must be a positive number or {theta0.shape} positive numbers; "
                         f"got {epsilon!r}")
    g = as_generator(rng)
    theta = np.repeat(theta0[None], n_runs, axis=0)
    R, P = theta.shape
    eps = np.broadcast_to(eps, (P,))
    path = [theta.copy()]
    for _ in range(n_iters):
        signs = g.integers(-1, 2, size=(R, n_policies, P))                    # -1, 0, +1 for each parameter
        scores = objective.measure(theta[:, None, :] + signs * eps, g)          # (R, n_policies)
        group_mean = {}
        for s in (1, 0, -1):
            member = signs == s                                                 # (R, n_policies, P)
            count = member.sum(axis=1)
            group_mean[s] = np.where(count > 0, (member * scores[:, :, None]).sum(axis=1) / np.maximum(count, 1), np.nan)
        a_plus, a_zero, a_minus = group_mean[1], group_mean[0], group_mean[-1]
        keep = (a_zero > a_plus) & (a_zero > a_minus)                           # NaN compares False
        adj = np.where(keep | np.isnan(a_plus - a_minus), 0.0, a_plus - a_minus)
        norm = np.linalg.norm(adj, axis=1, keepdims=True)
        theta = theta + np.where(norm > 0, eta * adj / np.maximum(norm, 1e-300), 0.0) * eps
        path.append(theta.copy())
    return np.array(path)
