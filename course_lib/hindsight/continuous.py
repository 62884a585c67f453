r"""PCHID on the continuous :class:`~course_lib.envs.PointReach`: hindsight inverse dynamics by regression.

Everything is batched over episodes.  The HID model is linear in features of the
displacement :math:`d = g - x`, fitted by least squares to the actions taken (eq. 3 with
the squared error as printed); its policy clips the prediction to the action box.
TEST is the talk's: roll the current policy out for :math:`k-1` steps towards
:math:`m(s_{t+k})` and accept the pair as :math:`k`-step if it does not arrive.  Unlike the
grid world, ground truth is geometric: with box-bounded velocities the points reachable
in :math:`j` steps form a square of half-width :math:`j v_{\max}`, so the pair needs
:math:`j^* = \min\{j : \operatorname{dist}_2(g, \text{square}_j(x)) \le r\}` steps
(:func:`min_steps`), and TEST's mistakes can be counted.
"""
from __future__ import annotations

import numpy as np

from ..envs.point_reach import PointReach
from ..rng import as_generator

__all__ = ["random_episodes", "min_steps", "LinearHID", "rollout_steps", "k_step_test", "train_pchid"]


def random_episodes(env: PointReach, n_episodes: int, length: int, rng=None):
    """Uniformly random actions from uniformly random starts; positions (N, T+1, 2), actions (N, T, 2)."""
    if n_episodes < 1 or length < 1:
        raise ValueError(f"n_episodes and length must be >= 1; got {n_episodes}, {length}")
    g = as_generator(rng)
    actions = g.uniform(-1, 1, size=(n_episodes, length, 2))
    x = np.empty((n_episodes, length + 1, 2))
    x[:, 0] = g.uniform(-1, 1, size=(n_episodes, 2))
    for t in range(length):
        x[:, t + 1] = np.clip(x[:, t] + env.max_speed * actions[:, t], -1, 1)
    return x, actions


def min_steps(env: PointReach, x, g) -> np.ndarray:
    """Fewest steps from ``x`` to within ``radius`` of ``g`` (box-bounded velocity, inside the arena); shape (M,)."""
    x, g = np.asarray(x, float), np.asarray(g, float)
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
    """Least-squares HID model :math:`u = W^T\\psi(g - x)`, :math:`\\psi(d) = (d, 1)`, clipped to the box."""

    def __init__(self):
        self.W = np.zeros((3, 2))

    @staticmethod
    def features(x, g):
        d = np.asarray(g, float) - np.asarray(x, float)
        return np.column_stack([d, np.ones(len(d))])

    def fit(self, x, g, u):
        F = self.features(x, g)
        self.W, *_ = np.linalg.lstsq(F, np.asarray(u, float), rcond=None)
        return self

    def policy(self, x, g):
        return np.clip(self.features(x, g) @ self.W, -1, 1)


def rollout_steps(env: PointReach, policy, x, g, max_steps: int) -> np.ndarray:
    """Steps the policy needs to get within ``radius`` of ``g`` (``inf`` if not within ``max_steps``); shape (M,)."""
    x = np.array(x, dtype=float, copy=True)
    g = np.asarray(g, float)
    steps = np.where(np.linalg.norm(x - g, axis=1) <= env.radius, 0.0, np.inf)
    for k in range(1, max_steps + 1):
        active = np.isinf(steps)
        if not active.any():
            break
        x[active] = np.clip(x[active] + env.max_speed * policy(x[active], g[active]), -1, 1)
        arrived = active & (np.linalg.norm(x - g, axis=1) <= env.radius)
        steps[arrived] = k
    return steps


def k_step_test(env: PointReach, policy, x, g, k: int) -> np.ndarray:
    """TEST: True where the policy does not get within ``radius`` of ``g`` in ``k - 1`` steps."""
    if k < 1:
        raise ValueError(f"k must be >= 1; got {k}")
    if k == 1:
        return np.linalg.norm(np.asarray(x) - np.asarray(g), axis=1) > env.radius
    return ~np.isfinite(rollout_steps(env, policy, x, g, k - 1))


def train_pchid(env: PointReach, positions, actions, K: int, *, callback=None):
    """PCHID with :class:`LinearHID`: for k = 1..K keep TEST-accepted k-step pairs, refit on all kept pairs."""
    if K < 1:
        raise ValueError(f"K must be >= 1; got {K}")
    model, data, accepted = LinearHID(), [], {}
    T = actions.shape[1]
    for k in range(1, K + 1):
        x, g, u = positions[:, :-k].reshape(-1, 2), positions[:, k:].reshape(-1, 2), actions[:, : T - k + 1].reshape(-1, 2)
        keep = k_step_test(env, model.policy, x, g, k) if k > 1 else np.linalg.norm(x - g, axis=1) > env.radius
        accepted[k] = (x[keep], g[keep], u[keep])
        data.append(accepted[k])
        model.fit(*(np.concatenate(c) for c in zip(*data)))
        if callback is not None:
            callback(k, model, accepted[k])
    return model, accepted
