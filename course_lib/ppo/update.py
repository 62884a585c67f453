r"""PPO's update: GAE advantages, the clipped surrogate's gradient, the critic's, the epochs over minibatches.

* :func:`gae` -- :math:`\delta_t = r_t + \gamma V(s_{t+1}) - V(s_t)`,
  :math:`A_t = \delta_t + \gamma\lambda A_{t+1}`;
* :func:`surrogate_grads` -- the mean clipped surrogate and its gradient in the policy's
  parameters (derivation in :mod:`course_lib.ppo`);
* :func:`value_grads` -- the critic's mean squared error and its gradient;
* :func:`ppo_update` -- ``epochs`` passes over one iteration's samples in random minibatches,
  an Adam step on the policy (ascending the surrogate; for TNB along the bisector of the
  task and intrinsic gradients) and on each critic.
"""
from __future__ import annotations

import numpy as np

from .._checks import ArgumentTypeError, check_array, check_finite_state, check_real
from ..nn import MLP, Adam
from ..rng import as_generator
from ..social import tnb_direction
from .config import PPOConfig
from .policy import GaussianPolicy

__all__ = ["gae", "surrogate_grads", "value_grads", "ppo_update", "PARAM_NAMES"]

#: The policy's parameters in the order of its flat gradient vector.
PARAM_NAMES = MLP.names + ("log_std",)


def gae(reward, values, last_values, alive, ended, gamma: float = 0.99, lam: float = 0.95):
    r"""Generalised advantage estimates and returns, shapes (T, N).

    :math:`\delta_t = r_t + \gamma V(s_{t+1})[\text{not ended}_t] - V(s_t)`,
    :math:`A_t = \delta_t + \gamma\lambda A_{t+1}[\text{not ended}_t]`; the last step of a batch
    that did not end bootstraps from ``last_values`` (a time-limit truncation).  Steps
    taken after an episode ended (``alive`` False) get advantage 0.

    Parameters
    ----------
    reward, values : array_like, shape (T, N)
    last_values : array_like, shape (N,)
        :math:`V` of the observation after the last step.
    alive, ended : array_like of bool, shape (T, N)
    gamma, lam : float in [0, 1]

    Returns
    -------
    adv, returns : ndarray (T, N)
        ``returns = adv + values`` (the critic's targets).
    """
    reward = check_array("reward", reward, shape=(None, None))
    values = check_array("values", values, shape=(None, None))
    if values.shape != reward.shape:
        raise ValueError(f"reward and values must have the same shape (T, N); got shapes {reward.shape} and "
                         f"{values.shape}")
    T, N = reward.shape
    last_values = check_array("last_values", last_values, shape=(N,))
    alive, ended = (_bool_array(k, v, (T, N)) for k, v in (("alive", alive), ("ended", ended)))
    gamma = check_real("gamma", gamma, low=0, high=1)
    lam = check_real("lam", lam, low=0, high=1)
    adv = np.zeros_like(reward)
    next_adv, next_v = np.zeros(reward.shape[1]), last_values
    for t in reversed(range(T)):
        cont = ~ended[t]
        delta = reward[t] + gamma * next_v * cont - values[t]
        adv[t] = np.where(alive[t], delta + gamma * lam * cont * next_adv, 0.0)
        next_adv, next_v = adv[t], values[t]
    return adv, adv + values


def _bool_array(name: str, x, shape) -> np.ndarray:
    """A boolean array of the given shape, or an error naming it."""
    x = np.asarray(x)
    if x.dtype != bool:
        raise ArgumentTypeError(f"{name} must be a boolean array; got dtype {x.dtype}")
    if x.shape != tuple(shape):
        raise ValueError(f"{name} must have shape {tuple(shape)}; got shape {x.shape}")
    return x


def _samples(policy: GaussianPolicy, obs, act, logp_old, adv):
    """The checked sample arrays of :func:`surrogate_grads` and :func:`ppo_update`."""
    obs = policy.net.check_inputs(obs, "obs")
    n = len(obs)
    act = check_array("act", act, shape=(n, policy.n_act))
    logp_old = check_array("logp_old", logp_old, shape=(n,))
    adv = check_array("adv", adv, shape=(n,))
    return obs, act, logp_old, adv


def surrogate_grads(policy: GaussianPolicy, obs, act, logp_old, adv, clip: float = 0.2):
    """Mean clipped surrogate (to maximise) and its gradient: dict of the mean net's arrays and ``log_std``.

    ``obs`` (n, n_obs), ``act`` (n, n_act), ``logp_old`` and ``adv`` (n,); ``clip`` in (0, 1).
    """
    if not isinstance(policy, GaussianPolicy):
        raise ArgumentTypeError(f"policy must be a GaussianPolicy; got {type(policy).__name__}")
    obs, act, logp_old, adv = _samples(policy, obs, act, logp_old, adv)
    clip = check_real("clip", clip, low=0, high=1, low_open=True, high_open=True)
    return _surrogate_grads(policy, obs, act, logp_old, adv, clip)


def _surrogate_grads(policy, obs, act, logp_old, adv, clip):
    """:func:`surrogate_grads` without its argument checks (the minibatch loop of :func:`ppo_update`)."""
    mu, h = policy.net.forward(obs, check=False)
    std = np.exp(policy.log_std)
    z = (act - mu) / std
    logp = policy.log_prob_given_mean(mu, act, check=False)
    ratio = np.exp(logp - logp_old)
    unclipped, clipped = ratio * adv, np.clip(ratio, 1 - clip, 1 + clip) * adv
    n = len(adv)
    d_logp = np.where(unclipped <= clipped, ratio * adv, 0.0) / n          # d(mean L)/d log pi per sample
    # d log pi / d mu = (a - mu) / sigma^2
    grads = policy.net.backward(obs, h, d_logp[:, None] * z / std, check=False)
    grads["log_std"] = (d_logp[:, None] * (z ** 2 - 1.0)).sum(axis=0)
    return float(np.minimum(unclipped, clipped).mean()), grads


def value_grads(vnet: MLP, obs, returns):
    """Mean squared error of the critic ``vnet`` (n_obs -> 1) and its gradient.

    ``obs`` (n, n_obs), ``returns`` (n,).
    """
    _check_critic("vnet", vnet)
    obs = vnet.check_inputs(obs, "obs")
    returns = check_array("returns", returns, shape=(len(obs),))
    return _value_grads(vnet, obs, returns)


def _check_critic(name: str, vnet) -> None:
    if not isinstance(vnet, MLP) or vnet.n_out != 1:
        raise ArgumentTypeError(f"{name} must be an MLP with one output; got {type(vnet).__name__}")


def _value_grads(vnet, obs, returns):
    """:func:`value_grads` without its argument checks (the minibatch loop of :func:`ppo_update`)."""
    v, h = vnet.forward(obs, check=False)
    err = v[:, 0] - returns
    return float((err ** 2).mean()), vnet.backward(obs, h, (2 * err / len(err))[:, None], check=False)


def _negate(grads):
    return {k: -g for k, g in grads.items()}


def _flat(grads, names):
    return np.concatenate([grads[k].ravel() for k in names])


def _unflat(vector, like, names):
    out, i = {}, 0
    for k in names:
        out[k] = vector[i:i + like[k].size].reshape(like[k].shape)
        i += like[k].size
    return out


def ppo_update(policy: GaussianPolicy, critics: list, pi_opt: Adam, v_opts: list, obs, act, logp,
               advs: list, rets: list, config: PPOConfig, rng=None, *, iteration: int = 0) -> None:
    """``config.epochs`` passes over one iteration's samples, in random minibatches of ``config.minibatch``.

    Parameters
    ----------
    policy, critics : GaussianPolicy and a list of critic MLPs (one per reward stream)
    pi_opt, v_opts : Adam and a list of Adam (one per critic)
    obs, act, logp : arrays (n, n_obs), (n, n_act), (n,)
        The samples taken by running episodes and their log-probabilities at collection.
    advs, rets : lists of arrays (n,)
        Normalised advantages and critic targets, one pair per reward stream: one for
        PPO/WSR/IPD; (task, intrinsic) for TNB, whose policy step follows
        :func:`~course_lib.social.tnb_direction` of the two surrogate gradients.
    config : PPOConfig
    rng : None, int or numpy.random.Generator
        Draws one permutation of the samples per epoch.
    iteration : int
        Reported if the parameters diverge.

    The arguments are checked here, once; the minibatch loop runs unchecked, and the
    parameters are checked for divergence (NaN/inf or magnitude above 1e12, "reduce lr")
    after the last minibatch.
    """
    if not isinstance(config, PPOConfig):
        raise ArgumentTypeError(f"config must be a PPOConfig; got {type(config).__name__}")
    if not isinstance(policy, GaussianPolicy):
        raise ArgumentTypeError(f"policy must be a GaussianPolicy; got {type(policy).__name__}")
    for name, opts in (("pi_opt", [pi_opt]), ("v_opts", v_opts)):
        if not all(isinstance(o, Adam) for o in opts):
            raise ArgumentTypeError(f"{name} must hold Adam optimisers; got "
                                    f"{[type(o).__name__ for o in opts]}")
    n_streams = 2 if config.method == "tnb" else 1
    if not (len(critics) == len(v_opts) == len(advs) == len(rets) == n_streams):
        raise ValueError(f"critics, v_opts, advs and rets must each hold {n_streams} item(s) for method "
                         f"{config.method!r}; got {len(critics)}, {len(v_opts)}, {len(advs)}, {len(rets)}")
    obs, act, logp, _ = _samples(policy, obs, act, logp, np.zeros(len(obs)))
    n = len(obs)
    advs = [check_array(f"advs[{i}]", a, shape=(n,)) for i, a in enumerate(advs)]
    rets = [check_array(f"rets[{i}]", r, shape=(n,)) for i, r in enumerate(rets)]
    for i, critic in enumerate(critics):
        _check_critic(f"critics[{i}]", critic)
        if critic.n_in != policy.n_obs:
            raise ValueError(f"critics[{i}] must take {policy.n_obs} inputs (the policy's n_obs); "
                             f"got {critic.n_in}")
    g = as_generator(rng)
    for _ in range(config.epochs):
        order = g.permutation(n)
        for start in range(0, n, config.minibatch):
            b = order[start:start + config.minibatch]
            grads = [_surrogate_grads(policy, obs[b], act[b], logp[b], adv[b], config.clip)[1]
                     for adv in advs]
            if config.method == "tnb":
                d = tnb_direction(_flat(grads[0], PARAM_NAMES), _flat(grads[1], PARAM_NAMES), check=False)
                grad = _unflat(d, grads[0], PARAM_NAMES)
            else:
                grad = grads[0]
            params = dict(policy.net.params, log_std=policy.log_std)
            pi_opt.step(params, _negate(grad), check=False)            # ascend the surrogate
            policy.net.params = {k: params[k] for k in MLP.names}
            policy.log_std = np.maximum(params["log_std"], config.min_log_std)
            for critic, opt, ret in zip(critics, v_opts, rets):
                opt.step(critic.params, _value_grads(critic, obs[b], ret[b])[1], check=False)
    learner = f"train_ppo ({config.method})"
    check_finite_state(np.concatenate([policy.net.flat(), policy.log_std])[None], step=iteration,
                       learner=learner, cause="reduce lr")
    for critic in critics:
        check_finite_state(critic.flat()[None], step=iteration, learner=f"{learner} critic",
                           cause="reduce lr")
