r"""Baird & Moore's VAPS with the SARSA-policy error, eqs. (3.18)-(3.23) (chapter 5).

The weights :math:`w` are a Q-table and the policy is Boltzmann in them,
:math:`\pi(a|s) \propto \exp(Q(s,a)/\tau)`, so one set of weights is both value function
and policy.  Along an episode the trace collects the policy's score (3.18)-(3.19),

.. math:: e_t = \sum_{i \le t}\nabla_w\ln\pi(u_i|s_i),

and each transition :math:`(s_{t-1}, u_{t-1}, R_{t-1}, s_t)` contributes the error

.. math::
    \epsilon_{SARSA}(s_t) = \tfrac12\,\mathbb E^2\big[R_{t-1} + \gamma Q(s_t, u_t) - Q(s_{t-1}, u_{t-1})\big] \qquad (3.21)

    \epsilon(s_t) = (1-\beta)\,\epsilon_{SARSA}(s_t) + \beta\,(b - \gamma^{t-1}R_{t-1})     \qquad (3.20)

to the update :math:`\Delta w = -\alpha[\partial\epsilon/\partial w + \epsilon\, e_t]` (3.22)-(3.23).

Two modelling choices, stated because the thesis leaves them open:

* **"E²"** is the square of the *expected* TD error.  The agent knows its own policy, so
  the expectation over :math:`u_t` is taken exactly, :math:`\bar\delta = R + \gamma\sum_{a'}\pi(a'|s_t)Q(s_t,a') - Q`;
  with deterministic transitions (as here) :math:`\bar\delta` is then exact.  (Squaring a
  *sampled* TD error would add its variance to the objective and move the minimiser away
  from the Bellman solution — the double-sampling problem of residual gradients.)
* **Discounting** :math:`\gamma^{t-1}` counts the first reward of an episode undiscounted, so
  that with :math:`\beta = 1` the expected update is :math:`\alpha\nabla J` for
  :math:`J = \mathbb E\sum_{k\ge0}\gamma^k R_k`, the MDP's discounted value from :math:`\mu_0`.

With :math:`\beta = 0`, any Q satisfying the Bellman equation of its own Boltzmann policy
makes every :math:`\bar\delta` vanish, hence :math:`\epsilon = 0` and :math:`\partial\epsilon = 0`:
a fixed point.  With :math:`\beta = 1`, :math:`\partial\epsilon/\partial w = 0` and the update is
REINFORCE with baseline :math:`b`.

=============  ============  ======================================
array          shape         meaning
=============  ============  ======================================
``Q``          (R, S, A)     weights of each run
``E``          (R, S, A)     trace :math:`e_t`
=============  ============  ======================================
"""
from __future__ import annotations

import numpy as np

from ..mdp import FiniteMDP
from .._checks import (DIVERGENCE_LIMIT, ArgumentTypeError, check_array, check_distribution, check_finite_state,
                       check_index, check_int, check_real)
from ..rng import as_generator
from ..sampling import categorical_from_uniforms, inverse_cdf, softmax

__all__ = ["boltzmann", "vaps_grad_terms", "vaps", "vaps_episode_updates", "sarsa_bellman_residual", "vaps_objective"]


def boltzmann(Q, tau: float) -> np.ndarray:
    """The Boltzmann policy of a Q-table, :math:`\\pi(a|s) \\propto e^{Q(s,a)/\\tau}` over the last axis.

    VAPS's one set of weights is both value function and policy through this map: the
    soft-max (:func:`course_lib.sampling.softmax`) of :math:`Q/\\tau`, same shape as ``Q``.

    >>> boltzmann(np.array([[0.0, np.log(3.0)]]), 1.0).round(12).tolist()
    [[0.25, 0.75]]
    """
    Q = check_array("Q", Q)
    if Q.ndim == 0:
        raise ArgumentTypeError("Q must be an array with actions on its last axis; got a scalar")
    tau = check_real("tau", tau, low=0.0, low_open=True)
    with np.errstate(over="ignore"):
        z = Q / tau
    if not np.isfinite(z).all():
        raise ValueError(f"Q / tau must be finite (Q too large for tau = {tau!r}); got max |Q| = {np.abs(Q).max():.3g}")
    return _boltzmann(Q, tau)


def _boltzmann(Q, tau, check=True):
    """:func:`boltzmann` of a checked ``Q`` and ``tau``; ``check=False`` (the learners' per-step path) skips
    the soft-max's own finiteness check, nothing else."""
    return softmax(np.asarray(Q, dtype=float) / tau, check=check)


def _score(pi_s, a, tau):
    """:math:`\\nabla_{Q(s,\\cdot)}\\ln\\pi(a|s) = (e_a - \\pi(s,\\cdot))/\\tau`, shape (R, A)."""
    return (np.eye(pi_s.shape[-1])[a] - pi_s) / tau


def vaps_grad_terms(Q, tau, gamma, s, a, r, s2, terminal, beta, b, discount):
    """Error (3.20) and its gradient for one batched transition of ``R`` runs.

    Parameters
    ----------
    Q : array_like, shape (R, S, A)
        Weights of each run.
    tau, gamma, beta, b : float
        Temperature (> 0), discount and mixing weight (both in [0, 1]; ``beta = 1`` is REINFORCE), and
        the baseline (magnitude <= 1e12).
    s, a, s2 : array_like of int, shape (R,)
        The transition ``s --a--> s2`` of each run: states in ``[0, S)``, actions in ``[0, A)``, ``S`` and
        ``A`` read from the shape of ``Q``.
    r : array_like, shape (R,)
        Its reward.
    terminal : array_like of bool, shape (R,)
        Whether ``s2`` is terminal (its value is then 0).
    discount : float or array_like, shape (R,)
        :math:`\\gamma^{t-1}` of (3.20), >= 0.

    Returns
    -------
    eps : ndarray, shape (R,)
    d_eps : ndarray, shape (R, S, A)
    delta : ndarray, shape (R,)
        The expected TD error.
    """
    Q = check_array("Q", Q, shape=(None, None, None))
    R_, S, A = Q.shape
    tau = check_real("tau", tau, low=0.0, low_open=True)
    gamma, beta = check_real("gamma", gamma, low=0.0, high=1.0), check_real("beta", beta, low=0.0, high=1.0)
    b = _check_baseline("b", b)
    s, s2 = _index_of_q("s", s, S, Q.shape), _index_of_q("s2", s2, S, Q.shape)
    a = _index_of_q("a", a, A, Q.shape)
    r = check_array("r", r, shape=(R_,))
    terminal = np.asarray(terminal)
    if terminal.dtype != bool or terminal.shape != (R_,):
        raise ArgumentTypeError(f"terminal must be a boolean array of shape ({R_},); got {terminal.dtype} "
                                f"{terminal.shape}")
    discount = check_array("discount", discount)
    if discount.shape not in ((), (R_,)) or (discount < 0).any():
        raise ValueError(f"discount must be a non-negative number or array of shape ({R_},); got {discount}")
    return _grad_terms(Q, tau, gamma, s, a, r, s2, terminal, beta, b, discount)


def _index_of_q(name, i, n, q_shape):
    """``check_index`` for a state or action of the Q-table, whose shape sets the range (and is named)."""
    R_, S, A = q_shape
    try:
        return check_index(name, i, n, shape=(R_,))
    except ValueError as e:
        axis = "states, axis 1" if name in ("s", "s2") else "actions, last axis"
        raise type(e)(f"{e} ({n} = the {axis} of Q, shape {q_shape})") from None


def _check_baseline(name, b) -> float:
    """The baseline of (3.20): a real number of magnitude <= DIVERGENCE_LIMIT (beyond it every update overflows)."""
    b = check_real(name, b)
    if abs(b) > DIVERGENCE_LIMIT:
        raise ValueError(f"{name} must have magnitude <= {DIVERGENCE_LIMIT:g} (it scales the error (3.20) and "
                         f"every update); got {b:g}")
    return b


def _grad_terms(Q, tau, gamma, s, a, r, s2, terminal, beta, b, discount, check=True):
    R_, S, A = Q.shape
    runs = np.arange(R_)
    pi2 = _boltzmann(Q[runs, s2], tau, check)                                  # (R, A)
    v2 = np.where(terminal, 0.0, (pi2 * Q[runs, s2]).sum(1))
    delta = r + gamma * v2 - Q[runs, s, a]                                     # expected TD error
    # d/dQ(s2, b) of sum_a' pi(a'|s2) Q(s2, a') = pi(b) (1 + (Q(s2, b) - V(s2)) / tau)
    dv2 = np.where(terminal[:, None], 0.0, pi2 * (1 + (Q[runs, s2] - v2[:, None]) / tau))
    d_eps = np.zeros_like(Q)
    d_eps[runs, s2] += (1 - beta) * delta[:, None] * gamma * dv2
    d_eps[runs, s, a] -= (1 - beta) * delta
    eps = (1 - beta) * 0.5 * delta ** 2 + beta * (b - discount * r)
    return eps, d_eps, delta


def _check_mdp(mdp) -> None:
    if not isinstance(mdp, FiniteMDP):
        raise ArgumentTypeError(f"mdp must be a FiniteMDP; got {type(mdp).__name__}")


def _terminal_states(mdp, mu0):
    """Validate an episodic ``mdp`` and a start distribution ``mu0`` on its non-terminal states.

    Returns the terminal states (absorbing, zero reward), bool (S,), and ``mu0`` as floats (S,).
    """
    _check_mdp(mdp)
    terminal_states = np.array([np.allclose(mdp.P[s, :, s], 1) and np.allclose(mdp.R[s], 0)
                                for s in range(mdp.n_states)])
    if not terminal_states.any():
        raise ValueError("mdp must be episodic for VAPS: at least one absorbing, zero-reward terminal state")
    mu0 = check_distribution("mu0", mu0, shape=(mdp.n_states,))
    if np.any(mu0[terminal_states] > 0):
        raise ValueError(f"mu0 must be a distribution over the MDP's non-terminal states; it puts mass on the "
                         f"terminal states {np.flatnonzero(terminal_states & (mu0 > 0)).tolist()}")
    return terminal_states, mu0


def _check_q(Q, mdp):
    return check_array("Q", Q, shape=(mdp.n_states, mdp.n_actions))


def vaps(mdp: FiniteMDP, mu0, *, alpha: float, beta: float, tau: float = 1.0, baseline: float = 0.0,
         n_steps: int, horizon: int = 100, n_runs: int = 1, Q0=None, rng=None):
    """On-line VAPS (3.18)-(3.23), ``n_runs`` runs at once; episodes restart from ``mu0`` at the goal or after ``horizon`` steps.

    ``beta`` in [0, 1] mixes the errors of (3.20) (``beta = 1``: REINFORCE with baseline
    ``baseline``); ``baseline`` is a real number of magnitude <= 1e12.
    ``Q0`` is the initial Q-table, (S, A) for every run or (R, S, A); zeros by default.
    Returns ``Q`` (R, S, A) and the episode returns completed by each run (list of arrays).

    Notes
    -----
    Implements Algorithm ``ch05-alg-vaps`` (chapter 5): step *k* of the box is the code marked
    ``# step k``.

    The transitions are drawn here with :func:`course_lib.sampling.inverse_cdf`, not by
    :meth:`FiniteMDP.simulator`: at an episode's end this learner draws start states for
    *all* ``n_runs`` runs (one uniform each, kept only for the runs that restart), whereas the
    simulator's auto-reset draws one uniform per restarting run only -- a different stream,
    hence different numbers, as soon as ``n_runs > 1``.
    """
    terminal_states, mu0 = _terminal_states(mdp, mu0)
    alpha = check_real("alpha", alpha, low=0.0, low_open=True)
    beta = check_real("beta", beta, low=0.0, high=1.0)
    tau = check_real("tau", tau, low=0.0, low_open=True)
    baseline = _check_baseline("baseline", baseline)
    n_steps, horizon, n_runs = check_int("n_steps", n_steps), check_int("horizon", horizon), check_int("n_runs", n_runs)
    shape = (n_runs, mdp.n_states, mdp.n_actions)
    if Q0 is None:
        Q = np.zeros(shape)                                                     # step 1
    else:
        Q0 = check_array("Q0", Q0)
        if Q0.shape not in (shape, shape[1:]):
            raise ValueError(f"Q0 must have shape {shape[1:]} or {shape}; got shape {Q0.shape}")
        Q = np.broadcast_to(Q0, shape).copy()
    cause = "reduce the step size alpha"
    if beta > 0 and baseline != 0:
        cause += " or the magnitude of the baseline (its error beta * baseline enters every step)"
    g = as_generator(rng)
    cum_P, cum_mu0 = np.cumsum(mdp.P, axis=2), np.repeat(np.cumsum(mu0)[None], n_runs, 0)
    runs = np.arange(n_runs)
    s = inverse_cdf(cum_mu0, g.random(n_runs))
    a = categorical_from_uniforms(_boltzmann(Q[runs, s], tau), g.random(n_runs))
    # in the loop, every table and uniform is valid by construction: the draws skip their checks
    E = np.zeros_like(Q)
    E[runs, s] += _score(_boltzmann(Q[runs, s], tau), a, tau)
    k, ret = np.zeros(n_runs, dtype=int), np.zeros(n_runs)
    returns = []
    for t in range(n_steps):                                                    # step 2
        # step 2.1
        r = mdp.R[s, a]
        s2 = inverse_cdf(cum_P[s, a], g.random(n_runs), check=False)
        terminal = terminal_states[s2]
        discount = mdp.gamma ** k
        ret += discount * r
        # step 2.2
        eps, d_eps, _ = _grad_terms(Q, tau, mdp.gamma, s, a, r, s2, terminal, beta, baseline, discount, False)
        # step 2.3
        Q = Q - alpha * (d_eps + eps[:, None, None] * E)                        # (3.22)-(3.23)
        if not np.abs(Q).max() <= DIVERGENCE_LIMIT:                             # NaN fails the comparison too
            check_finite_state(Q, step=t, learner="vaps", cause=cause)
        # step 2.4
        ended = terminal | (k + 1 >= horizon)
        if ended.any():
            returns.append(ret[ended].copy())
            ret[ended] = 0.0
        s = np.where(ended, inverse_cdf(cum_mu0, g.random(n_runs), check=False), s2) if ended.any() else s2
        k = np.where(ended, 0, k + 1)
        E[ended] = 0.0
        # step 2.5
        pi_s = _boltzmann(Q[runs, s], tau, False)
        a = categorical_from_uniforms(pi_s, g.random(n_runs), check=False)
        E[runs, s] += _score(pi_s, a, tau)                                      # (3.18)-(3.19)
    return Q, returns                                                           # step 3


def vaps_episode_updates(mdp: FiniteMDP, mu0, Q, *, beta: float, tau: float = 1.0, baseline: float = 0.0,
                         horizon: int = 200, n_episodes: int = 1000, rng=None) -> np.ndarray:
    """VAPS's summed update :math:`-\\sum_t[\\partial\\epsilon + \\epsilon e_t]` over whole episodes at *fixed* ``Q`` (S, A).

    Returns one summed update per episode, shape (n_episodes, S, A); its mean is the
    expected per-episode step divided by :math:`\\alpha`.  The episodes are ``n_episodes``
    copies of :meth:`FiniteMDP.simulator`, each summed until it enters a terminal state
    (or for ``horizon`` steps).  ``beta`` in [0, 1], ``baseline`` of magnitude <= 1e12, as for
    :func:`vaps`.
    """
    terminal_states, mu0 = _terminal_states(mdp, mu0)
    Q = _check_q(Q, mdp)
    beta = check_real("beta", beta, low=0.0, high=1.0)
    tau = check_real("tau", tau, low=0.0, low_open=True)
    baseline = _check_baseline("baseline", baseline)
    n_episodes, horizon = check_int("n_episodes", n_episodes), check_int("horizon", horizon)
    g = as_generator(rng)
    sim = mdp.simulator(n_episodes, mu0, rng=g)                   # no auto-reset: an ended episode is masked
    Qb = np.broadcast_to(Q, (n_episodes, mdp.n_states, mdp.n_actions))
    pi = _boltzmann(Q, tau)
    cum_pi = np.cumsum(pi, axis=1)
    runs = np.arange(n_episodes)
    s, _ = sim.reset()
    a = inverse_cdf(cum_pi[s], g.random(n_episodes))
    E = np.zeros_like(Qb)
    E[runs, s] += _score(pi[s], a, tau)
    alive = np.ones(n_episodes, dtype=bool)
    total = np.zeros_like(Qb)
    for k in range(horizon):
        s2, r, *_ = sim.step_unchecked(a)                          # a is valid by construction
        terminal = terminal_states[s2]
        eps, d_eps, _ = _grad_terms(Qb, tau, mdp.gamma, s, a, r, s2, terminal, beta, baseline, mdp.gamma ** k,
                                    False)
        total -= alive[:, None, None] * (d_eps + eps[:, None, None] * E)
        alive &= ~terminal
        if not alive.any():
            break
        s = s2
        a = inverse_cdf(cum_pi[s], g.random(n_episodes), check=False)
        E[runs, s] += _score(pi[s], a, tau) * alive[:, None]
    return total


def sarsa_bellman_residual(mdp: FiniteMDP, Q, tau: float) -> np.ndarray:
    """:math:`Q(s,a) - [r(s,a) + \\gamma\\sum_{s'}P(s'|s,a)\\sum_{a'}\\pi(a'|s')Q(s',a')]` for the Boltzmann policy of Q; (S, A)."""
    _check_mdp(mdp)
    Q = _check_q(Q, mdp)
    tau = check_real("tau", tau, low=0.0, low_open=True)
    v = (_boltzmann(Q, tau) * Q).sum(-1)
    return Q - (mdp.R + mdp.gamma * mdp.P @ v)


def vaps_objective(mdp: FiniteMDP, mu0, Q, *, beta: float, tau: float = 1.0, baseline: float = 0.0) -> float:
    r"""The expected total error of an episode, :math:`L_\beta(Q) = E\sum_t\epsilon(s_t)` with (3.20)-(3.21), exactly.

    .. math:: L_\beta = (1-\beta)\sum_{s,a}N(s,a)\sum_{s'}P(s'|s,a)\,\tfrac12\bar\delta(s,a,s')^2
                       + \beta\,\big(b\,E[T] - J\big),

    :math:`N(s,a)` the expected number of visits of :math:`(s,a)` from ``mu0`` (fundamental
    matrix of the Boltzmann policy), :math:`E[T] = \sum N`, :math:`J = \mu_0^TV^\pi_\gamma`.
    VAPS's mean update per episode (:func:`vaps_episode_updates`) is :math:`-\nabla_QL_\beta`
    (Baird and Moore's derivation); for :math:`0 < \beta < 1` it descends a mixture of a
    Bellman error and the negative return.  ``beta`` in [0, 1] (both ends included),
    ``baseline`` of magnitude <= 1e12.
    """
    terminal_states, mu0 = _terminal_states(mdp, mu0)
    Q = _check_q(Q, mdp)
    beta = check_real("beta", beta, low=0.0, high=1.0)
    tau = check_real("tau", tau, low=0.0, low_open=True)
    baseline = _check_baseline("baseline", baseline)
    pi = _boltzmann(Q, tau)
    live = ~terminal_states
    P_pi = np.einsum("sa,sat->st", pi, mdp.P)[np.ix_(live, live)]
    visits = np.zeros(mdp.n_states)
    visits[live] = np.linalg.solve((np.eye(live.sum()) - P_pi).T, mu0[live])
    N = visits[:, None] * pi                                                  # (S, A)
    v_next = np.where(terminal_states, 0.0, (pi * Q).sum(1))                  # expected Q(s', .) under pi
    delta = mdp.R[:, :, None] + mdp.gamma * v_next[None, None, :] - Q[:, :, None]   # (s, a, s')
    bellman = 0.5 * np.einsum("sa,sat,sat->", N, mdp.P, delta ** 2)
    V = np.zeros(mdp.n_states)
    P_all = np.einsum("sa,sat->st", pi, mdp.P)
    V[live] = np.linalg.solve(np.eye(live.sum()) - mdp.gamma * P_all[np.ix_(live, live)], (pi * mdp.R).sum(1)[live])
    J = float(mu0 @ V)
    return (1 - beta) * bellman + beta * (baseline * N.sum() - J)
