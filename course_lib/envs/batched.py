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

  - ``SAME_STEP`` (:class:`TabularBatchEnv`, :class:`~.mountain_car.MountainCarBatch` by
    default): it is restarted within the same call and the observation it ended in is
    ``info["final_obs"]``;
  - ``DISABLED``: an ended copy is *frozen* until ``reset()`` -- later steps return its
    last observation again, reward 0 and ``terminated``/``truncated`` False -- while the
    other copies go on.  :class:`~.point_routes.PointRoutesBatch` and
    :class:`~.gym_vector.GymVectorBatch` keep stepping even when every copy is frozen (a
    caller's loop of fixed length runs to its end);
    ``MountainCarBatch(autoreset=False)`` freezes the same way (its ``ended`` array marks
    the copies) and raises ``RuntimeError`` (:data:`~.episode.ENDED`) once *every* copy has
    ended; :class:`~.uris.URISBatch` truncates all copies together at ``max_steps`` and
    raises ``RuntimeError`` (``ENDED``) on any step after that truncating step;

* ``step`` before ``reset`` raises ``RuntimeError("call reset() before step()")``,
  the same error as the single environments.

Used from chapter 3 on (:meth:`course_lib.mdp.FiniteMDP.simulator` under every learner of
:mod:`course_lib.pg`) and by the mountain-car, URIS and PPO chapters.
"""
from __future__ import annotations

import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv

from .._checks import ArgumentTypeError, check_array, check_distribution, check_int
from ..rng import as_generator
from ..sampling import inverse_cdf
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
    """Validate one action per copy: an integer array of shape ``(n_envs,)`` in ``[0, n_actions)``.

    Parameters
    ----------
    actions : array_like of int, shape (n_envs,)
    n_envs : int, >= 1
    n_actions : int, >= 1

    Returns
    -------
    ndarray of int, shape (n_envs,)
    """
    return _check_actions(actions, check_int("n_envs", n_envs), check_int("n_actions", n_actions))


def _check_actions(actions, n_envs: int, n_actions: int) -> np.ndarray:
    """:func:`check_batch_actions` for counts already known valid (a batch's own step)."""
    a = np.asarray(actions)
    if a.shape != (n_envs,) or not np.issubdtype(a.dtype, np.integer):
        raise ValueError(f"actions must be an integer array of shape ({n_envs},); got {a.dtype} {a.shape}")
    if a.min() < 0 or a.max() >= n_actions:
        raise ValueError(f"actions must lie in [0, {n_actions}); got values in [{a.min()}, {a.max()}]")
    return a


class TabularBatchEnv(BatchEnv):
    """``num_envs`` copies of a finite environment given by its tables: THE finite-MDP simulator.

    Every learner and estimator on a finite (PO)MDP steps one of these, usually built by
    :meth:`course_lib.mdp.FiniteMDP.simulator`.  A start state is drawn from ``mu0`` and a
    next state from ``P[s, a]`` by inverting the cumulative sums at one uniform per copy
    (:func:`course_lib.sampling.inverse_cdf`), in the order: ``reset`` -- the start states;
    each ``step`` -- the next states, then (only when an episode ended) the restarts.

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
        Number of copies (``num_envs``).
    terminal : array_like of bool, shape (S,), optional
        Entering one of these states ends the episode (``terminated``).
    max_steps : int, optional
        Episodes are ``truncated`` after this many steps; ``None`` for continuing tasks.
    rng : None, int or numpy.random.Generator
        Converted once by :func:`course_lib.rng.as_generator`; a Generator is used as is
        (shared with the caller, so a policy drawing from the same Generator interleaves
        its draws with the simulator's).

    Attributes
    ----------
    s : ndarray of int, shape (num_envs,)
        Current state of each copy (``None`` before ``reset``).
    t : ndarray of int, shape (num_envs,)
        Steps taken in the current episode.

    ==================  ==============  ========================================
    ``step`` returns    shape           meaning
    ==================  ==============  ========================================
    ``obs``             (num_envs,)     state index after auto-reset
    ``reward``          (num_envs,)     ``reward[s, a, s']``
    ``terminated``      (num_envs,)     entered a terminal state
    ``truncated``       (num_envs,)     reached ``max_steps``
    ``info``            dict            ``final_obs`` (num_envs,): state before reset
    ==================  ==============  ========================================

    Auto-reset is ``SAME_STEP``: a copy whose episode ended is restarted from ``mu0`` in
    the same call.
    """

    metadata = {"autoreset_mode": AutoresetMode.SAME_STEP}

    def __init__(self, P, reward, mu0, n_envs: int, *, terminal=None, max_steps=None, rng=None):
        P = check_array("P", P)
        if P.ndim != 3 or P.shape[0] != P.shape[2] or 0 in P.shape:
            raise ValueError(f"P must have shape (S, A, S) with S, A >= 1; got shape {P.shape}")
        check_distribution("P", P)
        S, A, _ = P.shape
        reward = check_array("reward", reward)
        if reward.shape != (S, A, S):
            raise ValueError(f"reward must have shape (S, A, S) = {(S, A, S)}; got shape {reward.shape}")
        mu0 = check_array("mu0", mu0)
        if mu0.shape != (S,):
            raise ValueError(f"mu0 must have shape (S,) = ({S},); got shape {mu0.shape}")
        check_distribution("mu0", mu0)
        self.num_envs = check_int("n_envs", n_envs)
        if max_steps is not None:
            max_steps = check_int("max_steps", max_steps)
        self.terminal = np.zeros(S, dtype=bool) if terminal is None else np.asarray(terminal)
        if self.terminal.dtype != bool:
            raise ArgumentTypeError(f"terminal must be a boolean array of shape (S,) = ({S},); "
                                    f"got dtype {self.terminal.dtype}")
        if self.terminal.shape != (S,):
            raise ValueError(f"terminal must have shape (S,) = ({S},); got shape {self.terminal.shape}")
        self.P, self.reward, self.mu0 = P, reward, mu0
        self.cum_P, self.cum_mu0 = np.cumsum(P, axis=2), np.cumsum(mu0)[None, :]
        self.n_states, self.n_actions = S, A
        self.max_steps = max_steps
        self._continuing = not self.terminal.any() and not max_steps     # the learners' continuing tasks
        self.single_observation_space, self.single_action_space = spaces.Discrete(S), spaces.Discrete(A)
        self.observation_space = spaces.MultiDiscrete(np.full(self.num_envs, S))
        self.action_space = spaces.MultiDiscrete(np.full(self.num_envs, A))
        self.rng = as_generator(rng)
        self.s = None
        self.t = np.zeros(self.num_envs, dtype=np.int64)

    def _starts(self, n: int) -> np.ndarray:
        return inverse_cdf(np.repeat(self.cum_mu0, n, axis=0), self.rng.random(n), check=False)

    def reset(self, *, seed=None, options=None):
        """Draw every copy's start state from ``mu0``; returns ``(obs, info)``, ``obs`` (num_envs,).

        Parameters
        ----------
        seed : None, int or numpy.random.Generator
            If given, replaces the batch's generator (:func:`course_lib.rng.as_generator`).
        options : None
            No options are supported (Gymnasium's signature); anything else is refused.
        """
        if options is not None and options != {}:
            raise ValueError(f"options must be None (TabularBatchEnv takes no reset options); got {options!r}")
        if seed is not None:
            self.rng = as_generator(seed, name="seed")
        self.s = self._starts(self.num_envs)
        self.t[:] = 0
        return self.s.copy(), {}

    def step(self, actions):
        """Move every copy by its action (an int array (num_envs,) in ``[0, A)``); see the class table."""
        self._require_reset(self.s is not None)
        return self.step_unchecked(_check_actions(actions, self.num_envs, self.n_actions))

    def step_unchecked(self, actions):
        """:meth:`step` without validating ``actions``: for a learner whose actions are valid by construction.

        The learners of :mod:`course_lib.pg` step this simulator millions of times with
        actions drawn by :meth:`course_lib.policies.SoftmaxPolicy.sample`, which are always an
        ``int64`` array of shape ``(num_envs,)`` in ``[0, A)``; checking them again at every
        step costs about as much as the step itself.  Anything else passed here gives
        undefined results (or a NumPy error): readers should call :meth:`step`.
        """
        self._require_reset(self.s is not None)
        a = actions
        s_next = inverse_cdf(self.cum_P[self.s, a], self.rng.random(self.num_envs), check=False)
        reward = self.reward[self.s, a, s_next]
        self.t += 1
        if self._continuing:           # no terminal state, no time limit: nothing ends, nothing resets
            self.s = s_next
            never = np.zeros(self.num_envs, bool)
            return s_next.copy(), reward, never, never.copy(), {"final_obs": s_next.copy()}
        terminated = self.terminal[s_next]
        if self.max_steps:
            truncated = ~terminated & (self.t >= self.max_steps)
        else:
            truncated = np.zeros(self.num_envs, bool)
        info = {"final_obs": s_next.copy()}
        done = terminated | truncated
        if done.any():
            s_next[done] = self._starts(int(done.sum()))
            self.t[done] = 0
        self.s = s_next
        return s_next.copy(), reward, terminated, truncated, info
