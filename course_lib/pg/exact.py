r"""Exact performance measures and gradients of a parameterised policy on a finite (PO)MDP.

With :math:`\pi_\theta(s,a) = \mu_a(\theta, y(s))`, :math:`d` the stationary distribution of
:math:`P_\pi` and rewards :math:`r(s,a)` (received as :math:`r_{t+1}` after acting in
:math:`s_t`):

* average reward :math:`\eta(\theta) = \sum_s d(s) \sum_a \pi(s,a) r(s,a)`;
* its gradient (the average-reward policy-gradient theorem)

  .. math:: \nabla\eta = \sum_s d(s) \sum_a \nabla\pi(s,a)\, \tilde Q(s,a),

  with the *differential* action values :math:`\tilde Q = r - \eta + P h`,
  :math:`(I - P_\pi)h = r_\pi - \eta\mathbf 1`, :math:`d^T h = 0`;
* Baxter & Bartlett's discounted approximation, the quantity GPOMDP estimates,

  .. math:: \nabla_\beta\eta = \sum_s d(s) \sum_a \nabla\pi(s,a)\, Q_\beta(s,a), \qquad
            Q_\beta = r + \beta P J_\beta, \quad J_\beta = (I - \beta P_\pi)^{-1} r_\pi,

  which tends to :math:`\nabla\eta` as :math:`\beta \to 1` (eq. 3.9): :math:`Q_\beta =
  \eta/(1-\beta) + \tilde Q + o(1)` and :math:`\sum_a \nabla\pi(s,a) = 0` kills the first term;
* the gradient of the stationary distribution, :math:`\nabla d^T = d^T\,\nabla P_\pi\,Z` with
  :math:`Z = (I - P_\pi + \mathbf 1 d^T)^{-1}`, and from it the mean of a regenerative-cycle
  estimator (REINFORCE's episodes, Marbach's cycles) at any baseline :math:`b`,

  .. math:: E\Big[(R - bT)\textstyle\sum_{t<T} e_t\Big] = E[T]\,\nabla\eta + (\eta - b)\,\nabla E[T],
            \qquad E[T] = 1/d(i^*),

  unbiased (for :math:`E[T]\nabla\eta`) only at :math:`b = \eta`;
* the discounted start-state objective :math:`J_\gamma = \mu_0^T V^\pi_\gamma` for episodic use,
  :math:`\nabla J_\gamma = \frac{1}{1-\gamma}\sum_s d^\pi_\gamma(s)\sum_a \nabla\pi(s,a)Q^\pi_\gamma(s,a)`.

All gradients have the shape of ``theta``, (K, A).
"""
from __future__ import annotations

import numpy as np

from .._checks import DIVERGENCE_LIMIT, ArgumentTypeError, check_index, check_int, check_real
from ..mdp import FiniteMDP
from ..policies import SoftmaxPolicy

__all__ = ["check_model", "average_reward", "average_reward_gradient", "differential_q", "beta_gradient",
           "gpomdp_expectation", "discounted_objective", "discounted_objective_gradient",
           "optimal_average_reward", "stationary_gradient", "cycle_estimator_mean",
           "gpomdp_variance"]


def check_model(mdp, policy) -> None:
    """Check that ``mdp`` is a :class:`FiniteMDP` and ``policy`` a :class:`SoftmaxPolicy` for its S states and A actions.

    Raises
    ------
    TypeError
        (an :class:`~course_lib._checks.ArgumentTypeError`) for objects of another type.
    ValueError
        If the policy was built for another number of states or actions.
    """
    if not isinstance(mdp, FiniteMDP):
        raise ArgumentTypeError(f"mdp must be a FiniteMDP; got {type(mdp).__name__}")
    if not isinstance(policy, SoftmaxPolicy):
        raise ArgumentTypeError(f"policy must be a SoftmaxPolicy; got {type(policy).__name__}")
    if policy.obs_of.size != mdp.n_states or policy.n_actions != mdp.n_actions:
        raise ValueError(f"policy must be for the MDP's S={mdp.n_states}, A={mdp.n_actions}; "
                         f"got a policy for S={policy.obs_of.size}, A={policy.n_actions}")


def _check_beta(beta):
    return check_real("beta", beta, low=0.0, high=1.0, high_open=True)


def average_reward(mdp: FiniteMDP, policy: SoftmaxPolicy, theta) -> float:
    """:math:`\\eta(\\theta) = d^T r_\\pi`."""
    check_model(mdp, policy)
    pi = policy.state_matrix(theta)
    return float(mdp.stationary_distribution(pi) @ mdp.reward_vector(pi))


def differential_q(mdp: FiniteMDP, policy: SoftmaxPolicy, theta):
    """Differential action values :math:`\\tilde Q` (S, A), with :math:`\\eta` and :math:`d` (S,)."""
    check_model(mdp, policy)
    pi = policy.state_matrix(theta)
    P_pi, r_pi = mdp.transition_matrix(pi), mdp.reward_vector(pi)
    d = mdp.stationary_distribution(pi)
    eta = float(d @ r_pi)
    S = mdp.n_states
    h = np.linalg.solve(np.eye(S) - P_pi + np.outer(np.ones(S), d), r_pi - eta)  # d^T h = 0
    return mdp.R - eta + mdp.P @ h, eta, d


def average_reward_gradient(mdp: FiniteMDP, policy: SoftmaxPolicy, theta) -> np.ndarray:
    """Exact :math:`\\nabla\\eta(\\theta)`, shape (K, A).

    The right-hand side of the average-reward policy-gradient theorem,
    :math:`\\sum_s d(s)\\sum_a \\nabla\\pi(s,a)\\tilde Q(s,a)` (Sutton et al. 2000), proved in
    chapter 4 (Theorem ``ch04-thm-pg-average``) and checked there against a complex-step
    derivative of :math:`d^T r_\\pi`.
    """
    q, _, d = differential_q(mdp, policy, theta)
    return np.einsum("s,sakb,sa->kb", d, policy.state_grad(theta), q)


def beta_gradient(mdp: FiniteMDP, policy: SoftmaxPolicy, theta, beta: float) -> np.ndarray:
    """Baxter & Bartlett's :math:`\\nabla_\\beta\\eta(\\theta)`, shape (K, A); tends to :math:`\\nabla\\eta` as beta -> 1 (3.9).

    The bias is exactly :math:`\\nabla\\eta - \\nabla_\\beta\\eta = (1-\\beta)\\,\\nabla d^T J_\\beta`,
    with :math:`J_\\beta = (I - \\beta P_\\pi)^{-1} r_\\pi` and :math:`\\nabla d` from
    :func:`stationary_gradient` (chapter 4, Theorem ``ch04-thm-bb-bias``).  It is also
    :math:`(1-\\beta)\\nabla J_\\beta` with the start distribution :math:`\\mu_0 = d` held fixed
    (chapter 4, Exercise ``ch04-ex-gamma-limit``).
    """
    check_model(mdp, policy)
    beta = _check_beta(beta)
    pi = policy.state_matrix(theta)
    P_pi, r_pi = mdp.transition_matrix(pi), mdp.reward_vector(pi)
    d = mdp.stationary_distribution(pi)
    J = np.linalg.solve(np.eye(mdp.n_states) - beta * P_pi, r_pi)
    q_beta = mdp.R + beta * mdp.P @ J
    return np.einsum("s,sakb,sa->kb", d, policy.state_grad(theta), q_beta)


def gpomdp_expectation(mdp: FiniteMDP, policy: SoftmaxPolicy, theta, beta: float, T: int) -> np.ndarray:
    """Exact :math:`E[\\Delta_T]` of the GPOMDP estimate after ``T`` steps, shape (K, A).

    For a path started from the stationary distribution with :math:`z_0 = 0`,
    :math:`E[r_{t+1} z_{t+1}] = \\sum_{k=0}^{t}\\beta^k c_k` with
    :math:`c_k = E[r_{t+1}\\nabla\\ln\\mu(a_{t-k})]`, so
    :math:`E[\\Delta_T] = \\sum_{k<T} \\beta^k c_k (T-k)/T`; as :math:`T\\to\\infty` this is
    :func:`beta_gradient`.  The gap between the two is the estimator's finite-path bias.
    """
    check_model(mdp, policy)
    beta = _check_beta(beta)
    T = check_int("T", T)
    pi = policy.state_matrix(theta)
    P_pi, r_pi = mdp.transition_matrix(pi), mdp.reward_vector(pi)
    d = mdp.stationary_distribution(pi)
    w = np.einsum("s,sakb->sakb", d, policy.state_grad(theta))      # d(s) grad pi(s, a)
    total = np.einsum("sakb,sa->kb", w, mdp.R)                       # k = 0 term, weight 1
    u = r_pi
    for k in range(1, T):
        weight = beta ** k * (T - k) / T
        if weight < 1e-17:
            break
        total = total + weight * np.einsum("sakb,sa->kb", w, mdp.P @ u)
        u = P_pi @ u
    return total


def stationary_gradient(mdp: FiniteMDP, policy: SoftmaxPolicy, theta) -> np.ndarray:
    r"""Exact :math:`\nabla d(s)` of the stationary distribution, shape (S, K, A).

    Differentiating :math:`d^T = d^T P_\pi` with :math:`d^T\mathbf 1 = 1` gives
    :math:`\nabla d^T (I - P_\pi + \mathbf 1 d^T) = d^T \nabla P_\pi`, with
    :math:`\nabla P_\pi(i, j) = \sum_a \nabla\pi(i, a) P^a_{ij}`.

    Returns
    -------
    ndarray, shape (S, K, A)
        Entry ``[s]`` is :math:`\nabla_\theta d(s)`; the entries sum to zero over ``s``.
    """
    check_model(mdp, policy)
    pi = policy.state_matrix(theta)
    P_pi = mdp.transition_matrix(pi)
    d = mdp.stationary_distribution(pi)
    S = mdp.n_states
    Z = np.linalg.inv(np.eye(S) - P_pi + np.outer(np.ones(S), d))
    dP = np.einsum("sakb,sat->stkb", policy.state_grad(theta), mdp.P)       # (S, S, K, A)
    return np.einsum("s,stkb,tu->ukb", d, dP, Z)


def cycle_estimator_mean(mdp: FiniteMDP, policy: SoftmaxPolicy, theta, reset_state: int, baseline=None) -> np.ndarray:
    r"""Exact mean of one regenerative cycle's term, shape (K, A): :math:`E[T]\nabla\eta + (\eta - b)\nabla E[T]`.

    A cycle runs from a visit to ``reset_state`` :math:`i^*` to the next.  Both
    REINFORCE's episodic term :math:`(R - bT)\sum_{t<T} e_t` and Marbach's cycle sum of the
    bracket of (3.12) with :math:`\tilde\lambda = b` have the mean
    :math:`\nabla(E[R] - b\,E[T])` (likelihood ratio at fixed :math:`b`).  With
    :math:`E[R] = \eta E[T]` and :math:`E[T] = 1/d(i^*)` (renewal theory) this is the formula
    above, with :math:`\nabla E[T] = -\nabla d(i^*)/d(i^*)^2` from :func:`stationary_gradient`.

    Parameters
    ----------
    reset_state : int
        The recurrent state :math:`i^*`.
    baseline : float, optional
        :math:`b` (REINFORCE's baseline, Marbach's :math:`\tilde\lambda`); default the exact
        :math:`\eta`, at which the mean is :math:`E[T]\nabla\eta = \nabla\eta / d(i^*)`.

    Returns
    -------
    ndarray, shape (K, A)
        The exact mean of one cycle's term (chapter 4, eq. ch04-lambda-bias-eq).

    Raises
    ------
    ValueError
        If ``reset_state`` is not a state index or ``baseline`` is not a finite number.
    """
    check_model(mdp, policy)
    reset_state = check_index("reset_state", reset_state, mdp.n_states)
    if baseline is not None:
        baseline = check_real("baseline", baseline)
    q, eta, d = differential_q(mdp, policy, theta)
    if baseline is None:
        baseline = eta
    grad_eta = np.einsum("s,sakb,sa->kb", d, policy.state_grad(theta), q)
    d_star = d[reset_state]
    grad_T = -stationary_gradient(mdp, policy, theta)[reset_state] / d_star ** 2
    return grad_eta / d_star + (eta - float(baseline)) * grad_T


def discounted_objective(mdp: FiniteMDP, policy: SoftmaxPolicy, theta, mu0) -> float:
    """:math:`J_\\gamma(\\theta) = \\mu_0^T V^\\pi_\\gamma` with the MDP's own ``gamma``; ``mu0`` (S,) a distribution.

    ``mu0`` is checked as :func:`discounted_objective_gradient` checks it
    (:meth:`~course_lib.mdp.FiniteMDP.check_distribution`).
    """
    check_model(mdp, policy)
    mu0 = mdp.check_distribution(mu0, "mu0")
    return float(mu0 @ mdp.policy_evaluation(policy.state_matrix(theta)))


def discounted_objective_gradient(mdp: FiniteMDP, policy: SoftmaxPolicy, theta, mu0) -> np.ndarray:
    """Exact :math:`\\nabla J_\\gamma(\\theta)` (policy-gradient theorem, start-state form), shape (K, A).

    Computes :math:`\\frac{1}{1-\\gamma}\\sum_s d^\\pi_\\gamma(s)\\sum_a\\nabla\\pi(s,a)\\,Q^\\pi_\\gamma(s,a)`
    with the *normalised* discounted distribution :math:`d^\\pi_\\gamma` of
    :meth:`~course_lib.mdp.FiniteMDP.discounted_state_distribution`; the thesis's (3.25)
    weights by the un-normalised :math:`d^\\pi_\\gamma/(1-\\gamma)` with no factor in front.
    Proved in chapter 4 (Theorem ``ch04-thm-pg-discounted``) and checked there against a
    complex-step derivative of :math:`J_\\gamma`.
    """
    check_model(mdp, policy)
    pi = policy.state_matrix(theta)
    q = mdp.q_from_v(mdp.policy_evaluation(pi))
    d = mdp.discounted_state_distribution(pi, mu0)
    return np.einsum("s,sakb,sa->kb", d, policy.state_grad(theta), q) / (1.0 - mdp.gamma)


def optimal_average_reward(mdp: FiniteMDP, policy: SoftmaxPolicy, *, n_starts: int = 8, rng=0):
    """Best :math:`\\eta` over the policy class, by L-BFGS on the exact gradient from several starts.

    For a fully observable MDP with a tabular policy this is the MDP's optimal average
    reward (approached as :math:`\\|\\theta\\| \\to \\infty`); for a POMDP it is the best
    *memoryless* stochastic policy, which dynamic programming does not give.

    Returns
    -------
    eta_star : float
    theta_star : ndarray, shape (K, A)
    """
    from scipy.optimize import minimize

    from ..rng import as_generator

    check_model(mdp, policy)
    n_starts = check_int("n_starts", n_starts)
    g = as_generator(rng)
    best = (-np.inf, None)
    for i in range(n_starts):
        x0 = np.zeros(policy.shape) if i == 0 else g.normal(scale=2.0, size=policy.shape)
        res = minimize(lambda x: -average_reward(mdp, policy, x.reshape(policy.shape)),
                       x0.ravel(),
                       jac=lambda x: -average_reward_gradient(mdp, policy, x.reshape(policy.shape)).ravel(),
                       method="L-BFGS-B", bounds=[(-30, 30)] * x0.size)
        eta = average_reward(mdp, policy, res.x.reshape(policy.shape))
        if eta > best[0]:
            best = (eta, res.x.reshape(policy.shape))
    return best


def gpomdp_variance(mdp: FiniteMDP, policy: SoftmaxPolicy, theta, beta: float, T: int,
                    baseline: float = 0.0) -> np.ndarray:
    r"""Exact total variance :math:`E\|\Delta_t - E\Delta_t\|^2` of GPOMDP's estimate for every :math:`t \le T`, shape (T,).

    The estimate with a constant baseline :math:`b` is
    :math:`\Delta_t = \frac1t S_t`, :math:`S_t = \sum_{u<t}(r_{u+1} - b)\,z_{u+1}`,
    :math:`z_{u+1} = \beta z_u + e_u` (thesis 3.10–3.11; :math:`b = 0` is GPOMDP itself), on a
    path started from the stationary distribution with :math:`z_0 = 0`.  A linear recursion over
    states carries the six moments :math:`E[1_s]`, :math:`E[z\,1_s]`, :math:`E[\|z\|^2 1_s]`,
    :math:`E[S\,1_s]`, :math:`E[S\cdot z\,1_s]` and :math:`E[\|S\|^2 1_s]` (with
    :math:`1_s` the indicator of :math:`s_t = s`) through one step — act, update :math:`z` and
    :math:`S`, move — because rewards are :math:`r(s,a)` and the likelihood ratio
    :math:`e(s,a) = \nabla\ln\pi(s,a)` depends on the state and action only.  Cost
    :math:`O(T\,S\,A\,K)`.

    Parameters
    ----------
    theta : array_like, shape (K, A)
    beta : float, 0 <= beta < 1
    T : int, >= 1
    baseline : float
        The constant :math:`b` subtracted from every reward.

    Returns
    -------
    ndarray, shape (T,)
        Entry ``t - 1`` is :math:`\operatorname{Var}(\Delta_t)` (the trace of the covariance).
        :math:`T\operatorname{Var}(\Delta_T)` tends to the asymptotic variance
        :math:`\sigma^2(\beta)`, and so does the increment
        :math:`T^2\operatorname{Var}(\Delta_T) - (T-1)^2\operatorname{Var}(\Delta_{T-1})`, much
        faster (chapter 4, eq. ``ch04-var-order``).
    """
    check_model(mdp, policy)
    beta = _check_beta(beta)
    T = check_int("T", T)
    baseline = check_real("baseline", baseline, low=-DIVERGENCE_LIMIT, high=DIVERGENCE_LIMIT)   # b**2 finite
    pi = policy.state_matrix(theta)
    S_, A_ = pi.shape
    e = (policy.state_grad(theta) / pi[:, :, None, None]).reshape(S_, A_, -1)   # (S, A, K*A)
    ee = (e ** 2).sum(axis=2)                                                     # ||e(s, a)||^2
    r = mdp.R - float(baseline)
    w = pi[:, :, None] * mdp.P                                                    # pi(s,a) P^a_{ss'}
    m0 = mdp.stationary_distribution(pi)
    mz = np.zeros((S_, e.shape[2]))
    mzz, mS, mSz, mSS = np.zeros(S_), np.zeros_like(mz), np.zeros(S_), np.zeros(S_)
    out = np.empty(T)
    for t in range(T):
        # moments of (z', S') jointly with (s_t = s, a_t = a), before weighting by pi(s, a)
        z_new = beta * mz[:, None, :] + m0[:, None, None] * e                     # E[z' 1]
        ze = np.einsum("sk,sak->sa", mz, e)                                       # E[z.e 1]
        zz_new = beta ** 2 * mzz[:, None] + 2 * beta * ze + m0[:, None] * ee      # E[|z'|^2 1]
        S_old_z_new = beta * mSz[:, None] + np.einsum("sk,sak->sa", mS, e)        # E[S.z' 1]
        S_new = mS[:, None, :] + r[:, :, None] * z_new                            # S' = S + r z'
        Sz_new = S_old_z_new + r * zz_new
        SS_new = mSS[:, None] + 2 * r * S_old_z_new + r ** 2 * zz_new
        m0 = np.einsum("sat,s->t", w, m0)
        mz = np.einsum("sat,sak->tk", w, z_new)
        mzz = np.einsum("sat,sa->t", w, zz_new)
        mS = np.einsum("sat,sak->tk", w, S_new)
        mSz = np.einsum("sat,sa->t", w, Sz_new)
        mSS = np.einsum("sat,sa->t", w, SS_new)
        ES = mS.sum(axis=0)
        out[t] = (mSS.sum() - ES @ ES) / (t + 1) ** 2
    return out
