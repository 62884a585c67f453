r"""Goal-conditioned tabular Q-learning, with and without hindsight relabelling (HER).

A baseline for PCHID on GridWorld, chosen by the book (the talk's text does not state its
GridWorld baselines).  Tasks are pairs
:math:`(s_0, g)`; the reward is -1 per step and the episode ends on reaching :math:`g`.
Q-learning updates :math:`Q(s, g, a) \leftarrow Q + \alpha(r + \gamma\max_{a'}Q(s', g, a') - Q)`
on the episode's transitions with its own goal; HER {cite}`andrychowicz2017` (the
"future" strategy) replays each transition also with ``n_relabel`` goals that the
episode achieved later, for which the reward is informative even when the real goal
was never reached.  Used by chapter 10 (the continuous counterpart is
:mod:`course_lib.hindsight.her_reach`).
"""
from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .._checks import ArgumentTypeError, check_bool, check_int, check_real
from ..envs.gridworld import GridWorld
from ..rng import as_generator

__all__ = ["check_rates", "goal_q_learning"]


def check_rates(epsilon, alpha, gamma) -> tuple[float, float, float]:
    """Q-learning's rates: 0 <= epsilon <= 1, 0 < alpha <= 1, 0 < gamma <= 1 (ValueError naming the bad one).

    Returns the three as floats."""
    return (check_real("epsilon", epsilon, low=0.0, high=1.0),
            check_real("alpha", alpha, low=0.0, high=1.0, low_open=True),
            check_real("gamma", gamma, low=0.0, high=1.0, low_open=True))


def goal_q_learning(env: GridWorld, n_episodes: int, *, her: bool, length: int = 30, epsilon: float = 0.2,
                    alpha: float = 0.5, gamma: float = 0.95, n_relabel: int = 4, rng=None,
                    callback: Callable | None = None, callback_every: int = 50) -> np.ndarray:
    """Train a goal-conditioned Q table, shape (S, S, 4).

    ``callback(episode, Q)``, if given, runs every ``callback_every`` episodes.

    Ranges: ``n_episodes, length, callback_every >= 1``; ``n_relabel >= 0`` relabelled goals
    per transition when ``her`` (0 replays the episode's own goal only, as ``her=False``);
    the rates as in :func:`check_rates`.

    ``env`` must be deterministic (``slip = 0``) with at least two cells.  With
    ``0 < alpha <= 1`` each update is a convex combination of the entry and a target, so for
    ``gamma < 1`` the table stays within ``[-1/(1-gamma), 0]``: no divergence check is needed.
    """
    if not isinstance(env, GridWorld):
        raise ArgumentTypeError(f"env must be a GridWorld; got {type(env).__name__}")
    if env.slip != 0:
        raise ValueError(f"env.slip must be 0: goal_q_learning here assumes deterministic moves; "
                         f"got {env.slip}")
    if env.n_cells < 2:
        raise ValueError(f"env must have at least 2 cells (a goal other than the start); got {env.n_cells}")
    n_episodes, length = check_int("n_episodes", n_episodes), check_int("length", length)
    n_relabel = check_int("n_relabel", n_relabel, low=0)
    callback_every = check_int("callback_every", callback_every)
    her = check_bool("her", her)
    epsilon, alpha, gamma = check_rates(epsilon, alpha, gamma)
    if callback is not None and not callable(callback):
        raise ArgumentTypeError(f"callback must be callable or None; got {callback!r}")
    g_rng = as_generator(rng)
    S = env.n_cells
    Q = np.zeros((S, S, 4))
    for ep in range(1, n_episodes + 1):
        s = int(g_rng.integers(S))
        goal = int(g_rng.choice([c for c in range(S) if c != s]))
        traj_s, traj_a = [s], []
        for _ in range(length):
            a = int(g_rng.integers(4)) if g_rng.random() < epsilon else int(Q[s, goal].argmax())
            s = int(env.next_cell[s, a])
            traj_a.append(a)
            traj_s.append(s)
            if s == goal:
                break
        st, at = np.array(traj_s[:-1]), np.array(traj_a)
        nx = np.array(traj_s[1:])
        goals = [np.full(len(at), goal)]
        if her:
            T = len(at)
            for _ in range(n_relabel):
                future = g_rng.integers(np.arange(T), T) + 1          # an index strictly after t
                goals.append(np.array(traj_s)[future])
        for gl in goals:
            for t in range(len(at)):                                  # in time order, as an agent would
                done = nx[t] == gl[t]
                # -1 per step; the goal ends it
                target = -1.0 + (0.0 if done else gamma * Q[nx[t], gl[t]].max())
                Q[st[t], gl[t], at[t]] += alpha * (target - Q[st[t], gl[t], at[t]])
        if callback is not None and ep % callback_every == 0:
            callback(ep, Q)
    return Q
