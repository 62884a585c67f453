"""Any Gymnasium task as a :class:`~course_lib.envs.batched.BatchEnv`, episodes reset together.

Used by the full-scale social-influence experiment (:mod:`course_lib.experiments.social`,
chapter 12's MuJoCo command) to run the same PPO (:mod:`course_lib.ppo`) on, e.g.,
``Hopper-v5``: :class:`GymVectorBatch` wraps :class:`gymnasium.vector.SyncVectorEnv` with
the batch conventions of :class:`~course_lib.envs.point_routes.PointRoutesBatch`.
"""
from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode

from .._checks import ArgumentTypeError, check_array, check_int
from .batched import BatchEnv

__all__ = ["GymVectorBatch"]


class GymVectorBatch(BatchEnv):
    """``n_envs`` copies of the Gymnasium environment ``env_id`` (Box action spaces only).

    Parameters
    ----------
    env_id : str
        A registered Gymnasium id (``"Pendulum-v1"``, ``"Hopper-v5"`` with ``gymnasium[mujoco]``).
    n_envs : int
        Number of copies (``num_envs``).
    **make_kw
        Passed to :func:`gymnasium.make`.

    Auto-reset is ``DISABLED``: a copy whose episode ended stays ended until :meth:`reset`
    -- its last observation is repeated, its reward is 0 and its flags are ``False`` --
    while the others go on.  (Gymnasium's own ``DISABLED`` mode refuses to step an ended
    copy, so behind the scenes an ended copy is restarted and its outputs are ignored.)
    Observations are flattened to ``(num_envs, n_obs)`` floats; actions ``(num_envs, n_act)``
    are clipped to the action box.
    """

    metadata = {"autoreset_mode": AutoresetMode.DISABLED}

    def __init__(self, env_id: str, n_envs: int, **make_kw):
        if not isinstance(env_id, str):
            raise ArgumentTypeError(f"env_id must be a Gymnasium environment id (a str); got {env_id!r}")
        self.num_envs = check_int("n_envs", n_envs)
        try:
            gym.spec(env_id)
        except gym.error.Error as err:
            raise ValueError(f"env_id must be a registered Gymnasium id; got {env_id!r} ({err})") from None
        self.envs = gym.vector.SyncVectorEnv([lambda: gym.make(env_id, **make_kw)
                                              for _ in range(self.num_envs)],
                                             autoreset_mode=AutoresetMode.DISABLED)
        if not isinstance(self.envs.single_action_space, spaces.Box):
            space = self.envs.single_action_space
            self.envs.close()
            raise ValueError(f"env_id must name a task with a Box action space; {env_id!r} has {space}")
        self.single_observation_space = self.envs.single_observation_space
        self.single_action_space = self.envs.single_action_space
        self.observation_space, self.action_space = self.envs.observation_space, self.envs.action_space
        self.n_obs = int(np.prod(self.single_observation_space.shape))
        self.n_act = int(np.prod(self.single_action_space.shape))
        self.low, self.high = self.single_action_space.low, self.single_action_space.high
        self.obs = None

    def reset(self, *, seed=None, options=None):
        """Reset every copy; returns ``(obs, {})``, ``obs`` (num_envs, n_obs).

        ``seed``: a Generator draws one integer seed from itself (``integers(2**31)``), an
        int seeds the copies with ``seed, seed + 1, ...`` (Gymnasium's rule), ``None``
        continues the copies' own generators.
        """
        if options is not None:
            raise ValueError(f"options must be None (GymVectorBatch takes no reset options); got {options!r}")
        if isinstance(seed, np.random.Generator):
            seed = int(seed.integers(2 ** 31))
        elif seed is not None:
            seed = check_int("seed", seed, low=0)
        obs, _ = self.envs.reset(seed=seed)
        self._sub_ended = np.zeros(self.num_envs, dtype=bool)
        self.obs = obs.reshape(self.num_envs, -1).astype(float)
        self.done = np.zeros(self.num_envs, dtype=bool)
        return self.obs.copy(), {}

    def step(self, actions):
        """Step the copies with ``actions`` (num_envs, n_act); returns ``(obs, reward, terminated, truncated,
        {})``."""
        self._require_reset(self.obs is not None)
        a = check_array("actions", actions)
        if a.shape != (self.num_envs, self.n_act):
            raise ValueError(f"actions must have shape ({self.num_envs}, {self.n_act}); got shape {a.shape}")
        if self._sub_ended.any():                          # Gymnasium steps no ended copy: restart, ignore it
            self.envs.reset(options={"reset_mask": self._sub_ended})
        a = np.clip(a, self.low, self.high).reshape(self.action_space.shape)
        obs, r, term, trunc, _ = self.envs.step(a)
        self._sub_ended = np.asarray(term, dtype=bool) | np.asarray(trunc, dtype=bool)
        obs = obs.reshape(self.num_envs, -1).astype(float)
        run = ~self.done
        terminated, truncated = np.asarray(term, dtype=bool) & run, np.asarray(trunc, dtype=bool) & run
        self.obs = np.where(run[:, None], obs, self.obs)
        r = np.where(run, r, 0.0)
        self.done = self.done | terminated | truncated
        return self.obs.copy(), r, terminated, truncated, {}

    def close_extras(self, **kwargs) -> None:
        self.envs.close()
