r"""PCHID on the continuous :class:`~course_lib.envs.PointReach`: hindsight inverse dynamics by regression.

Used by chapter 10 (and by :func:`course_lib.hindsight.pehid.pehid_reach`, chapter 11).
Everything is batched over episodes and steps through the environment's own physics,
:func:`~course_lib.envs.point_reach.point_reach_step`.  The HID model is linear in features of the
displacement :math:`d = g - x`, fitted by least squares to the actions taken (eq. 3 with
the squared error as printed); its policy clips the prediction to the action box.
TEST is the talk's: roll the current policy out for :math:`k-1` steps towards
:math:`m(s_{t+k})` and accept the pair as :math:`k`-step if it does not arrive.  Unlike the
grid world, ground truth is geometric: with box-bounded velocities the points reachable
in :math:`j` steps form a square of half-width :math:`j v_{\max}`, so the pair needs
:math:`j^* = \min\{j : \operatorname{dist}_2(g, \text{square}_j(x)) \le r\}` steps
(:func:`min_steps`), and TEST's mistakes can be counted.

==================  =============  ==============================================
array               shape          meaning
==================  =============  ==============================================
``positions``       (N, T+1, 2)    episodes' positions in the arena :math:`[-1, 1]^2`
``actions``         (N, T, 2)      velocity commands taken, in :math:`[-1, 1]^2`
``x, g``            (M, 2)         batches of position–goal pairs
==================  =============  ==============================================
"""
from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .._checks import ArgumentTypeError, check_array, check_int
from ..envs.point_reach import PointReach, point_reach_step
from ..rng import as_generator

__all__ = ["check_reach_env", "check_pairs", "random_episodes", "min_steps", "LinearHID", "rollout_steps",
           "k_step_test", "train_pchid"]

Policy = Callable[[np.ndarray, np.ndarray], np.ndarray]


def check_reach_env(env) -> PointReach:
    """``env`` if it is a :class:`~course_lib.envs.PointReach`, else ``ArgumentTypeError`` naming it."""
    if not isinstance(env, PointReach):
        raise ArgumentTypeError(f"env must be a PointReach; got {type(env).__name__}")
    return env


def check_pairs(x, g, *, names=("x", "g"), arena=(True, False), min_pairs: int = 0):
    """Position–goal pairs as float arrays of shape (M, 2), finite, with the same M.

    ``arena[i]`` requires the i-th array to lie in :math:`[-1, 1]^2`; ``min_pairs`` is the
    fewest pairs accepted (1 where a mean over them is taken).
    """
    min_pairs = check_int("min_pairs", min_pairs, low=0)
    out = []
    for name, p, inside in zip(names, (x, g), arena):
        p = check_array(name, p, shape=(None, 2))
        if inside and p.size and np.abs(p).max() > 1:
            raise ValueError(f"{name} must lie in the arena [-1, 1]^2; "
                             f"got a coordinate {np.abs(p).max():.3g}")
        out.append(p)
    if len(out[0]) != len(out[1]):
        raise ValueError(f"{names[1]} must have as many rows as {names[0]} ({len(out[0])}); "
                         f"got {len(out[1])}")
    if len(out[0]) < min_pairs:
        raise ValueError(f"{names[0]} must hold at least {min_pairs} pair(s); got {len(out[0])}")
    return out


def _check_policy(policy) -> Policy:
    if not callable(policy):
        raise ArgumentTypeError(f"policy must be a callable policy(x, g) -> actions (M, 2); got {policy!r}")
    return policy


def _act(policy: Policy, x: np.ndarray, g: np.ndarray) -> np.ndarray:
    """The policy's actions, checked: shape (M, 2) and finite (the env clips them to the box)."""
    u = np.asarray(policy(x, g))
    if u.shape != x.shape or not np.issubdtype(u.dtype, np.number) or not np.isfinite(u).all():
        raise ValueError(f"policy must return finite actions of shape {x.shape}; "
                         f"got {u.dtype} shape {u.shape}")
    return u


def random_episodes(env: PointReach, n_episodes: int, length: int, rng=None) -> tuple[np.ndarray, np.ndarray]:
    """Uniformly random actions from uniformly random starts, stepped by :func:`point_reach_step`.

    Returns
    -------
    positions : ndarray, shape (n_episodes, length + 1, 2)
    actions : ndarray, shape (n_episodes, length, 2)
    """
    check_reach_env(env)
    n_episodes, length = check_int("n_episodes", n_episodes), check_int("length", length)
    g = as_generator(rng)
    actions = g.uniform(-1, 1, size=(n_episodes, length, 2))
    x = np.empty((n_episodes, length + 1, 2))
    x[:, 0] = g.uniform(-1, 1, size=(n_episodes, 2))
    for t in range(length):
        x[:, t + 1] = point_reach_step(x[:, t], actions[:, t], env.max_speed)
    return x, actions


def min_steps(env: PointReach, x, g) -> np.ndarray:
    """Fewest steps from ``x`` to within ``radius`` of ``g`` (box-bounded velocity); int shape (M,).

    Both ``x`` and ``g`` (shape (M, 2)) must lie in the arena :math:`[-1, 1]^2`, where every
    goal is reachable.
    """
    check_reach_env(env)
    x, g = check_pairs(x, g, arena=(True, True))
    j = np.zeros(len(x), dtype=np.int64)
    todo = np.linalg.norm(x - g, axis=1) > env.radius
    k = 0
    while todo.any():
        k += 1
        half = k * env.max_speed
        nearest = np.clip(g[todo], x[todo] - half, x[todo] + half)        # closest point of the square to g
        done = np.linalg.norm(nearest - g[todo], axis=1) <= env.radius
        idx = np.flatnonzero(todo)
        j[idx[done]] = k
        todo[idx[done]] = False
    return j


class LinearHID:
    """Least-squares HID model :math:`u = W^T\\psi(g - x)`, :math:`\\psi(d) = (d, 1)`, clipped to the box.

    ``W`` has shape (3, 2) and starts at 0 (the standing policy).
    """

    def __init__(self) -> None:
        self.W = np.zeros((3, 2))

    @staticmethod
    def features(x, g) -> np.ndarray:
        """:math:`\\psi(g - x) = (g - x, 1)`: shapes (M, 2), (M, 2) -> (M, 3)."""
        x, g = check_pairs(x, g, arena=(False, False))
        d = g - x
        return np.column_stack([d, np.ones(len(d))])

    def fit(self, x, g, u) -> LinearHID:
        """Least squares of the actions ``u`` (M, 2) on the features of the pairs (at least one)."""
        F = self.features(*check_pairs(x, g, arena=(False, False), min_pairs=1))
        u = check_array("u", u, shape=(len(F), 2))
        self.W, *_ = np.linalg.lstsq(F, u, rcond=None)
        return self

    def policy(self, x, g) -> np.ndarray:
        """Actions ``clip(W^T psi(g - x), -1, 1)``, shape (M, 2)."""
        return np.clip(self.features(x, g) @ self.W, -1, 1)


def rollout_steps(env: PointReach, policy: Policy, x, g, max_steps: int) -> np.ndarray:
    """Steps ``policy(x, g) -> u`` needs to get within ``radius`` of ``g`` (``inf`` if not in ``max_steps``).

    Each step is :func:`~course_lib.envs.point_reach.point_reach_step`, so an action outside the
    box is clipped to it as the environment does.  (Before the physics moved to ``envs/``
    this routine added ``max_speed * u`` unclipped: a policy returning, e.g., ``10 (g - x)``
    moved up to ten times faster than ``max_speed`` and beat :func:`min_steps`.  The book's
    policies already clip, so no printed number changed.)

    ``max_steps >= 0``; with 0 only the tasks that start within ``radius`` are solved (in 0 steps).

    Returns
    -------
    ndarray of float, shape (M,)
    """
    check_reach_env(env)
    _check_policy(policy)
    x, g = check_pairs(x, g, arena=(True, False))
    max_steps = check_int("max_steps", max_steps, low=0)
    x = x.copy()
    steps = np.where(np.linalg.norm(x - g, axis=1) <= env.radius, 0.0, np.inf)
    for k in range(1, max_steps + 1):
        active = np.isinf(steps)
        if not active.any():
            break
        x[active] = point_reach_step(x[active], _act(policy, x[active], g[active]), env.max_speed)
        arrived = active & (np.linalg.norm(x - g, axis=1) <= env.radius)
        steps[arrived] = k
    return steps


def k_step_test(env: PointReach, policy: Policy | None, x, g, k: int) -> np.ndarray:
    """TEST: True where the policy does not get within ``radius`` of ``g`` in ``k - 1`` steps; bool (M,).

    ``policy`` is not called (and may be ``None``) when ``k = 1``.
    """
    check_reach_env(env)
    k = check_int("k", k)
    if k == 1:
        x, g = check_pairs(x, g, arena=(True, False))
        return np.linalg.norm(x - g, axis=1) > env.radius
    return ~np.isfinite(rollout_steps(env, policy, x, g, k - 1))


def train_pchid(env: PointReach, positions, actions, K: int, *,
                callback: Callable | None = None) -> tuple[LinearHID, dict]:
    """PCHID with :class:`LinearHID`: for k = 1..K keep TEST-accepted k-step pairs, refit on all kept pairs.

    Parameters
    ----------
    env : PointReach
    positions, actions : ndarray, shapes (N, T+1, 2) and (N, T, 2)
        Experience in the arena (e.g. from :func:`random_episodes`), actions in the box.
    K : int
        Largest number of steps of a hindsight pair, ``1 <= K <= T``.
    callback : callable, optional
        ``callback(k, model, (x, g, u))`` after each k, with the pairs accepted at k.

    Returns
    -------
    model : LinearHID
    accepted : dict
        ``{k: (x, g, u)}``, the pairs TEST accepted at each k.
    """
    check_reach_env(env)
    positions = check_array("positions", positions, shape=(None, None, 2))
    actions = check_array("actions", actions, shape=(len(positions), positions.shape[1] - 1, 2))
    for name, a in (("positions", positions), ("actions", actions)):
        if a.size and np.abs(a).max() > 1:
            raise ValueError(f"{name} must lie in [-1, 1]^2; got a coordinate {np.abs(a).max():.3g}")
    T = actions.shape[1]
    K = check_int("K", K, high=max(T, 1))
    if callback is not None and not callable(callback):
        raise ArgumentTypeError(f"callback must be callable or None; got {callback!r}")
    model, data, accepted = LinearHID(), [], {}
    for k in range(1, K + 1):
        x, g = positions[:, :-k].reshape(-1, 2), positions[:, k:].reshape(-1, 2)
        u = actions[:, : T - k + 1].reshape(-1, 2)
        keep = (k_step_test(env, model.policy, x, g, k) if k > 1
                else np.linalg.norm(x - g, axis=1) > env.radius)
        accepted[k] = (x[keep], g[keep], u[keep])
        data.append(accepted[k])
        model.fit(*(np.concatenate(c) for c in zip(*data)))
        if callback is not None:
            callback(k, model, accepted[k])
    return model, accepted
