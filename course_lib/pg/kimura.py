r"""Kimura, Miyazaki & Kobayashi's extension of REINFORCE, eqs. (3.6)–(3.8).

.. math::

    e(t) = \nabla_\theta \ln \mu_{a_t}(\theta, y_t)                           \qquad (3.6)

    D(t) = e(t) + \gamma D(t-1)                                               \qquad (3.7)

    \theta(t+1) = \theta(t) + \alpha(1-\gamma)\,(r(t) - b)\,D(t)              \qquad (3.8)

The trace makes REINFORCE's eligibility remember past actions.  At fixed
:math:`\theta`, :math:`E[(r - b)D] = \nabla_\gamma\eta` for *any* constant baseline
:math:`b` (because :math:`E[D] = 0` under the stationary distribution), so Kimura's
expected step is :math:`\alpha(1-\gamma)` times GPOMDP's — biased for :math:`\gamma<1`,
and the baseline changes only the variance (chapter 3, Corollary ``ch03-cor-kimura``).  The baseline here is either a constant or
the adaptive :math:`\bar r` of eq. (3.4), updated after each step.

=============  ===========  =========================================
array          shape        meaning
=============  ===========  =========================================
``theta``      (R, K, A)    parameters of each run
``D``          (R, K, A)    eligibility trace (3.7)
``b``          (R,)         baseline of each run
=============  ===========  =========================================
"""
from __future__ import annotations

import numpy as np

from .._checks import DIVERGENCE_LIMIT, check_int, check_real
from ..rng import as_generator
from . import exact
from .results import LearningResult, Recorder
from .simulation import fixed_policy_simulator

__all__ = ["kimura", "kimura_estimate"]


def _baseline(baseline, baseline_rate):
    kappa = check_real("baseline_rate", baseline_rate, low=0.0, high=1.0, low_open=True, high_open=True)
    if isinstance(baseline, str):
        if baseline != "adaptive":
            raise ValueError(f"baseline must be a number or 'adaptive'; got {baseline!r}")
        return None, kappa
    return check_real("baseline", baseline, low=-DIVERGENCE_LIMIT, high=DIVERGENCE_LIMIT), None


def kimura_estimate(mdp, policy, theta, *, gamma: float, T: int, baseline: float = 0.0, n_runs: int = 1,
                    rng=None, mu0="stationary"):
    """``n_runs`` estimates :math:`\\frac1T\\sum_t (r(t) - b) D(t)` at fixed ``theta`` (the step (3.8) without :math:`\\alpha(1-\\gamma)`).

    Returns
    -------
    ndarray, shape (n_runs, K, A)
    """
    gamma = check_real("gamma", gamma, low=0.0, high=1.0, high_open=True)
    b = check_real("baseline", baseline)
    T, n_runs = check_int("T", T), check_int("n_runs", n_runs)
    sim, thetas = fixed_policy_simulator(mdp, policy, theta, n_runs, rng, mu0)
    s = sim.s
    D = np.zeros((n_runs, *policy.shape))
    total = np.zeros_like(D)
    for _ in range(T):
        obs = policy.obs_of[s]
        a, score = policy.act(thetas, obs, sim.rng, check=False)
        D = score + gamma * D                                    # (3.6)-(3.7)
        s, r, *_ = sim.step_unchecked(a)
        total += (r - b)[:, None, None] * D
    return total / T


def kimura(mdp, policy, *, alpha: float, gamma: float, n_steps: int, n_runs: int = 1, baseline="adaptive",
           baseline_rate: float = 0.01, theta0=None, n_evals: int = 50, rng=None, mu0=None) -> LearningResult:
    """Kimura's on-line learner (3.6)–(3.8), ``n_runs`` runs at once.

    Parameters
    ----------
    alpha : float > 0
    gamma : float, 0 <= gamma < 1
        The trace's discount factor of (3.7).
    baseline : float or "adaptive"
        Constant :math:`b` (of magnitude <= 1e12, beyond which any run diverges), or :math:`\\bar r` of eq. (3.4) with rate ``baseline_rate``.

    Notes
    -----
    Implements Algorithm ``ch03-alg-kimura`` (chapter 3): step *k* of the box is the code marked
    ``# step k``. Runs are batched.
    """
    alpha = check_real("alpha", alpha, low=0.0, low_open=True)
    gamma = check_real("gamma", gamma, low=0.0, high=1.0, high_open=True)
    b_const, kappa = _baseline(baseline, baseline_rate)
    n_steps, n_runs = check_int("n_steps", n_steps), check_int("n_runs", n_runs)
    exact.check_model(mdp, policy)
    theta = policy.batch_theta(theta0, n_runs)                               # step 1
    rec = Recorder(mdp, policy, n_steps, n_evals, "Kimura")
    g = as_generator(rng)
    sim = mdp.simulator(n_runs, mu0, rng=g)                                  # step 1
    s, _ = sim.reset()                                                       # step 1: s_0 ~ mu0
    D = np.zeros_like(theta)                                                 # step 1
    b = np.full(n_runs, 0.0 if b_const is None else b_const)                 # step 1
    for t in range(n_steps):                                                 # step 2
        rec.record(t, theta)
        obs = policy.obs_of[s]                                               # step 2.1
        a, score = policy.act(theta, obs, g, check=False)                              # step 2.1
        D = score + gamma * D                                                # step 2.1: (3.6)-(3.7)
        s, r, *_ = sim.step_unchecked(a)                                     # step 2.2
        theta = theta + alpha * (1 - gamma) * (r - b)[:, None, None] * D     # step 2.2: (3.8)
        if kappa is not None:
            b = kappa * r + (1 - kappa) * b                                  # step 2.3: (3.4)
    rec.record(n_steps, theta)
    return rec.result(theta, baseline=b, D=D)                                # step 3
