r"""Distances between policies and a policy's uniqueness (talk section 4, eqs. 14-15, Theorems 4.1, 4.3).

Source: the talk's "Learning with social influences" {cite}`sun2019social`.

* :func:`tv_distance` — total variation between action distributions,
  :math:`D_{TV}(p, q) = \tfrac12\sum_a |p(a) - q(a)|`;
* :func:`gaussian_tv` — the same between Gaussians with a shared diagonal covariance, in
  closed form; :func:`gaussian_tv_mc` — the general diagonal case by Monte Carlo;
* :func:`policy_distance` — eq. (14), :math:`\bar D^\rho_{TV}(\theta_i, \theta_j) = \mathbb E_{s\sim\rho}
  D_{TV}(\theta_i(s), \theta_j(s))`, for a state distribution or a sample of states;
* :func:`uniqueness` — eq. (15), the distance to the nearest reference policy;
* :func:`visitation_distribution` and :func:`trajectory_distance` — Theorem 4.3: the
  distance under the policy's own state distribution :math:`\rho_\theta`, estimated from a
  single trajectory.

=================  ================  ==========================================
name               shape             meaning
=================  ================  ==========================================
``p``, ``q``       (..., A)          action distributions (rows sum to 1)
``pi``             (S, A)            a tabular policy, one distribution per state
``rho``            (S,)              a state distribution
``mu``             (..., d)          Gaussian means
``std``            (..., d)          Gaussian standard deviations
``states``         (..., T)          visited states of one or more trajectories
=================  ================  ==========================================

Used by chapter 12 (and by :mod:`course_lib.social` and :mod:`course_lib.ppo`); tests in
``tests/test_diversity.py``.
"""
from __future__ import annotations

import numpy as np
from scipy.special import ndtr

from ._checks import ArgumentTypeError, check_array, check_distribution, check_index, check_int
from .mdp import FiniteMDP
from .rng import as_generator

__all__ = ["tv_distance", "gaussian_tv", "gaussian_tv_mc", "policy_distance", "uniqueness",
           "visitation_distribution", "trajectory_distance"]

#: Tolerance on a distribution's sum (the rows of a policy computed in floating point).
_ATOL = 1e-6


def _distributions(p, name):
    """``p`` as distributions along its last axis (leading axes free)."""
    p = check_distribution(name, p, atol=_ATOL)
    if p.shape[-1] < 1:
        raise ValueError(f"{name} must have a last axis of actions; got shape {p.shape}")
    return p


def tv_distance(p, q) -> np.ndarray:
    r"""Total variation :math:`\tfrac12\sum_a|p_a - q_a|` over the last axis; shapes (..., A) -> (...).

    >>> float(tv_distance([1.0, 0.0], [0.5, 0.5]))
    0.5
    """
    p, q = _distributions(p, "p"), _distributions(q, "q")
    if p.shape[-1] != q.shape[-1]:
        raise ValueError(f"p and q must have the same number of actions; got {p.shape[-1]} and {q.shape[-1]}")
    try:
        np.broadcast_shapes(p.shape, q.shape)
    except ValueError:
        raise ValueError(f"p and q must broadcast over their leading axes; got shapes {p.shape} and "
                         f"{q.shape}") from None
    return 0.5 * np.abs(p - q).sum(axis=-1)


def _gaussian_args(mu_p, mu_q, **stds):
    """Means (..., d) of one length d and positive standard deviations, all broadcasting.

    The leading axes broadcast (a batch of pairs); the last axis, the action dimension,
    must be the same length ``d >= 1`` for both means (no broadcasting of a length-1 mean
    over the dimensions); each std is a scalar or broadcasts to (..., d).
    """
    mu_p, mu_q = check_array("mu_p", mu_p), check_array("mu_q", mu_q)
    stds = {k: check_array(k, v) for k, v in stds.items()}
    if mu_p.ndim < 1 or mu_q.ndim < 1 or mu_p.shape[-1] != mu_q.shape[-1] or mu_p.shape[-1] == 0:
        raise ValueError(f"mu_p and mu_q must have a last axis of the same length d >= 1 (action "
                         f"dimensions); got shapes {mu_p.shape} and {mu_q.shape}")
    for k, std in stds.items():
        try:
            np.broadcast_shapes(mu_p.shape, mu_q.shape, std.shape)
        except ValueError:
            raise ValueError(f"{k} must broadcast with the means; got shapes {mu_p.shape}, {mu_q.shape} and "
                             f"{k} {std.shape}") from None
        if np.any(std <= 0):
            raise ValueError(f"{k} must be positive (standard deviations); got minimum {std.min()!r}")
    return (mu_p, mu_q, *stds.values())


def gaussian_tv(mu_p, mu_q, std) -> np.ndarray:
    r"""Exact TV between :math:`N(\mu_p, \Sigma)` and :math:`N(\mu_q, \Sigma)`,
    :math:`\Sigma = \operatorname{diag}(\text{std}^2)`.

    Along the whitened line joining the means the two densities are 1-D Gaussians at
    distance :math:`\Delta = \|(\mu_p-\mu_q)/\text{std}\|` with unit variance (the orthogonal
    directions cancel), so :math:`D_{TV} = \Phi(\Delta/2) - \Phi(-\Delta/2) = 2\Phi(\Delta/2) - 1`.
    Shapes (..., d) -> (...).

    >>> round(float(gaussian_tv([0.0], [0.0], [1.0])), 12)
    0.0
    """
    mu_p, mu_q, std = _gaussian_args(mu_p, mu_q, std=std)
    delta = np.sqrt((((mu_p - mu_q) / std) ** 2).sum(axis=-1))
    return 2.0 * ndtr(delta / 2.0) - 1.0


def gaussian_tv_mc(mu_p, std_p, mu_q, std_q, n_samples: int = 10_000, rng=None):
    r"""TV between diagonal Gaussians with *different* covariances, by Monte Carlo.

    :math:`D_{TV}(p, q) = \mathbb E_{x\sim p}[(1 - q(x)/p(x))_+]`, an expectation of a
    quantity in [0, 1], so the sample mean is unbiased with standard error at most
    :math:`1/(2\sqrt n)`.  Returns ``(estimate, standard_error)``, each of shape (...).
    """
    mu_p, mu_q, std_p, std_q = _gaussian_args(mu_p, mu_q, std_p=std_p, std_q=std_q)
    n_samples = check_int("n_samples", n_samples, low=2)
    g = as_generator(rng)
    shape = np.broadcast_shapes(mu_p.shape, mu_q.shape, std_p.shape, std_q.shape)
    x = mu_p + std_p * g.standard_normal((n_samples, *shape))
    log_p = (-0.5 * ((x - mu_p) / std_p) ** 2 - np.log(std_p)).sum(axis=-1)
    log_q = (-0.5 * ((x - mu_q) / std_q) ** 2 - np.log(std_q)).sum(axis=-1)
    h = np.maximum(0.0, -np.expm1(log_q - log_p))
    return h.mean(axis=0), h.std(axis=0, ddof=1) / np.sqrt(n_samples)


def _weights(rho, n_states):
    if rho is None:
        return np.full(n_states, 1.0 / n_states)
    rho = check_array("rho", rho)
    if rho.shape != (n_states,):
        raise ValueError(f"rho must have shape ({n_states},), one weight per state; got {rho.shape}")
    return check_distribution("rho", rho, atol=_ATOL)


def _policy(name, pi):
    pi = _distributions(pi, name)
    if pi.ndim != 2:
        raise ValueError(f"{name} must have shape (S, A), one distribution per state; got shape {pi.shape}")
    return pi


def policy_distance(pi_i, pi_j, rho=None) -> float:
    r"""Eq. (14): :math:`\sum_s \rho(s) D_{TV}(\pi_i(s), \pi_j(s))`; ``rho=None`` averages the rows
    (a state sample).

    ``pi_i`` and ``pi_j`` have the same shape (S, A); ``rho`` (S,) is a distribution.
    """
    pi_i, pi_j = _policy("pi_i", pi_i), _policy("pi_j", pi_j)
    if pi_i.shape != pi_j.shape:
        raise ValueError(f"pi_i and pi_j must have the same shape (S, A); got {pi_i.shape} and {pi_j.shape}")
    d = tv_distance(pi_i, pi_j)
    return float(_weights(rho, len(d)) @ d)


def uniqueness(pi, references, rho=None) -> float:
    r"""Eq. (15): :math:`U(\theta\mid\Theta_{ref}) = \min_j \bar D^\rho_{TV}(\theta, \theta_j)`.

    ``references`` is decided by shape: one reference policy of ``pi``'s shape (S, A), a
    stack of shape (n_refs, S, A), or a list of (S, A) policies.  Anything else is an error
    (in particular one reference is never read as a list of its rows).
    """
    pi = _policy("pi", pi)
    if isinstance(references, (list, tuple)) and len(references) == 0:
        raise ValueError("uniqueness needs at least one reference policy; the reference set is empty")
    refs = check_array("references", references)
    if refs.shape == pi.shape:
        refs = refs[None]
    elif refs.ndim != 3 or refs.shape[1:] != pi.shape:
        raise ValueError(f"references must be one policy of pi's shape {pi.shape}, a stack of shape "
                         f"(n_refs, {pi.shape[0]}, {pi.shape[1]}) or a list of such policies; "
                         f"got shape {refs.shape}")
    if len(refs) == 0:
        raise ValueError("uniqueness needs at least one reference policy; the reference set is empty")
    return min(policy_distance(pi, ref, rho) for ref in refs)


def visitation_distribution(mdp: FiniteMDP, pi, mu0, horizon: int) -> np.ndarray:
    r""":math:`\rho_\theta(s) = \frac1T\sum_{t=0}^{T-1}\Pr(s_t = s)`, the state distribution of Theorem 4.3.

    Returns shape (S,).
    """
    if not isinstance(mdp, FiniteMDP):
        raise ArgumentTypeError(f"mdp must be a FiniteMDP; got {type(mdp).__name__}")
    horizon = check_int("horizon", horizon)
    P_pi = np.einsum("sa,sat->st", mdp.check_policy(pi), mdp.P)
    d = check_array("mu0", mu0)
    if d.shape != (mdp.n_states,):
        raise ValueError(f"mu0 must have shape ({mdp.n_states},); got {d.shape}")
    d = check_distribution("mu0", d, atol=_ATOL)
    total = np.zeros(mdp.n_states)
    for _ in range(int(horizon)):
        total += d
        d = d @ P_pi
    return total / horizon


def trajectory_distance(states, pi, pi_ref) -> np.ndarray:
    r"""Theorem 4.3's estimate :math:`\frac1T\sum_{t<T} D_{TV}(\pi(s_t), \pi_{ref}(s_t))` from visited states.

    ``states`` (..., T) are the first T states of trajectories generated by ``pi``; the
    result (...) has expectation :math:`\bar D^{\rho_\theta}_{TV}` with :math:`\rho_\theta` from
    :func:`visitation_distribution`, since
    :math:`\mathbb E\,\frac1T\sum_t f(s_t) = \sum_s \rho_\theta(s) f(s)`.
    """
    pi, pi_ref = _policy("pi", pi), _policy("pi_ref", pi_ref)
    if pi.shape != pi_ref.shape:
        raise ValueError(f"pi and pi_ref must have the same shape (S, A); got {pi.shape} and {pi_ref.shape}")
    per_state = tv_distance(pi, pi_ref)
    if np.ndim(states) < 1 or np.shape(states)[-1] < 1:
        raise ValueError(f"states must be an integer array with a last axis of time steps (T >= 1); "
                         f"got shape {np.shape(states)}")
    states = check_index("states", states, len(per_state))
    return per_state[states].mean(axis=-1)
