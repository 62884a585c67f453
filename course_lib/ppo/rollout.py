"""PPO's rollout: synchronous episodes of fixed length on a :class:`~course_lib.envs.batched.BatchEnv`.

:func:`collect` steps every copy of the batch ``max_steps`` times with the policy's
actions.  An episode ends at the batch's ``terminated`` (the goal), at its ``truncated``,
or -- with ``r0`` set (IPD) -- at the first step whose intrinsic reward is below ``r0``;
after that its steps are recorded with ``alive`` False and ignored by the update.
Random numbers, in order: the batch's start states (``reset(seed=rng)``), then one
standard normal per action dimension, copy and step.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._checks import ArgumentTypeError, check_array, check_bool, check_int, check_real
from ..envs.batched import BatchEnv
from ..rng import as_generator
from .policy import GaussianPolicy, check_references, intrinsic_reward_of_means

__all__ = ["Rollout", "collect"]


@dataclass
class Rollout:
    """A batch of synchronous episodes: arrays (T, N, ...) and the final observations (N, n_obs).

    ==============  ==============  ==========================================================
    field           shape           meaning
    ==============  ==============  ==========================================================
    ``obs``         (T, N, n_obs)   observation at each step (frozen once the episode ended)
    ``act``         (T, N, n_act)   action taken
    ``logp``        (T, N)          its log-probability under the policy that collected it
    ``reward``      (T, N)          task reward (meaningful where ``alive``)
    ``r_int``       (T, N)          intrinsic reward (zeros without references)
    ``alive``       (T, N) bool     the step was taken by a running episode
    ``ended``       (T, N) bool     the episode ended at this step (goal or termination signal)
    ``last_obs``    (N, n_obs)      observation after the last step (for the bootstrap)
    ==============  ==============  ==========================================================
    """
    obs: np.ndarray
    act: np.ndarray
    logp: np.ndarray
    reward: np.ndarray
    r_int: np.ndarray
    alive: np.ndarray
    ended: np.ndarray
    last_obs: np.ndarray

    def episode_returns(self) -> np.ndarray:
        """Undiscounted task return of each episode, shape (N,)."""
        return (self.reward * self.alive).sum(axis=0)


def collect(policy: GaussianPolicy, batch_env: BatchEnv, max_steps: int, rng=None, *, references=(), r0=None,
            metric_std: float = 0.3, deterministic: bool = False) -> Rollout:
    """Run ``batch_env.num_envs`` episodes of ``max_steps``; with ``r0``, end those whose r_int < r0 (IPD).

    Parameters
    ----------
    policy : GaussianPolicy
    batch_env : BatchEnv
        Observations (num_envs, policy.n_obs), actions (num_envs, policy.n_act).
    max_steps : int
    rng : None, int or numpy.random.Generator
        Passed to ``batch_env.reset(seed=...)`` and used for the actions' noise.
    references : list of GaussianPolicy, optional
        Reference policies for the intrinsic reward (``r_int`` is 0 without them).
    r0 : float in (0, 1], optional
        IPD's termination threshold; needs ``references``.
    metric_std : float
    deterministic : bool
        Act with the mean (no noise, no random numbers drawn).
    """
    if not isinstance(policy, GaussianPolicy):
        raise ArgumentTypeError(f"policy must be a GaussianPolicy; got {type(policy).__name__}")
    if not isinstance(batch_env, BatchEnv):
        raise ArgumentTypeError(f"batch_env must be a BatchEnv (course_lib.envs.batched); got "
                                f"{type(batch_env).__name__}")
    max_steps = check_int("max_steps", max_steps)
    references = list(references) if not isinstance(references, GaussianPolicy) else references
    if references:
        references = check_references(references, policy.n_obs, policy.n_act)
    if r0 is not None:
        r0 = check_real("r0", r0, low=0, high=1, low_open=True)
        if not references:
            raise ValueError("r0 (IPD's termination threshold) needs at least one reference policy")
    metric_std = check_real("metric_std", metric_std, low=0, low_open=True)
    deterministic = check_bool("deterministic", deterministic)
    g = as_generator(rng)
    x, _ = batch_env.reset(seed=g)
    n = batch_env.num_envs
    x = check_array("batch_env's observations", x, shape=(n, policy.n_obs))
    alive = np.ones(n, dtype=bool)
    keys = ("obs", "act", "logp", "reward", "r_int", "alive", "ended")
    out = {k: [] for k in keys}
    for _ in range(max_steps):                              # arguments checked above: the loop runs unchecked
        mu = policy.mean(x, check=False)                    # one forward pass: the action, r_int and log pi
        a = mu if deterministic else mu + np.exp(policy.log_std) * g.standard_normal(mu.shape)
        r_int = (intrinsic_reward_of_means(mu, references, x, metric_std, check=False) if references
                 else np.zeros(n))
        logp = policy.log_prob_given_mean(mu, a, check=False)
        nx, r, terminated, truncated, _ = batch_env.step(a)
        if not np.isfinite(nx.sum()):
            raise FloatingPointError("batch_env returned non-finite observations (NaN/inf); "
                                     "check the environment")
        ended = terminated | (r_int < r0 if r0 is not None else False)
        for k, v in zip(keys, (x, a, logp, r, r_int, alive.copy(), ended & alive)):
            out[k].append(v)
        x = np.where((alive & ~ended)[:, None], nx, x)      # a truncated episode keeps its last observation
        alive &= ~(ended | truncated)
    return Rollout(**{k: np.array(v) for k, v in out.items()}, last_obs=x)
