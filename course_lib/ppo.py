r"""Proximal policy optimisation (clipped surrogate, GAE) in numpy, with hand-written gradients.

PPO {cite}`schulman2017` with generalised advantage estimation {cite}`schulman2016gae`, on
the course's :class:`~course_lib.nn.MLP`.  The policy is Gaussian,
:math:`\pi(a|s) = N(\mu_\phi(s), \operatorname{diag}(e^{2\ell}))` with a state-independent
log-std :math:`\ell`; the critic is a second MLP.  For one sample the clipped surrogate is

.. math:: L = \min\big(\rho A,\ \operatorname{clip}(\rho, 1-\epsilon, 1+\epsilon) A\big),\qquad
          \rho = \exp(\log\pi(a|s) - \log\pi_{old}(a|s)),

whose derivative in :math:`\log\pi` is :math:`\rho A` where the unclipped term is the minimum
and 0 where the clip is active; the chain rule continues with
:math:`\partial\log\pi/\partial\mu = (a-\mu)/\sigma^2` and :math:`\partial\log\pi/\partial\ell = (a-\mu)^2/\sigma^2 - 1`,
then back through the network (:meth:`MLP.backward`).

Rollouts are batches of synchronous episodes of fixed length on the batched
:func:`~course_lib.envs.point_routes_step`; an episode that ends early (goal, or a
``terminate`` signal) stays ended until the batch resets.  The ``method`` switch adds the
talk's three ways of being different from reference policies (see :mod:`course_lib.social`):

* ``"ppo"`` — the task reward only;
* ``"wsr"`` — reward :math:`\alpha r_{task} + (1-\alpha) r_{int}` (eq. 12);
* ``"tnb"`` — separate task and intrinsic advantages (two critics), their surrogate
  gradients combined by the bisector (23) (corrected form, :func:`~course_lib.social.tnb_direction`);
* ``"ipd"`` — the task reward only, but an episode is terminated at the first step where
  the intrinsic reward falls below ``r0`` (the reference policies "send termination
  signals"), so the learner never collects experience outside the feasible region.

The intrinsic reward is the policy's uniqueness at the visited state,
:math:`r_{int}(s) = \min_j D_{TV}(\pi(\cdot|s), \pi_j(\cdot|s))`, computed with
:func:`~course_lib.diversity.gaussian_tv` between the mean actions under a common
``metric_std`` (so the distance compares behaviours, not exploration noise), after
clipping them to the action box.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.special import ndtr

from .envs.point_routes import START, _step, geodesic_distance
from .nn import MLP, Adam
from .rng import as_generator
from .social import tnb_direction

__all__ = ["GaussianPolicy", "Rollout", "PointRoutesBatch", "GymVectorBatch", "collect", "gae", "surrogate_grads", "value_grads", "train_ppo",
           "PPOResult", "intrinsic_reward"]


class GaussianPolicy:
    """Gaussian policy: mean from an :class:`MLP` (tanh hidden layer), state-independent log-std."""

    def __init__(self, n_obs: int = 2, n_act: int = 2, n_hidden: int = 32, *, log_std: float = 0.0, rng=None):
        self.net = MLP(n_obs, n_hidden, n_act, out_scale=0.01, rng=rng)
        self.log_std = np.full(n_act, float(log_std))

    def mean(self, obs):
        return self.net(obs)

    def log_prob(self, obs, act):
        mu = self.mean(obs)
        z = (np.asarray(act) - mu) / np.exp(self.log_std)
        return (-0.5 * z ** 2 - self.log_std - 0.5 * np.log(2 * np.pi)).sum(axis=-1)

    def sample(self, obs, rng):
        mu = self.mean(obs)
        return mu + np.exp(self.log_std) * rng.standard_normal(mu.shape)


def intrinsic_reward(policy, references, obs, metric_std: float = 0.3):
    r""":math:`r_{int}(s) = \min_j D_{TV}` between mean actions under a common ``metric_std``; shape (N,).

    The means are clipped to the action box first: the environment clips actions, so two
    means outside the box in the same corner are the same behaviour (without the clip a
    learner earns "uniqueness" by pushing its mean far outside the box).
    """
    return _intrinsic(policy.mean(obs), references, obs, metric_std)


def _intrinsic(mu, references, obs, metric_std):
    """:func:`intrinsic_reward` given the policy's mean actions ``mu`` at ``obs``.

    Evaluates :func:`~course_lib.diversity.gaussian_tv` (eq. ch12-gaussian-tv) inline, without
    its argument checks, because it runs at every step of every rollout.
    """
    mu = np.clip(mu, -1, 1)
    tv = []
    for ref in references:
        delta = np.sqrt((((mu - np.clip(ref.mean(obs), -1, 1)) / metric_std) ** 2).sum(axis=-1))
        tv.append(2.0 * ndtr(delta / 2.0) - 1.0)
    return np.min(tv, axis=0)


@dataclass
class Rollout:
    """A batch of synchronous episodes: arrays (T, N, ...) and the final observations (N, 2)."""
    obs: np.ndarray
    act: np.ndarray
    logp: np.ndarray
    reward: np.ndarray
    r_int: np.ndarray
    alive: np.ndarray          # the step was taken by a running episode
    ended: np.ndarray          # the episode ended at this step (goal or termination signal)
    last_obs: np.ndarray

    def episode_returns(self):
        return (self.reward * self.alive).sum(axis=0)


class PointRoutesBatch:
    """``n_envs`` PointRoutes episodes at once: ``reset(rng)`` -> obs (N, 2); ``step(a)`` -> obs, reward, terminated."""

    n_obs, n_act = 2, 2

    def __init__(self, n_envs: int, **env_kw):
        self.n_envs, self.env_kw = n_envs, env_kw

    def reset(self, rng):
        self.x = START + rng.uniform(-0.05, 0.05, (self.n_envs, 2))
        self._dist = geodesic_distance(self.x, self.env_kw.get("obstacle_radius", 0.5))
        return self.x

    def step(self, a):
        kw = {"max_speed": 0.15, "obstacle_radius": 0.5, "goal_radius": 0.2, **self.env_kw}
        self.x, r, arrived, self._dist = _step(self.x, a, self._dist, kw["max_speed"], kw["obstacle_radius"],
                                               kw["goal_radius"])
        return self.x, r, arrived


class GymVectorBatch:
    """The same protocol over any Gymnasium environment id (e.g. MuJoCo ``Hopper-v5``), episodes reset together.

    Wraps :class:`gymnasium.vector.SyncVectorEnv` with autoreset disabled; an environment
    whose episode has ended is not stepped again until the next :meth:`reset` (its last
    observation is repeated).  Box action spaces only; actions are clipped to the box.
    """

    def __init__(self, env_id: str, n_envs: int, **make_kw):
        import gymnasium as gym

        self.envs = gym.vector.SyncVectorEnv([lambda: gym.make(env_id, **make_kw) for _ in range(n_envs)],
                                             autoreset_mode=gym.vector.AutoresetMode.DISABLED)
        self.n_envs = n_envs
        self.n_obs = int(np.prod(self.envs.single_observation_space.shape))
        self.n_act = int(np.prod(self.envs.single_action_space.shape))
        self.low, self.high = self.envs.single_action_space.low, self.envs.single_action_space.high

    def reset(self, rng):
        obs, _ = self.envs.reset(seed=int(rng.integers(2 ** 31)))
        self.obs, self.done = obs.reshape(self.n_envs, -1).astype(float), np.zeros(self.n_envs, dtype=bool)
        return self.obs

    def step(self, a):
        obs, r, term, trunc, _ = self.envs.step(np.clip(a, self.low, self.high))
        obs = obs.reshape(self.n_envs, -1).astype(float)
        ended = (term | trunc) & ~self.done
        self.obs = np.where(self.done[:, None], self.obs, obs)
        r = np.where(self.done, 0.0, r)
        self.done |= ended
        return self.obs, r, np.asarray(term, dtype=bool)


def collect(policy, batch_env, max_steps: int, rng, *, references=(), r0=None, metric_std=0.3,
            deterministic=False) -> Rollout:
    """Run ``batch_env.n_envs`` episodes of ``max_steps``; with ``r0`` set, end episodes whose r_int < r0 (IPD)."""
    x = batch_env.reset(rng)
    n = len(x)
    alive = np.ones(n, dtype=bool)
    keys = ("obs", "act", "logp", "reward", "r_int", "alive", "ended")
    out = {k: [] for k in keys}
    for _ in range(max_steps):
        mu = policy.mean(x)                                 # one forward pass for the action, r_int and log pi
        a = mu if deterministic else mu + np.exp(policy.log_std) * rng.standard_normal(mu.shape)
        r_int = _intrinsic(mu, references, x, metric_std) if references else np.zeros(n)
        z = (a - mu) / np.exp(policy.log_std)
        logp = (-0.5 * z ** 2 - policy.log_std - 0.5 * np.log(2 * np.pi)).sum(axis=-1)
        nx, r, arrived = batch_env.step(a)
        ended = arrived | (r_int < r0 if r0 is not None else False)
        for k, v in zip(keys, (x, a, logp, r, r_int, alive.copy(), ended & alive)):
            out[k].append(v)
        alive &= ~ended
        x = np.where(alive[:, None], nx, x)
    return Rollout(**{k: np.array(v) for k, v in out.items()}, last_obs=x)


def gae(reward, values, last_values, alive, ended, gamma=0.99, lam=0.95):
    r"""Generalised advantage estimates and returns, shapes (T, N).

    :math:`\delta_t = r_t + \gamma V(s_{t+1})[\text{not ended}_t] - V(s_t)`,
    :math:`A_t = \delta_t + \gamma\lambda A_{t+1}[\text{not ended}_t]`; the last step of a batch
    that did not end bootstraps from ``last_values`` (a time-limit truncation).  Steps
    taken after an episode ended (``alive`` False) get advantage 0.
    """
    T = len(reward)
    adv = np.zeros_like(reward)
    next_adv, next_v = np.zeros(reward.shape[1]), last_values
    for t in reversed(range(T)):
        cont = ~ended[t]
        delta = reward[t] + gamma * next_v * cont - values[t]
        adv[t] = np.where(alive[t], delta + gamma * lam * cont * next_adv, 0.0)
        next_adv, next_v = adv[t], values[t]
    return adv, adv + values


def surrogate_grads(policy, obs, act, logp_old, adv, clip=0.2):
    """Mean clipped surrogate (to maximise) and its gradient: dict of the mean net's arrays and ``log_std``."""
    mu, h = policy.net.forward(obs)
    std = np.exp(policy.log_std)
    z = (act - mu) / std
    logp = (-0.5 * z ** 2 - policy.log_std - 0.5 * np.log(2 * np.pi)).sum(axis=-1)
    ratio = np.exp(logp - logp_old)
    unclipped, clipped = ratio * adv, np.clip(ratio, 1 - clip, 1 + clip) * adv
    n = len(adv)
    d_logp = np.where(unclipped <= clipped, ratio * adv, 0.0) / n          # d(mean L)/d log pi per sample
    grads = policy.net.backward(obs, h, d_logp[:, None] * z / std)          # d log pi / d mu = (a - mu) / sigma^2
    grads["log_std"] = (d_logp[:, None] * (z ** 2 - 1.0)).sum(axis=0)
    return float(np.minimum(unclipped, clipped).mean()), grads


def value_grads(vnet, obs, returns):
    """Mean squared error of the critic and its gradient."""
    v, h = vnet.forward(obs)
    err = v[:, 0] - returns
    return float((err ** 2).mean()), vnet.backward(obs, h, (2 * err / len(err))[:, None])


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


@dataclass
class PPOResult:
    policy: GaussianPolicy
    returns: np.ndarray                      # (n_iters,) mean task return of each iteration's rollout


def train_ppo(n_iters: int, *, method: str = "ppo", references=(), alpha: float = 0.5, r0: float = 0.3,
              n_envs: int = 32, max_steps: int = 30, n_hidden: int = 32, lr: float = 3e-3, epochs: int = 8,
              minibatch: int = 240, gamma: float = 0.99, lam: float = 0.95, clip: float = 0.2,
              metric_std: float = 0.3, batch_env=None, log_std: float = 0.0,
              min_log_std: float = -1.0, rng=None, progress=None) -> PPOResult:
    """Train a policy by PPO or one of its social variants (``method``); see the module docstring.

    ``batch_env`` defaults to ``PointRoutesBatch(n_envs)``; pass a :class:`GymVectorBatch`
    for another task.  ``progress`` (e.g. a ``tqdm`` bar) gets ``update(1)`` per iteration.
    """
    methods = ("ppo", "wsr", "tnb", "ipd")
    if method not in methods:
        raise ValueError(f"method must be one of {methods}; got {method!r}")
    references = list(references)
    if method != "ppo" and not references:
        raise ValueError(f"method {method!r} needs at least one reference policy")
    if not 0 < alpha <= 1:
        raise ValueError(f"alpha must lie in (0, 1]; got {alpha}")
    for name, v in (("n_iters", n_iters), ("n_envs", n_envs), ("epochs", epochs), ("minibatch", minibatch)):
        if isinstance(v, bool) or not isinstance(v, int) or v < 1:
            raise ValueError(f"{name} must be a positive integer; got {v!r}")
    g = as_generator(rng)
    env = PointRoutesBatch(n_envs) if batch_env is None else batch_env
    policy = GaussianPolicy(env.n_obs, env.n_act, n_hidden, log_std=log_std, rng=g)
    critics = [MLP(env.n_obs, n_hidden, 1, rng=g) for _ in range(2 if method == "tnb" else 1)]
    pi_opt, v_opts = Adam(lr), [Adam(lr) for _ in critics]
    names = MLP.names + ("log_std",)
    history = []
    for it in range(n_iters):
        ro = collect(policy, env, max_steps, g, references=references if method != "ppo" else (),
                     r0=r0 if method == "ipd" else None, metric_std=metric_std)
        history.append(ro.episode_returns().mean())
        rewards = [ro.reward]
        if method == "wsr":
            rewards = [alpha * ro.reward + (1 - alpha) * ro.r_int]
        elif method == "tnb":
            rewards = [ro.reward, ro.r_int]
        mask = ro.alive.reshape(-1)
        obs, act = ro.obs.reshape(-1, env.n_obs)[mask], ro.act.reshape(-1, env.n_act)[mask]
        logp = ro.logp.reshape(-1)[mask]
        advs, rets = [], []
        for rew, critic in zip(rewards, critics):
            values = critic(ro.obs.reshape(-1, env.n_obs))[:, 0].reshape(ro.reward.shape)
            adv, ret = gae(rew, values, critic(ro.last_obs)[:, 0], ro.alive, ro.ended, gamma, lam)
            adv = adv.reshape(-1)[mask]
            if not np.all(np.isfinite(adv)):
                raise FloatingPointError(f"train_ppo ({method}) diverged at iteration {it}: non-finite advantages "
                                         "(NaN/inf rewards or values); reduce lr or check the environment")
            advs.append((adv - adv.mean()) / (adv.std() + 1e-8))
            rets.append(ret.reshape(-1)[mask])
        n = len(obs)
        for _ in range(epochs):
            order = g.permutation(n)
            for start in range(0, n, minibatch):
                b = order[start:start + minibatch]
                grads = [surrogate_grads(policy, obs[b], act[b], logp[b], adv[b], clip)[1] for adv in advs]
                if method == "tnb":
                    d = tnb_direction(_flat(grads[0], names), _flat(grads[1], names))
                    grad = _unflat(d, grads[0], names)
                else:
                    grad = grads[0]
                params = dict(policy.net.params, log_std=policy.log_std)
                pi_opt.step(params, _negate(grad))                          # ascend the surrogate
                policy.net.params = {k: params[k] for k in MLP.names}
                policy.log_std = np.maximum(params["log_std"], min_log_std)
                for critic, opt, ret in zip(critics, v_opts, rets):
                    opt.step(critic.params, value_grads(critic, obs[b], ret[b])[1])
        if not (np.all(np.isfinite(policy.net.flat())) and np.all(np.isfinite(policy.log_std))):
            raise FloatingPointError(f"train_ppo ({method}) diverged at iteration {it}; reduce lr")
        if progress is not None:
            progress.update(1)
    return PPOResult(policy=policy, returns=np.array(history))

