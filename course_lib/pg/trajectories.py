r"""Exact enumeration of every finite-horizon trajectory of a finite (PO)MDP under a softmax policy.

A trajectory of horizon :math:`H` is :math:`\tau = (s_0, a_0, s_1, a_1, \dots, a_{H-1}, s_H)`;
its probability under the start distribution :math:`\mu_0` and the policy
:math:`\pi_\theta(s, a) = \mu_a(\theta, y(s))` is

.. math::

    p_\theta(\tau) = \mu_0(s_0) \prod_{t<H} \pi_\theta(s_t, a_t)\, P^{a_t}_{s_t s_{t+1}},

its rewards are :math:`r_{t+1} = r(s_t, a_t)` (the MDP's expected one-step rewards) and its
per-step scores are :math:`e_t = \nabla_\theta \ln \pi_\theta(s_t, a_t)` (thesis 3.10's
likelihood ratio).  An expectation over trajectories, :math:`E[f(\tau)] = \sum_\tau
p_\theta(\tau) f(\tau)`, is then a finite sum — the independent route by which chapter 3
checks the likelihood-ratio identities (the trajectory identity, reward-to-go, baselines,
the discounted trace) to machine precision, without sampling and without the formulas
being checked.

Only branches of positive probability are kept (a zero entry of :math:`\mu_0`,
:math:`\pi` or :math:`P` prunes its subtree), so the count is the number of *possible*
trajectories, at most :math:`S (S A)^H`.  The enumeration refuses to build more than
``max_trajectories`` of them.

==============  ==================  ====================================================
array           shape               meaning
==============  ==================  ====================================================
``states``      (N, H + 1)          :math:`s_0, \dots, s_H` of each trajectory
``actions``     (N, H)              :math:`a_0, \dots, a_{H-1}`
``prob``        (N,)                :math:`p_\theta(\tau)`; sums to 1
``rewards``     (N, H)              :math:`r_1, \dots, r_H`, :math:`r_{t+1} = r(s_t, a_t)`
``scores``      (N, H, K, A)        :math:`e_t = \nabla_\theta\ln\pi_\theta(s_t, a_t)`
==============  ==================  ====================================================
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._checks import check_array, check_distribution, check_int

from ..mdp import FiniteMDP
from ..policies import SoftmaxPolicy

__all__ = ["Trajectories", "enumerate_trajectories", "MAX_TRAJECTORIES"]

MAX_TRAJECTORIES = 200_000
"""Default limit on the number of trajectories :func:`enumerate_trajectories` builds."""


@dataclass(frozen=True)
class Trajectories:
    """All trajectories of positive probability, one row each (shapes in the module docstring).

    Attributes
    ----------
    states : ndarray of int, shape (N, H + 1)
    actions : ndarray of int, shape (N, H)
    prob : ndarray, shape (N,)
    rewards : ndarray, shape (N, H)
    scores : ndarray, shape (N, H, K, A)
    """

    states: np.ndarray
    actions: np.ndarray
    prob: np.ndarray
    rewards: np.ndarray
    scores: np.ndarray

    @property
    def horizon(self) -> int:
        """:math:`H`, the number of actions in each trajectory."""
        return self.actions.shape[1]

    def __len__(self) -> int:
        return self.prob.size

    def expect(self, f) -> np.ndarray:
        r""":math:`E[f(\tau)] = \sum_\tau p(\tau) f(\tau)` for per-trajectory values ``f`` of shape (N, ...).

        ``f`` must be real and finite; the result has shape ``f.shape[1:]``.
        """
        f = check_array("f", f)
        if f.shape[:1] != self.prob.shape:
            raise ValueError(f"f must have one entry per trajectory, shape ({self.prob.size}, ...); "
                             f"got {f.shape}")
        return np.tensordot(self.prob, f, axes=(0, 0))


def enumerate_trajectories(mdp: FiniteMDP, policy: SoftmaxPolicy, theta, mu0, horizon: int, *,
                           max_trajectories: int = MAX_TRAJECTORIES) -> Trajectories:
    r"""Every trajectory of ``horizon`` steps with its probability, rewards and scores.

    Parameters
    ----------
    mdp : FiniteMDP
    policy : SoftmaxPolicy
        For ``mdp``'s states and actions (possibly aliased observations).
    theta : array_like, shape (K, A)
        Real policy parameters.
    mu0 : array_like, shape (S,)
        Start distribution :math:`\mu_0`: non-negative, summing to 1.
    horizon : int >= 1
        :math:`H`, the number of actions per trajectory.
    max_trajectories : int, optional
        Refuse (``ValueError``) if more than this many trajectories of positive probability
        exist (default :data:`MAX_TRAJECTORIES` = 200 000); the count can grow like
        :math:`S (S A)^H`.

    Returns
    -------
    Trajectories
        ``prob`` sums to 1; ``scores[n, t]`` is :math:`\nabla_\theta\ln\pi_\theta(s_t, a_t)`.

    Raises
    ------
    TypeError
        If ``mdp`` is not a :class:`FiniteMDP` or ``policy`` not a :class:`SoftmaxPolicy`.
    ValueError
        If the policy does not fit the MDP, ``theta`` has the wrong shape or is not finite,
        ``mu0`` is not a distribution over the states, ``horizon`` is not a positive
        integer, or the number of trajectories would exceed ``max_trajectories``.

    Examples
    --------
    >>> from course_lib.testbeds import lab_problems
    >>> mdp, pol, _ = lab_problems()
    >>> tr = enumerate_trajectories(mdp, pol, pol.zeros(), [1, 0, 0, 0], 2)
    >>> len(tr), round(float(tr.prob.sum()), 12)
    (9, 1.0)
    """
    if not isinstance(mdp, FiniteMDP):
        raise TypeError(f"mdp must be a FiniteMDP; got {type(mdp).__name__}")
    if not isinstance(policy, SoftmaxPolicy):
        raise TypeError(f"policy must be a SoftmaxPolicy; got {type(policy).__name__}")
    S, A = mdp.n_states, mdp.n_actions
    if policy.obs_of.size != S or policy.n_actions != A:
        raise ValueError(f"policy is for S={policy.obs_of.size}, A={policy.n_actions}; the MDP has S={S}, A={A}")
    theta = check_array("theta", theta, policy.shape)
    mu0 = check_distribution("mu0", mu0, (S,), atol=1e-12)
    horizon, max_trajectories = check_int("horizon", horizon), check_int("max_trajectories", max_trajectories)

    pi = policy.state_matrix(theta)                                   # (S, A)
    # e(s, a) for every state and action, (S, A, K, A)
    score = policy.grad_log_prob(np.broadcast_to(theta, (S * A, *policy.shape)),
                                 np.repeat(policy.obs_of, A), np.tile(np.arange(A), S)
                                 ).reshape(S, A, *policy.shape)
    states = np.flatnonzero(mu0 > 0)[:, None]                          # (N, 1)
    prob = mu0[states[:, 0]]
    actions = np.zeros((states.shape[0], 0), dtype=int)
    for t in range(int(horizon)):
        s = states[:, -1]
        # every (trajectory, action, next state) of positive probability
        w = prob[:, None, None] * pi[s][:, :, None] * mdp.P[s]         # (N, A, S)
        n, a, s_next = np.nonzero(w > 0)
        if n.size > max_trajectories:
            raise ValueError(f"{n.size} trajectories of positive probability at step {t + 1} of "
                             f"horizon {horizon} exceed max_trajectories = {max_trajectories}; "
                             f"shorten the horizon or raise the limit")
        states = np.concatenate([states[n], s_next[:, None]], axis=1)
        actions = np.concatenate([actions[n], a[:, None]], axis=1)
        prob = w[n, a, s_next]
    s_t = states[:, :-1]
    return Trajectories(states=states, actions=actions, prob=prob,
                        rewards=mdp.R[s_t, actions], scores=score[s_t, actions])
