"""Compiled (numba) twin of :meth:`MountainCarBatch.step`'s arithmetic.

Why it exists: ``benchmarks/bench_mountain_car.py`` profiles the NumPy step at 100 cars at
~12 us for :func:`~course_lib.envs.mountain_car.mountain_car_step` alone — about ten
ufunc calls of ~1 us overhead each on 100 numbers — against ~13 us for one step of
Gymnasium's single ``MountainCar-v0``, so NumPy cannot reach the 100x target there.  This
kernel does eqs. (6.6)-(6.7), the episode clock and the rewards in one pass;
``tests/test_envs_batched.py`` checks it against the NumPy reference step by step.
"""
from __future__ import annotations

import math

from numba import njit

from .mountain_car import GRAVITY, P_MAX, P_MIN, THRUST, V_MAX

__all__ = ["step_kernel"]


@njit(cache=True)
def step_kernel(p, v, t, actions, thrusts, max_steps, final_obs, reward, terminated, truncated, episode_length):
    """Step every car in place; returns the number of finished episodes, or -1 for an action out of range.

    ``p``, ``v`` (N,) float; ``t`` (N,) int; ``actions`` (N,) int; ``thrusts`` (A,); the
    remaining arguments are (N, 2) / (N,) output buffers.
    """
    n, n_act = p.shape[0], thrusts.shape[0]
    for i in range(n):
        if actions[i] < 0 or actions[i] >= n_act:
            return -1
    done = 0
    for i in range(n):
        vi = min(max(v[i] + THRUST * thrusts[actions[i]] - GRAVITY * math.cos(3.0 * p[i]), -V_MAX), V_MAX)  # (6.6)
        p_raw = p[i] + vi
        pi = min(max(p_raw, P_MIN), P_MAX)                                                          # (6.7)
        if p_raw <= P_MIN:
            vi = 0.0
        p[i], v[i] = pi, vi
        t[i] += 1
        term = p_raw >= P_MAX
        trunc = (not term) and t[i] >= max_steps
        terminated[i], truncated[i] = term, trunc
        reward[i] = 1.0 if term else -1.0
        final_obs[i, 0], final_obs[i, 1] = pi, vi
        episode_length[i] = t[i] if (term or trunc) else 0
        done += term or trunc
    return done
