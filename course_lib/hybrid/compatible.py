r"""Sutton et al.'s policy-gradient theorem with compatible function approximation, (3.24)-(3.25), chapter 5.

For a policy :math:`\pi_\theta` and the discounted start-state objective
:math:`J(\theta) = \mu_0^T V^\pi`, the policy-gradient theorem {cite}`sutton2000` reads

.. math:: \nabla J = \sum_s d^\pi(s) \sum_a \nabla\pi(s,a)\,Q^\pi(s,a),\qquad
          d^\pi(s) = \sum_{t\ge0}\gamma^t\Pr\{s_t = s\mid \mu_0, \pi\}.

An approximator :math:`f_w` is *compatible* when :math:`\nabla_w f_w = \nabla_\theta\pi/\pi = \psi`
(3.24); for the course's softmax policy this means :math:`f_w(s,a) = w^T\psi(s,a)` with
:math:`\psi(s,a) = \phi(y(s))\otimes(e_a - \pi(s,\cdot))`.  If :math:`w` minimises the
:math:`d^\pi\pi`-weighted squared error to :math:`Q^\pi`, the normal equations
:math:`\sum_s d^\pi\sum_a \pi\,\psi(Q^\pi - f_w) = 0` say exactly that replacing
:math:`Q^\pi` by :math:`f_w` leaves the gradient unchanged.  And since
:math:`\sum_a\nabla\pi f_w = \sum_a \pi\psi\psi^Tw`, the gradient is :math:`F w` with
:math:`F = \sum_s d^\pi\sum_a\pi\psi\psi^T` — the Fisher information.

Shapes: parameters and gradients are (K, A) as for :class:`~course_lib.policies.SoftmaxPolicy`;
``psi`` is (S, A, K*A); ``w`` is (K*A,).
"""
from __future__ import annotations

import numpy as np

from .._checks import ArgumentTypeError, check_array, check_distribution, check_finite_state, check_int, check_real
from ..pg import exact
from ..policies import SoftmaxPolicy
from ..rng import as_generator

__all__ = ["compatible_features", "fit_compatible", "gradient_from_critic", "fit_critic",
           "compatible_policy_iteration"]


def _discounted_weights(mdp, pi, mu0):
    """Un-normalised :math:`d^\\pi(s) = \\sum_t\\gamma^t\\Pr(s_t = s)` of (3.25), shape (S,)."""
    return mdp.discounted_state_distribution(pi, mu0) / (1.0 - mdp.gamma)


def _check_theta(policy, theta):
    return check_array("theta", theta, shape=policy.shape)


def _check_mu0(mdp, mu0):
    return check_distribution("mu0", mu0, shape=(mdp.n_states,))


def compatible_features(policy, theta) -> np.ndarray:
    """:math:`\\psi(s,a) = \\nabla_\\theta\\ln\\pi(s,a)` flattened, shape (S, A, K*A), at ``theta`` (K, A)."""
    if not isinstance(policy, SoftmaxPolicy):
        raise ArgumentTypeError(f"policy must be a SoftmaxPolicy; got {type(policy).__name__}")
    theta = _check_theta(policy, theta)
    pi = policy.state_matrix(theta)
    return (policy.state_grad(theta) / pi[:, :, None, None]).reshape(*pi.shape, -1)


def fit_critic(features, q, weights) -> np.ndarray:
    """Weighted least squares :math:`\\min_w \\sum_{s,a} \\text{weights}(s,a)(q(s,a) - w^T\\text{features}(s,a))^2`.

    ``features`` (S, A, M) with any number ``M >= 1`` of features (compatible or not), ``q`` and
    ``weights`` (S, A), weights >= 0; returns ``w`` (M,) (minimum norm).
    """
    features = check_array("features", features, shape=(None, None, None))
    q = check_array("q", q, shape=features.shape[:2])
    weights = check_array("weights", weights, shape=features.shape[:2])
    if (weights < 0).any():
        raise ValueError(f"weights must be non-negative; got a minimum of {weights.min():.3g}")
    X = features.reshape(-1, features.shape[-1])
    sw = np.sqrt(weights.reshape(-1))
    w, *_ = np.linalg.lstsq(X * sw[:, None], q.reshape(-1) * sw, rcond=None)
    return w


def fit_compatible(mdp, policy, theta, mu0) -> np.ndarray:
    """The compatible :math:`w` fitted to the exact :math:`Q^\\pi` under :math:`d^\\pi(s)\\pi(s,a)`, shape (K*A,)."""
    exact.check_model(mdp, policy)
    theta, mu0 = _check_theta(policy, theta), _check_mu0(mdp, mu0)
    pi = policy.state_matrix(theta)
    q = mdp.q_from_v(mdp.policy_evaluation(pi))
    return fit_critic(compatible_features(policy, theta), q, _discounted_weights(mdp, pi, mu0)[:, None] * pi)


def gradient_from_critic(mdp, policy, theta, mu0, f) -> np.ndarray:
    """:math:`\\sum_s d^\\pi(s)\\sum_a\\nabla\\pi(s,a) f(s,a)` — the step direction of (3.25) for any critic ``f`` (S, A)."""
    exact.check_model(mdp, policy)
    theta, mu0 = _check_theta(policy, theta), _check_mu0(mdp, mu0)
    f = check_array("f", f, shape=(mdp.n_states, mdp.n_actions))
    pi = policy.state_matrix(theta)
    return np.einsum("s,sakb,sa->kb", _discounted_weights(mdp, pi, mu0), policy.state_grad(theta), f)


def compatible_policy_iteration(mdp, policy, mu0, *, alpha: float, n_iters: int, n_episodes: int = 200,
                                horizon: int = 60, theta0=None, rng=None):
    r"""The learner of (3.25) with a *sampled* compatible critic.

    Each iteration runs ``n_episodes`` episodes of ``horizon`` steps from ``mu0`` (all
    batched), fits :math:`w` by least squares of the discounted returns-to-go
    :math:`G_t` on :math:`\psi(s_t, a_t)` with weights :math:`\gamma^t` (a sample of the
    :math:`d^\pi\pi` weighting), estimates :math:`F` by the same average of
    :math:`\psi\psi^T`, and steps :math:`\theta \leftarrow \theta + \alpha F w` (3.25).

    Returns the parameters after each iteration, shape (n_iters + 1, K, A).  The episodes of
    an iteration are ``n_episodes`` copies of :meth:`FiniteMDP.simulator`, all drawing from
    one generator made from ``rng`` once, at entry (so every iteration draws new numbers).

    Notes
    -----
    Implements Algorithm ``ch05-alg-compatible-ac`` (chapter 5): step *k* of the box is the
    code marked ``# step k``.  The sampled :math:`\hat F\hat w` estimates
    :math:`\sum_s d^\pi(s)\sum_a\nabla\pi(s,a)f_w(s,a)` of (3.25) with the un-normalised
    :math:`d^\pi` (the normal equations of the fit: chapter 5's corollary ``ch05-cor-natural``).
    """
    exact.check_model(mdp, policy)
    mu0 = _check_mu0(mdp, mu0)
    alpha = check_real("alpha", alpha, low=0.0, low_open=True)
    n_iters, n_episodes = check_int("n_iters", n_iters), check_int("n_episodes", n_episodes)
    horizon = check_int("horizon", horizon)
    theta = policy.batch_theta(theta0, 1)[0]                             # step 1
    path = [theta.copy()]
    g = as_generator(rng)                                                # once: a Generator, not its seed
    discount = mdp.gamma ** np.arange(horizon)
    for it in range(n_iters):                                            # step 2
        # step 2.1
        sim = mdp.simulator(n_episodes, mu0, rng=g)
        s, _ = sim.reset()
        thetas = np.broadcast_to(theta, (n_episodes, *policy.shape))
        psis, rewards = [], []
        for t in range(horizon):
            obs = policy.obs_of[s]
            a, score = policy.act(thetas, obs, g)                        # sample, then grad ln pi
            psis.append(score.reshape(n_episodes, -1))
            s, r, *_ = sim.step_unchecked(a)                             # a is valid by construction
            rewards.append(r)
        psi, r = np.stack(psis, 1), np.stack(rewards, 1)                 # (N, H, K*A), (N, H)
        # step 2.2
        G = np.flip(np.cumsum(np.flip(r * discount, 1), 1), 1) / discount  # returns-to-go, discounted from t
        # step 2.3
        wts = np.broadcast_to(discount, G.shape).reshape(-1)
        X = psi.reshape(-1, psi.shape[-1])
        sw = np.sqrt(wts)
        w, *_ = np.linalg.lstsq(X * sw[:, None], G.reshape(-1) * sw, rcond=None)
        # step 2.4
        F = (X * wts[:, None]).T @ X / n_episodes
        # step 2.5
        theta = theta + alpha * (F @ w).reshape(policy.shape)
        check_finite_state(theta[None], step=it + 1, learner="compatible_policy_iteration")
        path.append(theta.copy())
    return np.array(path)                                                # step 3
