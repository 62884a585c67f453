r"""Jaakkola, Singh & Jordan's Monte-Carlo policy improvement for POMDPs, eqs. (3.16)-(3.17) (chapter 5).

The policy is a table of action probabilities per *observation*, :math:`\pi(a|m)`.  Its
values are average-reward (differential) action values on observations,

.. math:: Q(m, a) = \mathbb E\Big[\sum_{k\ge0}(r_{t+k+1} - \eta) \,\Big|\, m_t = m, a_t = a\Big],\qquad
          V(m) = \sum_a\pi(a|m)Q(m,a),

and the policy improves while some observation has an action better than average,

.. math:: \max_a[Q(m,a) - V(m)] > 0 \qquad (3.16)

by :math:`\pi(a|m) \leftarrow \pi(a|m) + \epsilon[Q(m,a) - V(m)]` (3.17).  As printed, (3.17)
does not keep :math:`\pi(\cdot|m)` a distribution (:math:`\sum_a[Q - V]` need not be 0, and
probabilities can go negative), so the step here is followed by the Euclidean projection
onto the simplex (:func:`project_simplex`).  Because :math:`\partial\eta/\partial\pi(a|m) = d(m)Q(m,a)`
(the policy-gradient theorem on observations), (3.17) is a projected gradient step with
the state weighting :math:`d(m)` dropped: for small :math:`\epsilon` it cannot decrease
:math:`\eta`, and it stops where no observation has a positive advantage — a local maximum.

:func:`observation_q` computes :math:`Q(m, a)` exactly from the model (the stationary
:math:`d(s|m)` averages the hidden states sharing an observation); :func:`mc_observation_q`
estimates it from one long batched simulation, with the average reward replaced by an
estimate from the same path — the path's mean reward over its first ``T = n_steps - horizon``
steps, one value per path (the thesis says only "an incremental estimation"; this is the
book's choice) — or by a given ``eta`` (e.g. the true one, as a control); :func:`jaakkola_online` is the on-line version the
thesis mentions, "where the policy is changed at the same time with the calculation of the
Q-values".
"""
from __future__ import annotations

import numpy as np

from ..mdp import FiniteMDP
from .._checks import ArgumentTypeError, check_array, check_distribution, check_index, check_int, check_real
from ..rng import as_generator
from ..sampling import categorical_from_uniforms, inverse_cdf

__all__ = ["project_simplex", "observation_q", "truncated_observation_q", "mc_observation_q", "jaakkola",
           "jaakkola_online"]


def project_simplex(v) -> np.ndarray:
    """Euclidean projection of each row of ``v`` (..., A) onto the probability simplex; shape of ``v``."""
    v = check_array("v", v)
    if v.ndim == 0 or v.shape[-1] == 0:
        raise ArgumentTypeError(f"v must be an array with at least one entry on its last axis; got shape {v.shape}")
    return _project_simplex(v)


def _project_simplex(v):
    """:func:`project_simplex` without the checks (the per-step loop of :func:`jaakkola_online`)."""
    u = -np.sort(-v, axis=-1)
    css = np.cumsum(u, axis=-1) - 1.0
    k = np.arange(1, v.shape[-1] + 1)
    rho = (u - css / k > 0).sum(axis=-1, keepdims=True)
    tau = np.take_along_axis(css, rho - 1, axis=-1) / rho
    return np.maximum(v - tau, 0.0)


def _check_problem(mdp, obs_of, pi, name="pi"):
    """Validate ``mdp``, ``obs_of`` (S,) and the policy table ``pi`` (n_obs, A), ``n_obs = max(obs_of) + 1``.

    Observations are numbered ``0 .. n_obs - 1`` with ``n_obs <= S`` (``-1`` never means the last).
    """
    if not isinstance(mdp, FiniteMDP):
        raise ArgumentTypeError(f"mdp must be a FiniteMDP; got {type(mdp).__name__}")
    if np.ndim(obs_of) != 1:
        raise ValueError(f"obs_of must have shape ({mdp.n_states},), one observation per state; got shape "
                         f"{np.shape(obs_of)}")
    obs_of = check_index("obs_of", obs_of, mdp.n_states, shape=(mdp.n_states,))
    n_obs = int(obs_of.max()) + 1
    pi = check_array(name, pi)
    if pi.shape != (n_obs, mdp.n_actions):
        raise ValueError(f"{name} must have shape (n_obs, A) = {(n_obs, mdp.n_actions)} (obs_of names {n_obs} "
                         f"observations); got shape {pi.shape}")
    return obs_of, check_distribution(name, pi)


def observation_q(mdp: FiniteMDP, obs_of, pi):
    """Exact ``(Q, V, eta, d_obs)`` on observations: Q (n_obs, A), V and d_obs (n_obs,)."""
    obs_of, pi = _check_problem(mdp, obs_of, pi)
    n_obs = len(pi)
    pi_s = pi[obs_of]
    P_pi, r_pi = mdp.transition_matrix(pi_s), mdp.reward_vector(pi_s)
    d = mdp.stationary_distribution(pi_s)
    eta = float(d @ r_pi)
    S = mdp.n_states
    h = np.linalg.solve(np.eye(S) - P_pi + np.outer(np.ones(S), d), r_pi - eta)
    q_s = mdp.R - eta + mdp.P @ h
    d_obs = np.bincount(obs_of, weights=d, minlength=n_obs)
    Q = np.stack([np.bincount(obs_of, weights=d * q_s[:, a], minlength=n_obs) for a in range(mdp.n_actions)], 1)
    Q = Q / np.maximum(d_obs, 1e-300)[:, None]
    return Q, (pi * Q).sum(1), eta, d_obs


def truncated_observation_q(mdp: FiniteMDP, obs_of, pi, horizon: int) -> np.ndarray:
    r"""Exact mean of the truncated differential return with the *true* :math:`\eta`, on observations (n_obs, A).

    :math:`Q_H(s,a) = \sum_{k<H}E[r_{t+k} - \eta \mid s_t = s, a_t = a]`, averaged over the states of
    each observation with the stationary :math:`d(s|m)`; tends to :func:`observation_q`'s ``Q``
    as ``horizon`` grows.  :func:`mc_observation_q` estimates it, except that it uses
    :math:`\hat\eta` for :math:`\eta`.
    """
    obs_of, pi = _check_problem(mdp, obs_of, pi)
    n_obs = len(pi)
    horizon = check_int("horizon", horizon)
    pi_s = pi[obs_of]
    P_pi, r_pi = mdp.transition_matrix(pi_s), mdp.reward_vector(pi_s)
    d = mdp.stationary_distribution(pi_s)
    eta = float(d @ r_pi)
    u, q_s = r_pi - eta, mdp.R - eta                                          # k = 0
    for _ in range(1, horizon):
        q_s = q_s + mdp.P @ u                                                 # E[r_{t+k} - eta | s, a]
        u = P_pi @ u
    d_obs = np.bincount(obs_of, weights=d, minlength=n_obs)
    Q = np.stack([np.bincount(obs_of, weights=d * q_s[:, a], minlength=n_obs) for a in range(mdp.n_actions)], 1)
    return Q / np.maximum(d_obs, 1e-300)[:, None]


def mc_observation_q(mdp: FiniteMDP, obs_of, pi, *, n_steps: int, horizon: int, n_runs: int = 32, eta=None,
                     rng=None):
    r"""Monte-Carlo ``(Q, counts, eta_hat)``: truncated differential returns of ``horizon`` steps, ``n_runs`` paths.

    Every pair :math:`(m_t, a_t)`, :math:`t < T = ` ``n_steps - horizon``, gets
    :math:`G_t = \sum_{k<H}(r_{t+k} - \hat\eta)` (the differential return of (3.16)-(3.17),
    truncated).  With ``eta=None``, :math:`\hat\eta` is the path's mean reward over its first
    :math:`T` steps — one fixed value per path, subtracted from every pair of that path (not a
    running estimate); a float ``eta`` is used instead for every path (e.g. the true
    :math:`\eta`, to separate the bias of :math:`\hat\eta` from that of truncation).  The
    returned ``eta_hat`` is the mean over paths of their mean reward over all ``n_steps``.

    The path is drawn here with :func:`course_lib.sampling.inverse_cdf`, not by
    :meth:`FiniteMDP.simulator`: its start states are uniform integers (``rng.integers``),
    which the simulator's ``reset`` (an inverse-CDF draw from ``mu0`` at ``rng.random``)
    cannot reproduce, and the simulator takes no start states as a reset option.
    """
    obs_of, pi = _check_problem(mdp, obs_of, pi)
    n_obs = len(pi)
    horizon, n_runs = check_int("horizon", horizon), check_int("n_runs", n_runs)
    n_steps = check_int("n_steps", n_steps)
    if n_steps <= horizon:
        raise ValueError(f"n_steps must exceed horizon ({horizon}); got {n_steps}")
    if eta is not None:
        eta = check_real("eta", eta)
    g = as_generator(rng)
    cum_P, cum_pi = np.cumsum(mdp.P, axis=2), np.cumsum(pi, axis=1)
    s = g.integers(mdp.n_states, size=n_runs)
    obs, acts, rew = [], [], []
    for _ in range(n_steps):
        m = obs_of[s]
        a = inverse_cdf(cum_pi[m], g.random(n_runs), check=False)      # checked tables, uniforms: valid
        obs.append(m)
        acts.append(a)
        rew.append(mdp.R[s, a])
        s = inverse_cdf(cum_P[s, a], g.random(n_runs), check=False)
    obs, acts, rew = np.array(obs), np.array(acts), np.array(rew)              # (T, R)
    eta_hat = np.cumsum(rew, axis=0) / np.arange(1, n_steps + 1)[:, None]      # mean reward of the first t+1 steps
    c = np.concatenate([np.zeros((1, n_runs)), np.cumsum(rew, axis=0)])
    T = n_steps - horizon
    base = eta_hat[T - 1] if eta is None else eta                              # one value per path (or given)
    G = c[horizon:horizon + T] - c[:T] - horizon * base                        # sum_{k<H} (r - eta_hat)
    idx = (obs[:T] * mdp.n_actions + acts[:T]).reshape(-1)
    counts = np.bincount(idx, minlength=n_obs * mdp.n_actions).reshape(n_obs, mdp.n_actions)
    sums = np.bincount(idx, weights=G.reshape(-1), minlength=n_obs * mdp.n_actions).reshape(n_obs, mdp.n_actions)
    return sums / np.maximum(counts, 1), counts, float(eta_hat[-1].mean())


def jaakkola(mdp: FiniteMDP, obs_of, pi0, *, epsilon: float, n_iters: int, tol: float = 1e-6, estimate=None):
    """Iterate (3.16)-(3.17) from ``pi0``; stops when max advantage <= ``tol`` (a local maximum).

    ``epsilon > 0`` is the step size of (3.17), not a probability: any positive value is
    valid, since every step is projected back onto the simplex (a large one jumps to a vertex).
    ``tol >= 0``: a ``tol`` above every advantage stops at once (the list then holds ``pi0``
    only, so the number of policies returned depends on ``tol``).  ``estimate(pi) -> Q``
    replaces the exact :func:`observation_q` (e.g. a Monte-Carlo estimate).  Returns the list
    of policies and the exact :math:`\\eta` of each.

    Notes
    -----
    Implements Algorithm ``ch05-alg-jaakkola`` (chapter 5): step *k* of the box is the code
    marked ``# step k``.  :func:`jaakkola_online` is the on-line version, not boxed.
    """
    obs_of, pi = _check_problem(mdp, obs_of, pi0, "pi0")
    epsilon = check_real("epsilon", epsilon, low=0.0, low_open=True)
    n_iters = check_int("n_iters", n_iters)
    tol = check_real("tol", tol, low=0.0)
    if estimate is not None and not callable(estimate):
        raise ArgumentTypeError(f"estimate must be None or a function pi -> Q; got {type(estimate).__name__}")
    policies, etas = [pi.copy()], [observation_q(mdp, obs_of, pi)[2]]      # step 1
    for _ in range(n_iters):                                               # step 2
        # step 2.1
        Q = observation_q(mdp, obs_of, pi)[0] if estimate is None else _estimated(estimate, pi)
        # step 2.2
        adv = Q - (pi * Q).sum(1, keepdims=True)
        # (3.16): an improving action exists only where it is not already taken with probability 1
        # step 2.3
        room = np.where(pi < 1.0, adv, -np.inf)
        if room.max() <= tol:
            break
        # step 2.4
        pi = _projected_step(pi, epsilon, adv)                                 # (3.17), then projection
        policies.append(pi.copy())
        etas.append(observation_q(mdp, obs_of, pi)[2])
    return policies, np.array(etas)                                        # step 3


def _projected_step(pi, epsilon, adv):
    """``project_simplex(pi + epsilon * adv)``, refusing a step so large that it overflows."""
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):     # refused just below
        p = _project_simplex(pi + epsilon * adv) if np.isfinite(pi + epsilon * adv).all() else None
    if p is None or not np.isfinite(p).all():
        raise ValueError(f"epsilon must keep the step (3.17) finite; got {epsilon!r} (try a smaller epsilon)")
    return p


def _estimated(estimate, pi):
    Q = np.asarray(estimate(pi))
    if Q.shape != pi.shape or not np.issubdtype(Q.dtype, np.number) or not np.isfinite(Q).all():
        raise ValueError(f"estimate must return finite Q-values of shape {pi.shape}; got {Q.dtype} {Q.shape}")
    return Q


def jaakkola_online(mdp: FiniteMDP, obs_of, pi0, *, epsilon: float, horizon: int, q_rate: float, n_steps: int,
                    n_runs: int = 1, n_evals: int = 50, rng=None):
    r"""On-line (3.16)-(3.17): the policy moves at every step while the Monte-Carlo Q-values are being computed.

    Each of ``n_runs`` independent learners follows its own policy along one path.  When the
    pair :math:`(m_t, a_t)` has ``horizon`` rewards behind it, its truncated differential return
    :math:`G = \sum_{k<H} r_{t+k} - H\hat\eta` (with the running average :math:`\hat\eta` of all
    rewards so far) moves :math:`Q(m_t, a_t)` by ``q_rate`` :math:`(G - Q)`, and the row
    :math:`\pi(\cdot|m_t)` takes the step (3.17) with those current estimates, projected onto the
    simplex; ``epsilon > 0`` is that step size (any positive value, as for :func:`jaakkola`),
    ``q_rate`` in (0, 1].  Returns ``(steps, eta, pi)``: checkpoints (E,), the exact
    :math:`\eta` of every run's policy there (R, E), and the final policies (R, n_obs, A).

    The paths are drawn here with :func:`course_lib.sampling.inverse_cdf`, not by
    :meth:`FiniteMDP.simulator`: their start states are uniform integers (``rng.integers``),
    which the simulator's ``reset`` (an inverse-CDF draw from ``mu0`` at ``rng.random``)
    cannot reproduce, and the simulator takes no start states as a reset option.
    """
    epsilon = check_real("epsilon", epsilon, low=0.0, low_open=True)
    q_rate = check_real("q_rate", q_rate, low=0.0, low_open=True, high=1.0)
    horizon, n_steps, n_runs = check_int("horizon", horizon), check_int("n_steps", n_steps), check_int("n_runs", n_runs)
    n_evals = check_int("n_evals", n_evals, low=2)
    obs_of, pi0 = _check_problem(mdp, obs_of, pi0, "pi0")
    n_obs, A = len(pi0), mdp.n_actions
    pi = np.repeat(pi0[None], n_runs, 0)                                   # (R, n_obs, A)
    g = as_generator(rng)
    cum_P = np.cumsum(mdp.P, axis=2)
    runs = np.arange(n_runs)
    s = g.integers(mdp.n_states, size=n_runs)
    Q = np.zeros((n_runs, n_obs, A))
    buf_m, buf_a = np.zeros((horizon, n_runs), int), np.zeros((horizon, n_runs), int)
    buf_r = np.zeros((horizon, n_runs))
    total = np.zeros(n_runs)
    steps = np.unique(np.linspace(0, n_steps, n_evals).astype(int))
    due, etas = set(steps.tolist()), []
    for t in range(n_steps):
        if t in due:
            etas.append([observation_q(mdp, obs_of, p)[2] for p in pi])
        m = obs_of[s]
        a = categorical_from_uniforms(pi[runs, m], g.random(n_runs), check=False)   # rows stay on the simplex
        r = mdp.R[s, a]
        s = inverse_cdf(cum_P[s, a], g.random(n_runs), check=False)
        j = t % horizon
        buf_m[j], buf_a[j], buf_r[j] = m, a, r
        total += r
        if t + 1 >= horizon:                                                # the pair of step t - H + 1 is complete
            k = (t + 1) % horizon
            m0, a0 = buf_m[k], buf_a[k]
            G = buf_r.sum(0) - horizon * total / (t + 1)                    # running average-reward estimate
            Q[runs, m0, a0] += q_rate * (G - Q[runs, m0, a0])
            q = Q[runs, m0]                                                 # (R, A)
            adv = q - (pi[runs, m0] * q).sum(1, keepdims=True)
            pi[runs, m0] = _projected_step(pi[runs, m0], epsilon, adv)      # (3.17), then projection
    etas.append([observation_q(mdp, obs_of, p)[2] for p in pi])
    return steps, np.array(etas).T, pi
