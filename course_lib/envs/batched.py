"""Many independent copies of an environment, stepped as one array computation: the one batch interface.

Later chapters run 100 independent learners at once; they step all copies with one
call whose arrays have a leading ``num_envs`` axis.  Every batch in the library --
:class:`TabularBatchEnv` (any finite (PO)MDP given by its tables, and
:meth:`course_lib.mdp.FiniteMDP.simulator`), :class:`~.mountain_car.MountainCarBatch`,
:class:`~.uris.URISBatch`, :class:`~.point_routes.PointRoutesBatch` and
:class:`GymVectorBatch` -- is a :class:`BatchEnv`, which follows Gymnasium's vector
conventions (:class:`gymnasium.vector.VectorEnv`):

* ``reset(*, seed=None, options=None) -> (obs, info)``; a ``seed`` (None, int or
  Generator, see :func:`course_lib.rng.as_generator`) replaces the batch's generator;
* ``step(actions) -> (obs, reward, terminated, truncated, info)``, each of shape
  ``(num_envs,)`` (``obs`` and ``actions`` may have trailing axes);
* ``metadata["autoreset_mode"]`` states what happens when a copy's episode ends:
  ``SAME_STEP`` -- it is restarted within the same call and the observation it ended in
  is ``info["final_obs"]`` -- or ``DISABLED`` -- it stays ended and stepping it again
  is an error until ``reset()``;
* ``step`` before ``reset`` raises ``RuntimeError("call reset() before step()")``,
  the same error as the single environments.
"""
from __future__ import annotations

import numbers

import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv

from ..mdp import _as_float_array, _check_distribution_rows, _inverse_cdf
from ..rng import as_generator
from .episode import NOT_RESET

__all__ = ["AutoresetMode", "BatchEnv", "NOT_RESET", "TabularBatchEnv", "check_batch_actions"]



class BatchEnv(VectorEnv):
    """Base of every batch: Gymnasium's vector interface with a ``num_envs`` leading axis.

    Subclasses set ``num_envs`` and ``metadata["autoreset_mode"]`` and implement
    ``reset(*, seed=None, options=None)`` and ``step(actions)``; ``n_envs`` is an alias of
    ``num_envs``.
    """

    metadata = {"autoreset_mode": AutoresetMode.SAME_STEP}

    @property
    def n_envs(self) -> int:
        return self.num_envs

    @staticmethod
    def _require_reset(started: bool) -> None:
        if not started:
            raise RuntimeError(NOT_RESET)


def check_batch_actions(actions, n_envs: int, n_actions: int) -> np.ndarray:
    """Validate one action per copy: an integer array of shape ``(n_envs,)`` in ``[0, n_actions)``."""
    a = np.asarray(actions)
    if a.shape != (n_envs,) or not np.issubdtype(a.dtype, np.integer):
        raise ValueError(f"actions must be an integer array of shape ({n_envs},); got {a.dtype} {a.shape}")
    if a.min() < 0 or a.max() >= n_actions:
        raise ValueError(f"actions must lie in [0, {n_actions}); got values in [{a.min()}, {a.max()}]")
    return a


class TabularBatchEnv:
    """``n_envs`` copies of a finite environment given by its tables.

    Parameters
    ----------
    P : array_like, shape (S, A, S)
        Transition probabilities, eq. (2.3).
    reward : array_like, shape (S, A, S)
        Reward received on the transition ``s --a--> s'`` (deterministic given the
        transition; its expectation is eq. (2.4)).
    mu0 : array_like, shape (S,)
        Start-state distribution.
    n_envs : int
    terminal : array_like of bool, shape (S,), optional
        Entering one of these states ends the episode (``terminated``).
    max_steps : int, optional
        Episodes are ``truncated`` after this many steps; ``None`` for continuing tasks.
    rng : None, int or numpy.random.Generator

    ==================  ==============  ========================================
    ``step`` returns    shape           meaning
    ==================  ==============  ========================================
    ``obs``             (n_envs,)       state index after auto-reset
    ``reward``          (n_envs,)       ``reward[s, a, s']``
    ``terminated``      (n_envs,)       entered a terminal state
    ``truncated``       (n_envs,)       reached ``max_steps``
    ``info``            dict            ``final_obs`` (n_envs,): state before reset
    ==================  ==============  ========================================
    """

    def __init__(self, P, reward, mu0, n_envs: int, *, terminal=None, max_steps=None, rng=None):
        P = _as_float_array(P, "P")
        if P.ndim != 3 or P.shape[0] != P.shape[2]:
            raise ValueError(f"P must have shape (S, A, S); got {P.shape}")
        _check_distribution_rows(P, "P", "a distribution over next states")
        S, A, _ = P.shape
        reward = _as_float_array(reward, "reward")
        if reward.shape != (S, A, S):
            raise ValueError(f"reward must have shape (S, A, S) = {(S, A, S)}; got {reward.shape}")
        mu0 = _as_float_array(mu0, "mu0")
        if mu0.shape != (S,):
            raise ValueError(f"mu0 must have shape (S,) = ({S},); got {mu0.shape}")
        _check_distribution_rows(mu0[None], "mu0", "a distribution over states")
        if isinstance(n_envs, bool) or not isinstance(n_envs, numbers.Integral) or n_envs < 1:
            raise ValueError(f"n_envs must be a positive integer; got {n_envs!r}")
        if max_steps is not None and (isinstance(max_steps, bool) or not isinstance(max_steps, numbers.Integral)
                                      or max_steps < 1):
            raise ValueError(f"max_steps must be a positive integer or None; got {max_steps!r}")
        self.terminal = np.zeros(S, dtype=bool) if terminal is None else np.asarray(terminal, dtype=bool)
        if self.terminal.shape != (S,):
            raise ValueError(f"terminal must have shape (S,) = ({S},); got {self.terminal.shape}")
        self.P, self.reward, self.mu0 = P, reward, mu0
        self.cum_P, self.cum_mu0 = np.cumsum(P, axis=2), np.cumsum(mu0)[None, :]
        self.n_states, self.n_actions, self.n_envs = S, A, int(n_envs)
        self.max_steps = max_steps
        self.rng = as_generator(rng)
        self.s = None
        self.t = np.zeros(self.n_envs, dtype=np.int64)

    def _starts(self, n: int) -> np.ndarray:
        return _inverse_cdf(np.repeat(self.cum_mu0, n, axis=0), self.rng.random(n))

    def reset(self, *, seed=None):
        if seed is not None:
            self.rng = as_generator(seed)
        self.s = self._starts(self.n_envs)
        self.t[:] = 0
        return self.s.copy(), {}

    def step(self, actions):
        if self.s is None:
            raise RuntimeError("call reset() before step()")
        a = check_batch_actions(actions, self.n_envs, self.n_actions)
        s_next = _inverse_cdf(self.cum_P[self.s, a], self.rng.random(self.n_envs))
        reward = self.reward[self.s, a, s_next]
        self.t += 1
        terminated = self.terminal[s_next]
        truncated = ~terminated & (self.t >= self.max_steps) if self.max_steps else np.zeros(self.n_envs, bool)
        info = {"final_obs": s_next.copy()}
        done = terminated | truncated
        if done.any():
            s_next[done] = self._starts(int(done.sum()))
            self.t[done] = 0
        self.s = s_next
        return s_next.copy(), reward, terminated, truncated, info
