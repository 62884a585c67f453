r"""Proximal policy optimisation (clipped surrogate, GAE) in numpy, with hand-written gradients.

PPO {cite}`schulman2017` with generalised advantage estimation {cite}`schulman2016gae`, on
the course's :class:`~course_lib.nn.MLP`; chapter 12 uses it for the talk's social-influence
experiment.  The package has one module per part of the algorithm:

==========================  =================================================================
module                      contents
==========================  =================================================================
:mod:`.config`              :class:`PPOConfig`: every hyper-parameter, one documented field each
:mod:`.policy`              :class:`GaussianPolicy`; the intrinsic reward :func:`intrinsic_reward`
:mod:`.rollout`             :func:`collect`: a batch of synchronous episodes, a :class:`Rollout`
:mod:`.update`              :func:`gae`, :func:`surrogate_grads`, :func:`value_grads`, :func:`ppo_update`
:mod:`.train`               :func:`train_ppo`: rollout, advantages, update, repeated; :class:`PPOResult`
==========================  =================================================================

The policy is Gaussian, :math:`\pi(a|s) = N(\mu_\phi(s), \operatorname{diag}(e^{2\ell}))` with a
state-independent log-std :math:`\ell`; the critic is a second MLP.  For one sample the
clipped surrogate is

.. math:: L = \min\big(\rho A,\ \operatorname{clip}(\rho, 1-\epsilon, 1+\epsilon) A\big),\qquad
          \rho = \exp(\log\pi(a|s) - \log\pi_{old}(a|s)),

whose derivative in :math:`\log\pi` is :math:`\rho A` where the unclipped term is the minimum
and 0 where the clip is active; the chain rule continues with
:math:`\partial\log\pi/\partial\mu = (a-\mu)/\sigma^2` and
:math:`\partial\log\pi/\partial\ell = (a-\mu)^2/\sigma^2 - 1`, then back through the network
(:meth:`MLP.backward`).

Rollouts are batches of synchronous episodes of fixed length on a
:class:`~course_lib.envs.batched.BatchEnv` (by default
:class:`~course_lib.envs.point_routes.PointRoutesBatch`); an episode that ends early (goal,
or a ``terminate`` signal) stays ended until the batch resets.  The ``method`` setting adds
the talk's three ways of being different from reference policies (see :mod:`course_lib.social`):

* ``"ppo"`` -- the task reward only;
* ``"wsr"`` -- reward :math:`\alpha r_{task} + (1-\alpha) r_{int}` (eq. 12);
* ``"tnb"`` -- separate task and intrinsic advantages (two critics), their surrogate
  gradients combined by the bisector (23) (corrected form, :func:`~course_lib.social.tnb_direction`);
* ``"ipd"`` -- the task reward only, but an episode is terminated at the first step where
  the intrinsic reward falls below ``r0`` (the reference policies "send termination
  signals"), so the learner never collects experience outside the feasible region.

The intrinsic reward is the policy's uniqueness at the visited state,
:math:`r_{int}(s) = \min_j D_{TV}(\pi(\cdot|s), \pi_j(\cdot|s))`, computed with the closed form
of :func:`~course_lib.diversity.gaussian_tv` between the mean actions under a common
``metric_std`` (so the distance compares behaviours, not exploration noise), after
clipping them to the action box.
"""
from .config import PPOConfig
from .policy import GaussianPolicy, intrinsic_reward, intrinsic_reward_of_means
from .rollout import Rollout, collect
from .train import PPOResult, train_ppo
from .update import gae, ppo_update, surrogate_grads, value_grads

__all__ = ["PPOConfig", "GaussianPolicy", "intrinsic_reward", "intrinsic_reward_of_means", "Rollout",
           "collect", "gae", "surrogate_grads", "value_grads", "ppo_update", "train_ppo", "PPOResult"]
