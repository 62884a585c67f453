r"""PPO's policy: a Gaussian whose mean is an :class:`~course_lib.nn.MLP`, and the intrinsic reward.

:math:`\pi(a|s) = N(\mu_\phi(s), \operatorname{diag}(e^{2\ell}))` with a state-independent
log-std :math:`\ell`, so that

.. math:: \log\pi(a|s) = \sum_i \Big(-\tfrac12 z_i^2 - \ell_i - \tfrac12\log 2\pi\Big),\qquad
          z = (a - \mu_\phi(s))\, e^{-\ell}.

The intrinsic reward of chapter 12 is the policy's uniqueness at a state,
:math:`r_{int}(s) = \min_j D_{TV}(\pi(\cdot|s), \pi_j(\cdot|s))` over reference policies
:math:`\pi_j`, between the mean actions under a common ``metric_std``
(eq. ch12-gaussian-tv, :func:`course_lib.diversity.gaussian_tv`).
"""
from __future__ import annotations

import numpy as np
from scipy.special import ndtr

from .._checks import ArgumentTypeError, check_array, check_int, check_real
from ..nn import MLP
from ..rng import as_generator

__all__ = ["GaussianPolicy", "intrinsic_reward", "intrinsic_reward_of_means", "check_references",
           "LOG_STD_RANGE"]

#: Allowed (initial and floor) log standard deviations: ``exp`` of them stays far from 0 and
#: from overflow (std from 2e-9 to 5e8).
LOG_STD_RANGE = (-20.0, 20.0)


class GaussianPolicy:
    """Gaussian policy: mean from an :class:`MLP` (tanh hidden layer), state-independent log-std.

    Parameters
    ----------
    n_obs, n_act, n_hidden : int
        Observation and action dimensions; hidden units.
    log_std : float in [-20, 20] (:data:`LOG_STD_RANGE`)
        Initial log standard deviation (every action dimension).
    rng : None, int or numpy.random.Generator
        Draws the network's initial weights.

    Attributes
    ----------
    net : MLP
        The mean :math:`\\mu_\\phi`, ``(N, n_obs) -> (N, n_act)``.
    log_std : ndarray, shape (n_act,)

    :meth:`mean` and :meth:`log_prob_given_mean` check their arguments unless called with
    ``check=False`` (the PPO loops, which validated their arrays once at entry).
    """

    def __init__(self, n_obs: int = 2, n_act: int = 2, n_hidden: int = 32, *, log_std: float = 0.0,
                 rng=None):
        n_obs, n_act = check_int("n_obs", n_obs), check_int("n_act", n_act)
        n_hidden = check_int("n_hidden", n_hidden)
        log_std = check_real("log_std", log_std, low=LOG_STD_RANGE[0], high=LOG_STD_RANGE[1])
        self.net = MLP(n_obs, n_hidden, n_act, out_scale=0.01, rng=rng)
        self.log_std = np.full(n_act, log_std)

    @property
    def n_obs(self) -> int:
        return self.net.n_in

    @property
    def n_act(self) -> int:
        return self.net.n_out

    def mean(self, obs, *, check: bool = True) -> np.ndarray:
        """Mean actions :math:`\\mu_\\phi(s)`, shape (N, n_act), for ``obs`` (N, n_obs)."""
        if check:
            obs = self.net.check_inputs(obs, "obs")
        return self.net.forward(obs, check=False)[0]

    def log_prob_given_mean(self, mu, act, *, check: bool = True) -> np.ndarray:
        """:math:`\\log\\pi(a|s)` (N,) from the mean actions ``mu`` (N, n_act) already computed."""
        if check:
            mu = check_array("mu", mu, shape=(None, self.n_act))
            act = check_array("act", act, shape=mu.shape)
        z = (act - mu) / np.exp(self.log_std)
        return (-0.5 * z ** 2 - self.log_std - 0.5 * np.log(2 * np.pi)).sum(axis=-1)

    def log_prob(self, obs, act) -> np.ndarray:
        """:math:`\\log\\pi(a|s)`, shape (N,), for ``obs`` (N, n_obs) and ``act`` (N, n_act)."""
        mu = self.mean(obs)
        return self.log_prob_given_mean(mu, check_array("act", act, shape=mu.shape), check=False)

    def sample(self, obs, rng=None) -> np.ndarray:
        """Actions :math:`\\mu_\\phi(s) + e^{\\ell}\\xi`, :math:`\\xi \\sim N(0, I)`, shape (N, n_act)."""
        g = as_generator(rng)
        mu = self.mean(obs)
        return mu + np.exp(self.log_std) * g.standard_normal(mu.shape)


def check_references(references, n_obs: int | None = None, n_act: int | None = None) -> list:
    """The reference policies as a non-empty list of :class:`GaussianPolicy` of matching dimensions.

    ``n_obs`` and ``n_act`` (integers >= 1) are the dimensions they must have; ``None`` asks
    only that all references share the first one's.
    """
    n_obs = None if n_obs is None else check_int("n_obs", n_obs)
    n_act = None if n_act is None else check_int("n_act", n_act)
    if isinstance(references, GaussianPolicy):
        raise ArgumentTypeError("references must be a list of GaussianPolicy; got a single GaussianPolicy "
                                "(wrap it in a list)")
    try:
        refs = list(references)
    except TypeError:
        raise ArgumentTypeError(f"references must be a list of GaussianPolicy; got {references!r}") from None
    if not refs:
        raise ValueError("references must hold at least one reference policy; got an empty list")
    for j, ref in enumerate(refs):
        if not isinstance(ref, GaussianPolicy):
            raise ArgumentTypeError(f"references[{j}] must be a GaussianPolicy; got {type(ref).__name__}")
        n_obs = ref.n_obs if n_obs is None else n_obs
        n_act = ref.n_act if n_act is None else n_act
        if (ref.n_obs, ref.n_act) != (n_obs, n_act):
            raise ValueError(f"references[{j}] must map {n_obs} observations to {n_act} actions; got "
                             f"{ref.n_obs} -> {ref.n_act}")
    return refs


def intrinsic_reward_of_means(mu, references, obs, metric_std: float = 0.3, *,
                              check: bool = True) -> np.ndarray:
    r""":math:`r_{int}(s) = \min_j D_{TV}` from the mean actions ``mu`` (N, n_act) at ``obs`` (N, n_obs).

    Returns shape (N,).

    The means are clipped to the action box [-1, 1] first: the environment clips actions,
    so two means outside the box in the same corner are the same behaviour (without the
    clip a learner earns "uniqueness" by pushing its mean far outside the box).  The
    distance is the closed form of :func:`~course_lib.diversity.gaussian_tv`,
    :math:`2\Phi(\Delta/2) - 1` with :math:`\Delta = \|(\mu - \mu_j)/\text{metric\_std}\|`,
    written out here because it runs at every step of every rollout.  ``check=False`` skips
    the argument checks (for :func:`~course_lib.ppo.rollout.collect`, which made them once).
    """
    if check:
        references = check_references(references)
        mu = check_array("mu", mu, shape=(None, references[0].n_act))
        obs = check_array("obs", obs, shape=(len(mu), references[0].n_obs))
        metric_std = check_real("metric_std", metric_std, low=0, low_open=True)
    mu = np.clip(mu, -1, 1)
    tv = []
    for ref in references:
        delta = np.sqrt((((mu - np.clip(ref.mean(obs, check=False), -1, 1)) / metric_std) ** 2).sum(axis=-1))
        tv.append(2.0 * ndtr(delta / 2.0) - 1.0)
    return np.min(tv, axis=0)


def intrinsic_reward(policy: GaussianPolicy, references, obs, metric_std: float = 0.3) -> np.ndarray:
    r""":math:`r_{int}(s) = \min_j D_{TV}` between mean actions under a common ``metric_std``; shape (N,).

    ``obs`` (N, n_obs); see :func:`intrinsic_reward_of_means`.
    """
    if not isinstance(policy, GaussianPolicy):
        raise ArgumentTypeError(f"policy must be a GaussianPolicy; got {type(policy).__name__}")
    obs = policy.net.check_inputs(obs, "obs")
    references = check_references(references, policy.n_obs, policy.n_act)
    metric_std = check_real("metric_std", metric_std, low=0, low_open=True)
    return intrinsic_reward_of_means(policy.mean(obs, check=False), references, obs, metric_std, check=False)
