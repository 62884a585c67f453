r"""Compiled (numba) twin of :func:`course_lib.experiments.uris.episode_numpy`.

Line for line the same arithmetic as the reference — (6.3)-(6.4) with semi-implicit Euler
substeps (the velocities by explicit Euler, then the pose with the updated velocities and the
substep's starting heading, as :meth:`course_lib.envs.uris.URISBatch.step`),
the observation, the 4-3-4 network's forward pass (5.3), the back-propagated score
(5.4)-(5.6), the trace (5.2) and the update (5.7) — written per run and per scalar so
that numba compiles it to a loop without temporary arrays.  Runs are independent, so
the run loop is the outer one.  ``tests/test_experiments_uris.py`` checks it against the
reference on the same random numbers.

One deliberate difference: trace components smaller than ``TINY`` = 1e-280 are set to 0.
A saturated soft-max unit's trace decays like :math:`\beta^t` into the subnormal range
(after ~10^3 episodes at :math:`\beta = 0.999`), where every floating-point operation is
many times slower — measured: the cost per run-step doubles.  Such a component changes no
weight (``alpha * r * z`` is far below half an ulp of any weight larger than ~1e-260), so
the weights and rewards are the same either way.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..envs.uris import DT, EPISODE_STEPS, RADIUS

__all__ = ["episode_numba", "episode_kernel"]

TWO_PI = 2.0 * math.pi
TINY = 1e-280


@njit(cache=True)
def _wrap(a):
    return (a + math.pi) % TWO_PI - math.pi


@njit(cache=True)
def _flush(v):
    """``v``, or 0 if ``|v| < TINY`` (see the module docstring)."""
    return 0.0 if abs(v) < TINY else v


@njit(cache=True)
def _trace_and_update(W, b, zW, zb, delta, x, beta, step):
    """One layer's (5.2) and (5.7): its score is ``delta`` (outer) ``x`` for ``W`` and ``delta`` for ``b``."""
    for j in range(W.shape[0]):
        for i in range(W.shape[1]):
            zW[j, i] = _flush(beta * zW[j, i] + delta[j] * x[i])
            W[j, i] = W[j, i] + step * zW[j, i]
        zb[j] = _flush(beta * zb[j] + delta[j])
        b[j] = b[j] + step * zb[j]


@njit(cache=True)
def episode_kernel(W1, b1, W2, b2, zW1, zb1, zW2, zb2, pose, vel, target, prev, uniforms, forces, dyn,
                   alpha, beta, offset, substeps, total):
    """One episode for every run, in place.  Shapes: ``W1`` (R, H, I), ``b1`` (R, H),
    ``W2`` (R, O, H), ``b2`` (R, O) and traces alike; ``pose`` (R, 3), ``vel`` (R, 2),
    ``target`` (R, 2), ``prev`` (R, 2) = (distance, heading error) before the last step,
    ``uniforms`` (T, R), ``forces`` (O, 2), ``dyn`` (2, 4) = rows (alpha, beta, gamma, delta)
    of surge and yaw, ``offset`` is added to the reward in (5.7) only, ``total`` (R,) receives
    the episode's (task) reward."""
    R, H, I = W1.shape
    O = W2.shape[1]
    T = uniforms.shape[0]
    h_sub = DT / substeps
    y = np.empty(I)
    h = np.empty(H)
    o = np.empty(O)
    p = np.empty(O)
    e = np.empty(O)
    dh = np.empty(H)
    for r in range(R):
        x, yy, psi = pose[r, 0], pose[r, 1], pose[r, 2]
        vx, vpsi = vel[r, 0], vel[r, 1]
        tx, ty = target[r, 0], target[r, 1]
        pd, pe = prev[r, 0], prev[r, 1]
        acc = 0.0
        for t in range(T):
            # observation: distance, heading error, their one-step differences
            dx, dy = tx - x, ty - yy
            dist = math.sqrt(dx * dx + dy * dy)
            err = _wrap(math.atan2(dy, dx) - psi)
            y[0], y[1], y[2], y[3] = dist, err, (dist - pd) / DT, _wrap(err - pe) / DT
            # forward pass (5.3)
            for j in range(H):
                s = b1[r, j]
                for i in range(I):
                    s += W1[r, j, i] * y[i]
                h[j] = math.tanh(s)
            m = -np.inf
            for k in range(O):
                s = b2[r, k]
                for j in range(H):
                    s += W2[r, k, j] * h[j]
                o[k] = s
                m = max(m, s)
            norm = 0.0
            for k in range(O):
                p[k] = math.exp(o[k] - m)
                norm += p[k]
            u = 0
            cum = 0.0
            for k in range(O):
                p[k] /= norm
            for k in range(O):
                cum += p[k]
                if cum <= uniforms[t, r]:
                    u += 1
            u = min(u, O - 1)
            # soft-max error (5.4)-(5.5) and hidden local gradients (5.6)
            for k in range(O):
                e[k] = (1.0 if k == u else 0.0) - p[k]
            for j in range(H):
                s = 0.0
                for k in range(O):
                    s += e[k] * W2[r, k, j]
                dh[j] = (1.0 - h[j] * h[j]) * s
            # the vehicle: (6.3)-(6.4), semi-implicit Euler substeps (velocities first, then the
            # pose with the new velocities and the substep's starting heading psi)
            pd, pe = dist, err
            fx, fpsi = forces[u, 0], forces[u, 1]
            for _ in range(substeps):
                ax = dyn[0, 0] * vx + dyn[0, 1] * vx * abs(vx) + dyn[0, 2] * fx + dyn[0, 3]
                ay = dyn[1, 0] * vpsi + dyn[1, 1] * vpsi * abs(vpsi) + dyn[1, 2] * fpsi + dyn[1, 3]
                vx = vx + h_sub * ax
                vpsi = vpsi + h_sub * ay
                x, yy, psi = x + h_sub * (vx * math.cos(psi)), yy + h_sub * (vx * math.sin(psi)), psi + h_sub * vpsi
            psi = _wrap(psi)
            dx, dy = tx - x, ty - yy
            reward = 0.0 if math.sqrt(dx * dx + dy * dy) <= RADIUS else -1.0
            acc += reward
            # trace (5.2) and update (5.7)
            step = alpha * (reward + offset)
            _trace_and_update(W1[r], b1[r], zW1[r], zb1[r], dh, y, beta, step)          # hidden layer
            _trace_and_update(W2[r], b2[r], zW2[r], zb2[r], e, h, beta, step)           # output layer
        pose[r, 0], pose[r, 1], pose[r, 2] = x, yy, psi
        vel[r, 0], vel[r, 1] = vx, vpsi
        prev[r, 0], prev[r, 1] = pd, pe
        total[r] = acc


def episode_numba(net, z: dict, batch, uniforms, *, alpha: float, beta: float, offset: float = 0.0
                  ) -> np.ndarray:
    """Drop-in replacement for :func:`~course_lib.experiments.uris.episode_numpy` (same arguments and result).

    The arguments are checked by :func:`~course_lib.experiments.uris.check_episode_args`; the
    batch's state (pose, velocities, ``previous``, ``t``) advances by one whole episode.
    """
    from .uris import check_episode_args, check_weights

    net, z, batch, uniforms, alpha, beta, offset = check_episode_args(net, z, batch, uniforms, alpha, beta,
                                                                      offset)
    uniforms = np.ascontiguousarray(uniforms, dtype=float)
    P = net.params
    dyn = np.array([[batch.p[d][c] for c in ("alpha", "beta", "gamma", "delta")] for d in ("surge", "yaw")])
    prev = np.column_stack(batch.previous)
    total = np.empty(batch.num_envs)
    episode_kernel(P["W1"], P["b1"], P["W2"], P["b2"], z["W1"], z["b1"], z["W2"], z["b2"], batch.pose, batch.vel,
                   batch.target, prev, uniforms, batch.forces, dyn, alpha, beta, offset, batch.substeps, total)
    batch.previous = (prev[:, 0].copy(), prev[:, 1].copy())
    batch.t += EPISODE_STEPS
    check_weights(net, EPISODE_STEPS)
    return total
