"""PPO's training loop: rollout, advantages, update, repeated ``n_iters`` times.

One flat loop, in the manner of CleanRL's ``ppo.py``: every iteration collects
``n_envs`` episodes with :func:`~course_lib.ppo.rollout.collect`, computes each reward
stream's advantages by :func:`~course_lib.ppo.update.gae` (normalised to mean 0 and
standard deviation 1 over the iteration's samples) and updates the policy and the critics
with :func:`~course_lib.ppo.update.ppo_update`.  Random numbers all come from one
generator, in the order: the policy's initial weights, the critics', then per iteration
the rollout (start states, action noise) and one permutation per epoch.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from .._checks import ArgumentTypeError
from ..envs.batched import BatchEnv
from ..envs.point_routes import PointRoutesBatch
from ..nn import MLP, Adam
from ..rng import as_generator
from .config import PPOConfig
from .policy import GaussianPolicy, check_references
from .rollout import Rollout, collect
from .update import gae, ppo_update

__all__ = ["PPOResult", "train_ppo", "advantages"]


@dataclass
class PPOResult:
    """What :func:`train_ppo` returns."""
    policy: GaussianPolicy
    """the trained policy"""
    returns: np.ndarray
    """(n_iters,) mean task return of each iteration's rollout"""
    config: PPOConfig | None = None
    """the settings of the run"""


def advantages(ro: Rollout, critics: list, config: PPOConfig, *, iteration: int = 0):
    """Normalised GAE advantages and critic targets of each reward stream, at the steps of running episodes.

    The streams: the task reward (PPO, IPD), ``alpha * r_task + (1 - alpha) * r_int`` (WSR),
    or the task and the intrinsic reward separately (TNB, one critic each).

    Returns
    -------
    advs, rets : lists of ndarray, each (n,) with ``n = ro.alive.sum()``
    """
    if not isinstance(ro, Rollout):
        raise ArgumentTypeError(f"ro must be a Rollout; got {type(ro).__name__}")
    rewards = [ro.reward]
    if config.method == "wsr":
        rewards = [config.alpha * ro.reward + (1 - config.alpha) * ro.r_int]
    elif config.method == "tnb":
        rewards = [ro.reward, ro.r_int]
    if len(critics) != len(rewards):
        raise ValueError(f"critics must hold {len(rewards)} critic(s) for method {config.method!r}; "
                         f"got {len(critics)}")
    mask = ro.alive.reshape(-1)
    n_obs = ro.obs.shape[-1]
    advs, rets = [], []
    for rew, critic in zip(rewards, critics):
        values = critic(ro.obs.reshape(-1, n_obs))[:, 0].reshape(ro.reward.shape)
        last = critic(ro.last_obs)[:, 0]
        if not (np.all(np.isfinite(rew)) and np.all(np.isfinite(values)) and np.all(np.isfinite(last))):
            raise FloatingPointError(f"train_ppo ({config.method}) diverged at iteration {iteration}: "
                                     "non-finite advantages (NaN/inf rewards or values); reduce lr or check "
                                     "the environment")
        adv, ret = gae(rew, values, last, ro.alive, ro.ended, config.gamma, config.lam)
        adv = adv.reshape(-1)[mask]
        advs.append((adv - adv.mean()) / (adv.std() + 1e-8))
        rets.append(ret.reshape(-1)[mask])
    return advs, rets


def train_ppo(config: PPOConfig | int | None = None, /, *, references=(), batch_env: BatchEnv | None = None,
              rng=None, progress=None, **settings) -> PPOResult:
    """Train a policy by PPO or one of its social variants; see :mod:`course_lib.ppo`.

    Parameters
    ----------
    config : PPOConfig or int, optional
        The settings; an int is ``n_iters`` (``train_ppo(40, method="wsr")`` builds
        ``PPOConfig(n_iters=40, method="wsr")``).
    references : list of GaussianPolicy
        Reference policies (needed by every method but ``"ppo"``, which ignores them).
    batch_env : BatchEnv, optional
        Default ``PointRoutesBatch(config.n_envs)``; e.g. a
        :class:`~course_lib.envs.gym_vector.GymVectorBatch` for another task.
    rng : None, int or numpy.random.Generator
    progress : object with ``update(int)``, optional
        E.g. a ``tqdm`` bar, advanced once per iteration.
    **settings
        Fields of :class:`PPOConfig`, overriding ``config``'s.
    """
    fields = {f.name for f in dataclasses.fields(PPOConfig)}
    unknown = sorted(set(settings) - fields)
    if unknown:
        raise ArgumentTypeError(f"train_ppo got unknown setting(s) {unknown}; the settings are the fields of "
                                f"PPOConfig: {sorted(fields)}")
    if isinstance(config, PPOConfig):
        cfg = dataclasses.replace(config, **settings)
    elif config is None:
        cfg = PPOConfig(**settings)
    else:
        if "n_iters" in settings:
            raise ArgumentTypeError("train_ppo got n_iters twice (positionally and as a keyword)")
        cfg = PPOConfig(n_iters=config, **settings)
    if batch_env is not None and not isinstance(batch_env, BatchEnv):
        raise ArgumentTypeError(f"batch_env must be a BatchEnv (course_lib.envs.batched); got "
                                f"{type(batch_env).__name__}")
    if progress is not None and not callable(getattr(progress, "update", None)):
        raise ArgumentTypeError(f"progress must have an update(n) method (e.g. a tqdm bar); got {progress!r}")
    g = as_generator(rng)
    env = PointRoutesBatch(cfg.n_envs) if batch_env is None else batch_env
    if cfg.method != "ppo":
        references = check_references(references, env.n_obs, env.n_act)
    policy = GaussianPolicy(env.n_obs, env.n_act, cfg.n_hidden, log_std=cfg.log_std, rng=g)
    critics = [MLP(env.n_obs, cfg.n_hidden, 1, rng=g) for _ in range(2 if cfg.method == "tnb" else 1)]
    pi_opt, v_opts = Adam(cfg.lr), [Adam(cfg.lr) for _ in critics]
    history = []
    for it in range(cfg.n_iters):
        ro = collect(policy, env, cfg.max_steps, g, references=references if cfg.method != "ppo" else (),
                     r0=cfg.r0 if cfg.method == "ipd" else None, metric_std=cfg.metric_std)
        history.append(ro.episode_returns().mean())
        advs, rets = advantages(ro, critics, cfg, iteration=it)
        mask = ro.alive.reshape(-1)
        obs, act = ro.obs.reshape(-1, env.n_obs)[mask], ro.act.reshape(-1, env.n_act)[mask]
        ppo_update(policy, critics, pi_opt, v_opts, obs, act, ro.logp.reshape(-1)[mask], advs, rets, cfg, g,
                   iteration=it)
        if progress is not None:
            progress.update(1)
    return PPOResult(policy=policy, returns=np.array(history), config=cfg)
