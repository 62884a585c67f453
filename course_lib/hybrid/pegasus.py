r"""Ng & Jordan's PEGASUS: policy search on scenarios with their randomness fixed, eq. (3.37).

A stochastic simulator is a deterministic function of its state, action *and random
numbers*.  PEGASUS {cite}`ng2000` draws the random numbers once — ``n`` *scenarios*, each a
start state and a sequence of noise vectors — and evaluates every policy on the same ones:

.. math:: \hat V(\pi) = \frac1n\sum_{i=1}^n \big[R(s^i_0) + \gamma R(s^i_1) + \dots + \gamma^f R(s^i_f)\big] \qquad (3.37)

Now :math:`\hat V` is a deterministic function of the policy parameters (same
:math:`\theta`, same value, bit for bit), differences :math:`\hat V(\theta') - \hat V(\theta)` are
free of the simulator's noise (common random numbers), and any standard optimiser can
search it.  The price is that :math:`\hat V` is an estimate fitted to ``n`` scenarios: it is
judged on fresh ones.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._checks import check_int
from ..rng import as_generator

__all__ = ["Scenarios", "draw_scenarios", "pegasus_value", "fresh_value", "NoisyCart"]


@dataclass(frozen=True)
class Scenarios:
    """Recorded randomness: start states (n, state_dim) and noise (n, horizon, noise_dim)."""
    starts: np.ndarray
    noise: np.ndarray

    @property
    def n(self) -> int:
        return len(self.starts)


def draw_scenarios(model, n: int, horizon: int, rng=None) -> Scenarios:
    """``n`` scenarios for ``model`` (which provides ``sample_starts(n, rng)`` and ``noise_dim``)."""
    n, horizon = check_int("n", n), check_int("horizon", horizon)
    g = as_generator(rng)
    starts = model.sample_starts(n, g)
    noise = g.standard_normal((n, horizon, model.noise_dim))
    s = Scenarios(starts, noise)
    s.starts.setflags(write=False)
    s.noise.setflags(write=False)
    return s


def pegasus_value(model, theta, scenarios: Scenarios, gamma: float = 1.0) -> float:
    """:math:`\\hat V(\\theta)` of (3.37): the mean discounted return over the fixed scenarios."""
    return float(model.returns(np.asarray(theta, dtype=float), scenarios.starts, scenarios.noise, gamma).mean())


def fresh_value(model, theta, n: int, horizon: int, gamma: float = 1.0, rng=None):
    """Mean and standard error of the return on ``n`` freshly drawn scenarios (an honest evaluation)."""
    s = draw_scenarios(model, n, horizon, rng)
    r = model.returns(np.asarray(theta, dtype=float), s.starts, s.noise, gamma)
    return float(r.mean()), float(r.std(ddof=1) / np.sqrt(n))


class NoisyCart:
    r"""A two-parameter test problem: push a noisy cart to the origin.

    :math:`x' = x + \Delta t\,v`, :math:`v' = v + \Delta t\,(u + \sigma\xi)`, :math:`\xi \sim N(0,1)` (the
    scenario noise), with the linear controller :math:`u = \operatorname{clip}(-k_1x - k_2v, \pm u_{\max})`,
    :math:`\theta = (k_1, k_2)`, reward :math:`-(x^2 + 0.1u^2)` per step; starts uniform in
    :math:`[-1, 1]^2`.
    """

    state_dim, noise_dim, n_weights = 2, 1, 2

    def __init__(self, *, dt=0.1, sigma=2.0, u_max=5.0):
        self.dt, self.sigma, self.u_max = dt, sigma, u_max

    def sample_starts(self, n, rng):
        return rng.uniform(-1, 1, (n, 2))

    def returns(self, theta, starts, noise, gamma=1.0):
        theta = np.asarray(theta, dtype=float)
        if theta.shape != (2,):
            raise ValueError(f"theta must have shape (2,); got {theta.shape}")
        x, v = np.array(starts, dtype=float).T
        total = np.zeros(len(x))
        for t in range(noise.shape[1]):
            u = np.clip(-theta[0] * x - theta[1] * v, -self.u_max, self.u_max)
            x, v = x + self.dt * v, v + self.dt * (u + self.sigma * noise[:, t, 0])
            total += gamma ** t * -(x ** 2 + 0.1 * u ** 2)
        return total
