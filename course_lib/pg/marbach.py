r"""Marbach & Tsitsiklis' on-line algorithm, eqs. (3.12)–(3.15).

A Markov reward process on *states* (actions are integrated out with the model):
one-stage reward :math:`g_i(\theta) = \sum_a \pi_\theta(i,a) r(i,a)` and transition
probabilities :math:`p_{ij}(\theta) = \sum_a \pi_\theta(i,a) P^a_{ij}`.  At state
:math:`i_k`:

.. math::

    \theta_{k+1} = \theta_k + \alpha_k\big(\nabla g_{i_k}(\theta_k) + (g_{i_k}(\theta_k) - \tilde\lambda_k) z_k\big)   \qquad (3.12)

    \tilde\lambda_{k+1} = \tilde\lambda_k + \eta\,\alpha_k\,(g_{i_k}(\theta_k) - \tilde\lambda_k)                        \qquad (3.13)

    z_{k+1} = \begin{cases} 0 & i_{k+1} = i^* \\ z_k + L_{i_k i_{k+1}}(\theta_{k+1}) & \text{otherwise}\end{cases}        \qquad (3.14)

    L_{ij}(\theta) = \nabla p_{ij}(\theta) / p_{ij}(\theta)                                                               \qquad (3.15)

It needs the model (:math:`P^a_{ij}` enters :math:`L`) and the hidden state, so it is
for MDPs only.  At fixed :math:`\theta` and :math:`\tilde\lambda = \eta`, the sum of the
bracket of (3.12) over a regenerative cycle from :math:`i^*` has mean
:math:`E[T]\nabla\eta`: unbiased.  (The thesis's :math:`\eta` in (3.13) is a rate, not the
average reward; it is ``lambda_rate`` here.)

=============  ===========  =============================================
array          shape        meaning
=============  ===========  =============================================
``theta``      (R, K, A)    parameters of each run
``z``          (R, K, A)    likelihood-ratio trace (3.14)
``lam``        (R,)         average-reward estimate :math:`\tilde\lambda`
=============  ===========  =============================================
"""
from __future__ import annotations

import numpy as np

from .._checks import check_index, check_int, check_real
from ..rng import as_generator
from ..sampling import categorical_from_uniforms
from . import exact
from .results import LearningResult, Recorder

__all__ = ["marbach", "marbach_estimate", "reward_gradient", "transition_likelihood_ratio"]


def _pi(policy, theta, s):
    return policy.probs(theta, policy.obs_of[s])                           # (R, A)


def _check_runs(mdp, policy, theta, s, name="s"):
    """Validated ``theta`` (R, K, A) and state indices ``s`` (R,) of ``mdp``."""
    exact.check_model(mdp, policy)
    theta = policy.check_theta(theta)
    if theta.ndim != 3:
        raise ValueError(f"theta must have a run axis, shape (R, K, A); got shape {theta.shape}")
    return theta, check_index(name, s, mdp.n_states, shape=theta.shape[:1])


def reward_gradient(mdp, policy, theta, s):
    """:math:`g_i(\\theta)` (R,) and :math:`\\nabla g_i(\\theta)` (R, K, A) at states ``s`` (R,), ``theta`` (R, K, A)."""
    theta, s = _check_runs(mdp, policy, theta, s)
    pi = _pi(policy, theta, s)
    r = mdp.R[s]                                                           # (R, A)
    g = (pi * r).sum(axis=1)
    phi = policy.features[policy.obs_of[s]]                                # (R, K)
    return g, phi[:, :, None] * (pi * (r - g[:, None]))[:, None, :]


def transition_likelihood_ratio(mdp, policy, theta, s, s_next):
    """:math:`L_{ij}(\\theta) = \\nabla p_{ij}/p_{ij}` of eq. (3.15), shape (R, K, A), at ``s``, ``s_next`` (R,).

    Raises ``ValueError`` for a transition of probability zero (:math:`L` is undefined there).
    """
    theta, s = _check_runs(mdp, policy, theta, s)
    s_next = check_index("s_next", s_next, mdp.n_states, shape=s.shape)
    pi = _pi(policy, theta, s)
    Pa = mdp.P[s, :, s_next]                                               # (R, A): P^a_{i j}
    p = (pi * Pa).sum(axis=1)
    if (p <= 0).any():
        r = int(np.flatnonzero(p <= 0)[0])
        raise ValueError(f"s_next must be reachable from s: run {r} has p[{s[r]}, {s_next[r]}] = 0")
    phi = policy.features[policy.obs_of[s]]
    return phi[:, :, None] * (pi * Pa / p[:, None] - pi)[:, None, :]


def _transition(mdp, policy, theta, s, rng):
    """Draw :math:`i_{k+1} \\sim p_{i_k \\cdot}(\\theta)` for every run: one uniform per run, shape (R,).

    Marbach's learner integrates the action out, so each run moves by the state chain
    :math:`p_{ij}(\\theta) = \\sum_a \\pi_\\theta(i,a) P^a_{ij}` of its *own* parameters -- a Markov
    reward process, not the MDP stepped by an action, hence a categorical draw
    (:func:`course_lib.sampling.categorical_from_uniforms`) rather than the MDP's simulator.

    Parameters
    ----------
    theta : ndarray, shape (R, K, A)
    s : ndarray of int, shape (R,)
    rng : numpy.random.Generator
    """
    pi = _pi(policy, theta, s)
    p = np.einsum("ra,ras->rs", pi, mdp.P[s])                              # p_{i.}(theta)
    return categorical_from_uniforms(p, rng.random(s.size), check=False)


def marbach_estimate(mdp, policy, theta, *, reset_state: int, n_steps: int, lam=None, n_runs: int = 1, rng=None):
    """Per-cycle sums of the bracket of (3.12) at fixed ``theta`` and :math:`\\tilde\\lambda` (default: the exact :math:`\\eta`).

    Returns
    -------
    terms : ndarray, shape (n_cycles, K, A)
        Mean :math:`E[T]\\nabla\\eta` when ``lam`` is :math:`\\eta`.
    lengths : ndarray of int, shape (n_cycles,)
    """
    exact.check_model(mdp, policy)
    i_star = check_index("reset_state", reset_state, mdp.n_states)
    n_steps, n_runs = check_int("n_steps", n_steps), check_int("n_runs", n_runs)
    theta = policy.check_theta(theta)
    if theta.ndim != 2:
        raise ValueError(f"theta must have shape (K, A) = {policy.shape}; got shape {theta.shape}")
    theta = np.broadcast_to(theta, (n_runs, *policy.shape))
    lam = exact.average_reward(mdp, policy, theta[0]) if lam is None else check_real("lam", lam)
    g_rng = as_generator(rng)
    s = np.full(n_runs, i_star)
    z = np.zeros((n_runs, *policy.shape))
    acc, length = np.zeros_like(z), np.zeros(n_runs, dtype=int)
    terms, lengths = [], []
    for _ in range(n_steps):
        g, dg = reward_gradient(mdp, policy, theta, s)
        acc += dg + (g - lam)[:, None, None] * z
        length += 1
        s_next = _transition(mdp, policy, theta, s, g_rng)
        z = z + transition_likelihood_ratio(mdp, policy, theta, s, s_next)
        done = s_next == i_star
        if done.any():
            terms.append(acc[done].copy())
            lengths.append(length[done].copy())
            acc[done], length[done], z[done] = 0.0, 0, 0.0
        s = s_next
    return np.concatenate(terms), np.concatenate(lengths)


def marbach(mdp, policy, *, alpha: float, reset_state: int, n_steps: int, n_runs: int = 1,
            lambda_rate: float = 1.0, theta0=None, n_evals: int = 50, rng=None) -> LearningResult:
    """Marbach's on-line learner (3.12)–(3.15), ``n_runs`` runs at once, all started in ``reset_state``.

    Parameters
    ----------
    alpha : float > 0
    reset_state : int
        The recurrent state :math:`i^*` at which the trace is reset (3.14).
    lambda_rate : float > 0
        The :math:`\\eta` of (3.13): :math:`\\tilde\\lambda` moves at rate :math:`\\eta\\alpha`.

    Notes
    -----
    Implements Algorithm ``ch03-alg-marbach`` (chapter 3): step *k* of the box is the code marked
    ``# step k``. Runs are batched; :math:`\\alpha_k = \\alpha`
    is constant and :math:`\\tilde\\lambda_0 = 0`.
    """
    exact.check_model(mdp, policy)
    alpha = check_real("alpha", alpha, low=0.0, low_open=True)
    rate = check_real("lambda_rate", lambda_rate, low=0.0, low_open=True)
    if rate * alpha > 1:
        raise ValueError(f"lambda_rate * alpha must be <= 1 for (3.13) to average; got {rate * alpha:g}")
    i_star = check_index("reset_state", reset_state, mdp.n_states)
    n_steps, n_runs = check_int("n_steps", n_steps), check_int("n_runs", n_runs)
    theta = policy.batch_theta(theta0, n_runs)                                 # step 1
    g_rng = as_generator(rng)
    s = np.full(n_runs, i_star)                                                # step 1
    z, lam = np.zeros_like(theta), np.zeros(n_runs)                            # step 1
    rec = Recorder(mdp, policy, n_steps, n_evals, "Marbach")
    for t in range(n_steps):                                                   # step 2
        rec.record(t, theta)
        g, dg = reward_gradient(mdp, policy, theta, s)                         # step 2.1
        theta = theta + alpha * (dg + (g - lam)[:, None, None] * z)            # step 2.1: (3.12)
        rec.check(t + 1, theta)
        lam = lam + rate * alpha * (g - lam)                                   # step 2.2: (3.13)
        s_next = _transition(mdp, policy, theta, s, g_rng)                     # step 2.3
        L = transition_likelihood_ratio(mdp, policy, theta, s, s_next)         # step 2.4: (3.15)
        z = np.where((s_next == i_star)[:, None, None], 0.0, z + L)            # step 2.4: (3.14)
        s = s_next
    rec.record(n_steps, theta)
    return rec.result(theta, **{"lambda": lam})                                # step 3
