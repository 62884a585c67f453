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

**Interface** (as every body in :mod:`course_lib.robotics`): :class:`HoverModel` holds parameters
and no state; ``sample_starts(n, rng)`` and the pure ``step(x, u, noise)`` act on a batch, and
``returns`` rolls out fixed scenarios (starts and noise), the interface
:mod:`course_lib.hybrid.pegasus` needs.  Used by chapter 7 and ``tests/test_hybrid_pegasus.py``.
"""
from __future__ import annotations

import numpy as np

from .._checks import check_array, check_int, check_real
from ..rng import as_generator

__all__ = ["HoverModel"]


class HoverModel:
    """Batched hover simulator; ``returns(theta, starts, noise, gamma)`` is deterministic given the noise.

    Parameters
    ----------
    dt, g : float
        Time step (s) and gravity (m/s^2), > 0.
    drag : float
        Linear drag ``c`` (1/s), >= 0.
    attitude_lag : float
        Attitude time constant ``T_a`` (s), > 0.
    gust : float
        Gust standard deviation per unit noise, >= 0.
    start_spread : float
        Start positions are uniform in ``[-start_spread, start_spread]^3``, >= 0.
    """

    state_dim, noise_dim, n_weights = 8, 3, 8

    def __init__(self, *, dt: float = 0.1, g: float = 9.81, drag: float = 0.3, attitude_lag: float = 0.3,
                 gust: float = 1.0, start_spread: float = 1.0):
        self.dt = check_real("dt", dt, low=0.0, low_open=True)
        self.g = check_real("g", g, low=0.0, low_open=True)
        self.drag = check_real("drag", drag, low=0.0)
        self.lag = check_real("attitude_lag", attitude_lag, low=0.0, low_open=True)
        self.gust = check_real("gust", gust, low=0.0)
        self.spread = check_real("start_spread", start_spread, low=0.0)

    def sample_starts(self, n: int, rng=None) -> np.ndarray:
        """``n`` start states (n, 8): position uniform in the start box, at rest and level."""
        n = check_int("n", n)
        x = np.zeros((n, self.state_dim))
        x[:, :3] = as_generator(rng).uniform(-self.spread, self.spread, (n, 3))
        return x

    def _theta(self, theta) -> np.ndarray:
        return check_array("theta", theta, (self.n_weights,))

    def _states(self, name, x) -> np.ndarray:
        return check_array(name, x, (None, self.state_dim))

    def controls(self, theta, x) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The saturated commands ``(u_pitch, u_roll, u_col)``, each (N,), of ``theta`` (8,) at ``x`` (N, 8)."""
        return self._controls(self._theta(theta), self._states("x", x))

    def _controls(self, w, x):
        px, py, pz, vx, vy, vz, pitch, roll = x.T
        u_pitch = -0.3 * np.tanh(w[0] * px + w[1] * vx + w[2] * pitch)
        u_roll = 0.3 * np.tanh(w[3] * py + w[4] * vy + w[5] * roll)
        u_col = -3.0 * np.tanh(w[6] * pz + w[7] * vz)
        return u_pitch, u_roll, u_col

    def step(self, x, u, noise) -> np.ndarray:
        """One explicit-Euler step of a batch (pure): states (N, 8), commands ``(u_pitch, u_roll, u_col)``
        each (N,), unit gust noise (N, 3) -> next states (N, 8)."""
        x = self._states("x", x)
        if not isinstance(u, (tuple, list)) or len(u) != 3:
            raise ValueError(f"u must be a tuple (u_pitch, u_roll, u_col) of arrays of shape ({len(x)},); "
                             f"got {u!r}")
        u = tuple(check_array(f"u[{k}]", c, (len(x),)) for k, c in enumerate(u))
        return self._step(x, u, check_array("noise", noise, (len(x), self.noise_dim)))

    def _step(self, x, u, noise):
        u_pitch, u_roll, u_col = u
        px, py, pz, vx, vy, vz, pitch, roll = x.T
        wx, wy, wz = (self.gust * noise).T
        acc = np.stack([self.g * pitch - self.drag * vx + wx, -self.g * roll - self.drag * vy + wy,
                        u_col - self.drag * vz + wz], axis=1)
        vel = np.stack([vx, vy, vz], axis=1)
        att = np.stack([pitch, roll], axis=1)
        att_dot = (np.stack([u_pitch, u_roll], axis=1) - att) / self.lag
        return np.concatenate([x[:, :3] + self.dt * vel, vel + self.dt * acc, att + self.dt * att_dot], axis=1)

    def returns(self, theta, starts, noise, gamma: float = 1.0) -> np.ndarray:
        """Discounted returns of ``theta`` (8,) from each start (n, 8) under its noise (n, T, 3), shape (n,).

        ``gamma`` in [0, 1].
        """
        w = self._theta(theta)
        x = np.array(self._states("starts", starts), dtype=float)
        noise = check_array("noise", noise, (len(x), None, self.noise_dim))
        gamma = check_real("gamma", gamma, low=0.0, high=1.0)
        total = np.zeros(len(x))
        for t in range(noise.shape[1]):
            x = self._step(x, self._controls(w, x), noise[:, t])
            total += gamma ** t * -(x[:, :3] ** 2).sum(axis=1)
        return total

    def trajectory(self, theta, start, noise) -> np.ndarray:
        """Positions (T+1, 3) of one flight from ``start`` (8,) under ``noise`` (T, 3)."""
        w = self._theta(theta)
        x = check_array("start", start, (self.state_dim,))[None]
        noise = check_array("noise", noise, (None, self.noise_dim))
        out = [x[0, :3].copy()]
        for t in range(noise.shape[0]):
            x = self._step(x, self._controls(w, x), noise[None, t])
            out.append(x[0, :3].copy())
        return np.array(out)
