r"""A stochastic hovering model for Bagnell & Schneider's PEGASUS helicopter study (thesis section 4.1).

Not their helicopter: a deliberately small model with the structure that makes hovering
hard — position is controlled only through attitude, attitude responds with a lag, and
gusts push the craft around.  State (8): position error :math:`(x, y, z)`, velocity
:math:`(v_x, v_y, v_z)`, pitch and roll angles :math:`(\vartheta, \varphi)`.  With time step
:math:`\Delta t = 0.1` s, gravity :math:`g`, drag :math:`c`, attitude time constant :math:`T_a`:

.. math::
    \dot v_x = g\vartheta - c v_x + w_x,\quad \dot v_y = -g\varphi - c v_y + w_y,\quad
    \dot v_z = u_{col} - c v_z + w_z,\quad
    \dot\vartheta = (u_{pitch} - \vartheta)/T_a,\quad \dot\varphi = (u_{roll} - \varphi)/T_a,

integrated by explicit Euler, with gusts :math:`w \sim N(0, \sigma_w^2 I)` per step (the
scenario noise).  Commands are saturated: :math:`|u_{pitch}|, |u_{roll}| \le 0.3` rad,
:math:`|u_{col}| \le 3` m/s².  Reward per step: :math:`-(x^2 + y^2 + z^2)`, the translational
deviation.

The controller has 8 weights (the study's network had 10):
:math:`u_{pitch} = -0.3\tanh(w_0x + w_1v_x + w_2\vartheta)`, :math:`u_{roll} = 0.3\tanh(w_3y + w_4v_y + w_5\varphi)`,
:math:`u_{col} = -3\tanh(w_6z + w_7v_z)`.
"""
from __future__ import annotations

import numpy as np

__all__ = ["HoverModel"]


class HoverModel:
    """Batched hover simulator; ``returns(theta, starts, noise, gamma)`` is deterministic given the noise."""

    state_dim, noise_dim, n_weights = 8, 3, 8

    def __init__(self, *, dt=0.1, g=9.81, drag=0.3, attitude_lag=0.3, gust=1.0, start_spread=1.0):
        self.dt, self.g, self.drag, self.lag, self.gust, self.spread = dt, g, drag, attitude_lag, gust, start_spread

    def sample_starts(self, n, rng):
        x = np.zeros((n, self.state_dim))
        x[:, :3] = rng.uniform(-self.spread, self.spread, (n, 3))
        return x

    def controls(self, theta, x):
        w = np.asarray(theta, dtype=float)
        if w.shape != (self.n_weights,):
            raise ValueError(f"theta must have shape ({self.n_weights},); got {w.shape}")
        px, py, pz, vx, vy, vz, pitch, roll = x.T
        u_pitch = -0.3 * np.tanh(w[0] * px + w[1] * vx + w[2] * pitch)
        u_roll = 0.3 * np.tanh(w[3] * py + w[4] * vy + w[5] * roll)
        u_col = -3.0 * np.tanh(w[6] * pz + w[7] * vz)
        return u_pitch, u_roll, u_col

    def step(self, x, u, noise):
        u_pitch, u_roll, u_col = u
        px, py, pz, vx, vy, vz, pitch, roll = x.T
        wx, wy, wz = (self.gust * noise).T
        acc = np.stack([self.g * pitch - self.drag * vx + wx, -self.g * roll - self.drag * vy + wy,
                        u_col - self.drag * vz + wz], axis=1)
        vel = np.stack([vx, vy, vz], axis=1)
        att = np.stack([pitch, roll], axis=1)
        att_dot = (np.stack([u_pitch, u_roll], axis=1) - att) / self.lag
        return np.concatenate([x[:, :3] + self.dt * vel, vel + self.dt * acc, att + self.dt * att_dot], axis=1)

    def returns(self, theta, starts, noise, gamma=1.0):
        """Discounted returns of ``theta`` from each start under its noise sequence, shape (n,)."""
        x = np.array(starts, dtype=float)
        total = np.zeros(len(x))
        for t in range(noise.shape[1]):
            x = self.step(x, self.controls(theta, x), noise[:, t])
            total += gamma ** t * -(x[:, :3] ** 2).sum(axis=1)
        return total

    def trajectory(self, theta, start, noise):
        """Positions (T+1, 3) of one flight."""
        x = np.array(start, dtype=float)[None]
        out = [x[0, :3].copy()]
        for t in range(noise.shape[0]):
            x = self.step(x, self.controls(theta, x), noise[None, t])
            out.append(x[0, :3].copy())
        return np.array(out)
