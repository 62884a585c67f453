r"""A simple HER baseline for :class:`~course_lib.envs.PointReach`: tile-coded Q-learning with relabelling.

Used by chapter 10.  Episodes step through the environment's own physics,
:func:`~course_lib.envs.point_reach.point_reach_step`.

The continuous counterpart of :func:`course_lib.hindsight.her.goal_q_learning`, and the
kind of baseline the HER paper {cite}`andrychowicz2017` improves on with a deep critic:

* **actions** — 25 velocity commands, the grid :math:`\{-1, -\tfrac12, 0, \tfrac12, 1\}^2`
  (:data:`ACTIONS`); its reachable lattice has spacing :math:`v_{\max}/2 = 0.05`, so every
  goal is within :math:`0.035 <` ``radius`` of a reachable point;
* **Q-function** — linear in a tile coding ({cite}`sutton1998`, §8.3.2) of the displacement
  :math:`d = g - x` (the task is translation invariant away from the walls), one weight
  per (tile, action): :math:`Q(x, g, a) = \sum_{i=1}^{n} w[\text{tile}_i(g - x), a]`;
* **learning** — episodes are run in batches of ``batch`` with :math:`\epsilon`-greedy
  actions; their transitions (with the episode's goal and, for HER, ``n_relabel`` goals
  achieved later in the same episode — the "future" strategy) are replayed ``sweeps``
  times with the Q-learning target

  .. math:: y = \begin{cases} 0 & \|x' - g\| \le r \text{ (the goal ends the episode)}\\
            -1 + \gamma \max_{a'} Q(x', g, a') & \text{otherwise,}\end{cases}

  and each weight moves ``alpha / n_tilings`` times the mean TD error of the transitions
  that touch it (a batch semi-gradient step, normalised per weight so that popular tiles
  do not overshoot).

Weights start at 0, which is optimistic (every return is :math:`\le 0`); the chapter
discusses what that does to the comparison with and without HER.
"""
from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .._checks import ArgumentTypeError, check_array, check_bool, check_finite_state, check_int, check_real
from ..envs.point_reach import PointReach, point_reach_step
from ..rng import as_generator
from .her import check_rates
from .pchid_reach import check_pairs, check_reach_env

__all__ = ["ACTIONS", "DisplacementTiles", "q_values", "reach_q_learning", "greedy_success"]

_LEVELS = np.array([-1.0, -0.5, 0.0, 0.5, 1.0])
ACTIONS = np.array([(a, b) for a in _LEVELS for b in _LEVELS])
"""The 25 discrete velocity commands, shape (25, 2)."""


class DisplacementTiles:
    r"""Tile coding of a displacement :math:`d \in [-2, 2]^2`.

    ``n_tilings`` square grids of side ``width``, each shifted by a different fraction of
    a tile along the direction (1, 3) (Sutton & Barto's asymmetric offsets).

    ========  ====================  ================================
    name      shape                 meaning
    ========  ====================  ================================
    ``d``     (M, 2)                displacements ``g - x``
    return    (M, n_tilings) int    index of the active tile per tiling
    ========  ====================  ================================
    """

    def __init__(self, n_tilings: int = 8, width: float = 0.5):
        self.n_tilings = check_int("n_tilings", n_tilings)
        self.width = check_real("width", width, low=0.0, high=4.0, low_open=True)
        self.per_side = int(np.ceil(4 / self.width)) + 1
        self.n_features = self.n_tilings * self.per_side ** 2
        self.offsets = ((np.arange(self.n_tilings)[:, None] * np.array([1.0, 3.0]) / self.n_tilings % 1.0)
                        * self.width)

    def __call__(self, d) -> np.ndarray:
        """Active tile of each tiling: displacements (M, 2) -> int (M, n_tilings) (clipped to [-2, 2]^2)."""
        d = check_array("displacements", d, shape=(None, 2))
        return self._index(d)

    def _index(self, d: np.ndarray) -> np.ndarray:
        ij = np.floor((np.clip(d, -2, 2)[:, None, :] + 2 + self.offsets) / self.width).astype(np.int64)
        return (np.arange(self.n_tilings) * self.per_side + ij[..., 0]) * self.per_side + ij[..., 1]


def _q(w, tiles, x, g):
    """:func:`q_values` without the checks (the learner's inner loop)."""
    return w[tiles._index(g - x)].sum(axis=1)


def _check_weights(w, tiles) -> tuple[np.ndarray, DisplacementTiles]:
    if not isinstance(tiles, DisplacementTiles):
        raise ArgumentTypeError(f"tiles must be a DisplacementTiles; got {type(tiles).__name__}")
    return check_array("w", w, shape=(tiles.n_features, len(ACTIONS))), tiles


def q_values(w, tiles: DisplacementTiles, x, g) -> np.ndarray:
    """:math:`Q(x, g, a)` of all 25 actions: weights (F, 25), pairs (M, 2) -> (M, 25)."""
    w, tiles = _check_weights(w, tiles)
    x, g = check_pairs(x, g, arena=(False, False))
    return _q(w, tiles, x, g)


def greedy_success(env: PointReach, w, tiles: DisplacementTiles, x0, goals,
                   max_steps: int | None = None) -> float:
    """Fraction of tasks ``(x0[i], goals[i])`` (shapes (M, 2), M >= 1) the greedy policy of ``w`` solves.

    Each task runs for ``max_steps >= 0`` steps (default ``env.max_steps``; 0 counts only the
    tasks that start within ``radius``) and counts as solved once within ``radius`` of its goal.
    """
    check_reach_env(env)
    w, tiles = _check_weights(w, tiles)
    x, goals = check_pairs(x0, goals, names=("x0", "goals"), arena=(True, False), min_pairs=1)
    max_steps = env.max_steps if max_steps is None else check_int("max_steps", max_steps, low=0)
    done = np.linalg.norm(x - goals, axis=1) <= env.radius
    for _ in range(max_steps):
        a = _q(w, tiles, x, goals).argmax(axis=1)
        x = np.where(done[:, None], x, point_reach_step(x, ACTIONS[a], env.max_speed))
        done |= np.linalg.norm(x - goals, axis=1) <= env.radius
    return float(done.mean())


def reach_q_learning(env: PointReach, n_episodes: int, *, her: bool, batch: int = 16, epsilon: float = 0.3,
                     alpha: float = 1.0, gamma: float = 0.98, n_relabel: int = 4, sweeps: int = 4,
                     tiles: DisplacementTiles | None = None, rng=None,
                     callback: Callable | None = None) -> np.ndarray:
    """Train the tile-coded goal-conditioned Q-function on ``env``; returns the weights, shape (F, 25).

    ``n_episodes`` is rounded up to a whole number of batches; ``callback(episodes, w)``
    runs after every batch.  Raises ``FloatingPointError`` if the weights become NaN/inf or
    exceed :data:`~course_lib._checks.DIVERGENCE_LIMIT` in magnitude.

    Ranges: ``n_episodes, batch, sweeps >= 1``; ``n_relabel >= 0`` relabelled goals per
    transition when ``her`` (0 replays the episode's own goal only, as ``her=False``); the
    rates as in :func:`~course_lib.hindsight.her.check_rates`.
    """
    check_reach_env(env)
    n_episodes, batch, sweeps = (check_int(k, v) for k, v in
                                 (("n_episodes", n_episodes), ("batch", batch), ("sweeps", sweeps)))
    n_relabel = check_int("n_relabel", n_relabel, low=0)
    her = check_bool("her", her)
    check_rates(epsilon, alpha, gamma)
    if tiles is not None and not isinstance(tiles, DisplacementTiles):
        raise ArgumentTypeError(f"tiles must be a DisplacementTiles or None; got {type(tiles).__name__}")
    if callback is not None and not callable(callback):
        raise ArgumentTypeError(f"callback must be callable or None; got {callback!r}")
    g_rng = as_generator(rng)
    tiles = DisplacementTiles() if tiles is None else tiles
    A, T, F = len(ACTIONS), env.max_steps, tiles.n_features
    w = np.zeros((F, A))
    step_of = np.tile(np.arange(T), batch)                          # t of each flattened transition
    episode_of = np.repeat(np.arange(batch), T)
    for done_episodes in range(batch, n_episodes + batch, batch):
        # act: a batch of epsilon-greedy episodes (run to max_steps; success is judged in the replay)
        x = g_rng.uniform(-1, 1, (batch, 2))
        goal = g_rng.uniform(-1, 1, (batch, 2))
        xs, acts = [x], []
        for _ in range(T):
            greedy = _q(w, tiles, x, goal).argmax(axis=1)
            a = np.where(g_rng.random(batch) < epsilon, g_rng.integers(A, size=batch), greedy)
            x = point_reach_step(x, ACTIONS[a], env.max_speed)
            xs.append(x)
            acts.append(a)
        X, U = np.stack(xs, axis=1), np.stack(acts, axis=1)        # (batch, T+1, 2), (batch, T)
        s, s2, a = X[:, :-1].reshape(-1, 2), X[:, 1:].reshape(-1, 2), U.reshape(-1)
        goals = [np.repeat(goal, T, axis=0)]
        for _ in range(n_relabel if her else 0):                    # "future": a state achieved after t
            goals.append(X[episode_of, g_rng.integers(step_of, T) + 1])
        # keep the transitions up to the first arrival at their goal (the goal ends the episode)
        G = np.concatenate(goals)
        S, S2, Aa = np.tile(s, (len(goals), 1)), np.tile(s2, (len(goals), 1)), np.tile(a, len(goals))
        hit = (env.compute_reward(S2, G) == 0).reshape(len(goals), batch, T)
        before = np.cumsum(hit, axis=2) - hit == 0                  # no earlier arrival in that episode
        keep = before.reshape(-1) & (np.linalg.norm(S - G, axis=1) > env.radius)
        S, S2, Aa, G, reached = S[keep], S2[keep], Aa[keep], G[keep], hit.reshape(-1)[keep]
        f = tiles._index(G - S)
        idx = (f * A + Aa[:, None]).reshape(-1)                     # flat index of each touched weight
        count = np.bincount(idx, minlength=F * A).reshape(F, A)
        for _ in range(sweeps):
            target = np.where(reached, 0.0, -1.0 + gamma * _q(w, tiles, S2, G).max(axis=1))
            err = target - w[f, Aa[:, None]].sum(axis=1)
            total = np.bincount(idx, weights=np.repeat(err, tiles.n_tilings), minlength=F * A).reshape(F, A)
            w += alpha / tiles.n_tilings * total / np.maximum(count, 1)
        check_finite_state(w[None], step=done_episodes, learner="reach_q_learning", cause="reduce alpha")
        if callback is not None:
            callback(done_episodes, w)
    return w
