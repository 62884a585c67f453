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

from ..pg._common import check_int
from ..rng import as_generator

__all__ = ["Scenarios", "draw_scenarios", "pegasus_value", "fresh_value"]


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
