r"""Williams' REINFORCE with the adaptive baseline of eqs. (3.4)–(3.5).

Thesis eqs. (3.1), (3.4), (3.5), with :math:`e = \nabla_\theta \ln \mu_a(\theta, y)`:

.. math::

    \Delta\theta = \alpha (r - b)\, e                                             \qquad (3.1)

    \bar r(t) = \kappa\, r(t-1) + (1-\kappa)\,\bar r(t-1)                          \qquad (3.4)

    \theta(t+1) = \theta(t) + \alpha\,(r(t) - \bar r(t))\, e(t)                    \qquad (3.5)

(the thesis calls the averaging rate of (3.4) :math:`\gamma`; it is no discount factor,
so it is ``baseline_rate`` = :math:`\kappa` here).  Equation (3.5) is the
*immediate-reward* form: :math:`r(t)` is the consequence of :math:`e(t)` alone.  With
delayed rewards Williams' REINFORCE sums over an episode,
:math:`\Delta\theta = \alpha \sum_t (r(t) - \bar r(t)) \cdot \sum_t e(t)`, which is what
:func:`reinforce` does, an episode ending each time the chain re-enters a recurrent
``reset_state`` :math:`i^*` (regenerative cycles, as in Marbach's method).  With
:math:`\bar r = \eta` its expected step is :math:`\alpha E[T]\,\nabla\eta` — unbiased —
because :math:`\eta = E[R]/E[T]` over cycles (renewal theory).

=============  ===========  ===============================================
array          shape        meaning
=============  ===========  ===============================================
``theta``      (R, K, A)    parameters of each run
``e_sum``      (R, K, A)    :math:`\sum_t e(t)` over the current episode
``adv_sum``    (R,)         :math:`\sum_t (r(t) - \bar r(t))` over it
``r_bar``      (R,)         baseline (3.4)
=============  ===========  ===============================================
"""
from __future__ import annotations

import numpy as np

from .._checks import check_int, check_real
from ._common import Recorder, Simulator, check_state, fixed_policy_simulator, initial_theta

__all__ = ["reinforce", "reinforce_estimate"]


def reinforce_estimate(mdp, policy, theta, *, reset_state: int, baseline: float, n_steps: int, n_runs: int = 1,
                       rng=None):
    """Per-episode REINFORCE terms :math:`(R - bT)\\sum_t e(t)` at fixed ``theta``.

    Episodes are the cycles between visits to ``reset_state``; every run starts there.

    Returns
    -------
    terms : ndarray, shape (n_episodes, K, A)
        :math:`E[\\text{terms}] = E[T]\\,\\nabla\\eta` when ``baseline`` is :math:`\\eta`.
    lengths : ndarray of int, shape (n_episodes,)
    """
    i_star = check_state(mdp, reset_state)
    b = check_real("baseline", baseline)
    n_steps, n_runs = check_int("n_steps", n_steps), check_int("n_runs", n_runs)
    sim, thetas = fixed_policy_simulator(mdp, policy, theta, n_runs, rng, np.eye(mdp.n_states)[i_star])
    e_sum = np.zeros((n_runs, *policy.shape))
    adv, length = np.zeros(n_runs), np.zeros(n_runs, dtype=int)
    terms, lengths = [], []
    for _ in range(n_steps):
        obs, a = sim.act(thetas)
        e_sum += policy.grad_log_prob(thetas, obs, a)
        adv += sim.step(a) - b
        length += 1
        done = sim.s == i_star
        if done.any():
            terms.append(adv[done, None, None] * e_sum[done])
            lengths.append(length[done])
            e_sum[done], adv[done], length[done] = 0.0, 0.0, 0
    return np.concatenate(terms), np.concatenate(lengths)


def reinforce(mdp, policy, *, alpha: float, reset_state: int, n_steps: int, n_runs: int = 1,
              baseline_rate: float = 0.01, theta0=None, n_evals: int = 50, rng=None) -> LearningResult:
    """Episodic REINFORCE with the adaptive baseline (3.4), updating at the end of each episode.

    Parameters
    ----------
    alpha : float > 0
    reset_state : int
        Recurrent state :math:`i^*` whose visits end episodes; runs start there.
    baseline_rate : float in (0, 1)
        :math:`\\kappa` of eq. (3.4).
    """
    alpha = check_real("alpha", alpha, low=0.0, low_open=True)
    kappa = check_real("baseline_rate", baseline_rate, low=0.0, high=1.0, low_open=True, high_open=True)
    i_star = check_state(mdp, reset_state)
    n_steps, n_runs = check_int("n_steps", n_steps), check_int("n_runs", n_runs)
    sim = Simulator(mdp, policy, n_runs, rng, np.eye(mdp.n_states)[i_star])
    theta = initial_theta(policy, theta0, n_runs)
    e_sum = np.zeros_like(theta)
    adv, r_bar = np.zeros(n_runs), np.zeros(n_runs)
    rec = Recorder(mdp, policy, n_steps, n_evals, "REINFORCE")
    for t in range(n_steps):
        rec.record(t, theta)
        obs, a = sim.act(theta)
        e_sum += policy.grad_log_prob(theta, obs, a)             # e(t), summed over the episode
        r = sim.step(a)
        adv += r - r_bar                                          # r(t) - r_bar(t), summed
        r_bar = kappa * r + (1 - kappa) * r_bar                   # (3.4)
        done = sim.s == i_star
        if done.any():
            theta[done] += alpha * adv[done, None, None] * e_sum[done]   # (3.5), episodic form
            e_sum[done], adv[done] = 0.0, 0.0
    rec.record(n_steps, theta)
    return rec.result(theta, r_bar=r_bar)
