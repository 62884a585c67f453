r"""Rosenstein & Barto's weightlifter: simple random search over PD gains (thesis section 4.2).

**The body.**  Three joints in a vertical plane carry links of length 1 with point masses
:math:`m_i` at their ends (the last includes the payload).  Ignoring the inertial
coupling between joints (a simplification, stated), joint :math:`i` obeys

.. math:: I_i\ddot q_i = \tau_i - G_i(q) - b\dot q_i,\qquad
          G_i(q) = g\sum_{j\ge i} m_j \sum_{k=i}^{j}\cos\Big(\sum_{l\le k} q_l\Big),\qquad |\tau_i| \le \tau_{\max,i},

:math:`G_i` being the gravity torque of everything beyond joint :math:`i`.  The lift starts
hanging down (:math:`q = (-\pi/2, 0, 0)`) and must end upright (:math:`q = (\pi/2, 0, 0)`) and
still, within ``T`` seconds; torque limits make a direct lift impossible for the weak
joints, so the gains must sequence the motion.

**The controller.**  Two PD controllers with gravity compensation,
:math:`\tau = G(q) + K_p(q^{goal} - q) - K_d\dot q` clipped to the torque limits, one for each half
of the trial (towards a via-point, then the target), each with per-joint gains
:math:`(K_p, K_d)`: 12 parameters (the original had 24).

**The cost** (to minimise): the torque accumulated over the trial, :math:`\int\sum_i|\tau_i|dt`,
as in the study, plus :math:`100\times` the squared final error in position and velocity.

**Simple random search** (:func:`simple_random_search`): perturb the current point by
:math:`N(0, \sigma^2 I)` (``sigma`` is the standard deviation; the thesis's section 4.2 says
"a variance equal to a search size sigma"); keep the best point found; with probability :math:`\beta` continue from
the new point, otherwise from the best one; decay :math:`\sigma \leftarrow \max(\gamma\sigma, \sigma_{min})`.

**Interface** (as every body in :mod:`course_lib.robotics`): :class:`Weightlifter` holds parameters
and no state; ``step(q, dq, tau)`` is the pure (semi-implicit Euler) step of a batch that
``simulate`` repeats.  Used by chapter 7.
"""
from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .._checks import check_array, check_int, check_real
from ..rng import as_generator

__all__ = ["Weightlifter", "simple_random_search"]


def _positive3(name, x):
    x = check_array(name, x, (3,))
    if not (x > 0).all():
        raise ValueError(f"{name} must have 3 positive entries; got {x}")
    return x


class Weightlifter:
    """Three-joint lift; ``cost(params)`` for one parameter vector or a batch (B, 12).

    Parameters
    ----------
    masses, inertia, torque_limits : array_like, shape (3,)
        Point masses (kg), joint inertias (kg m^2) and torque limits (N m), all > 0.
    damping : float
        Joint damping ``b``, >= 0.
    g : float
        Gravity, > 0.
    T, dt : float
        Trial length and time step (s), > 0, with at least 2 steps.
    via : array_like, shape (3,)
        The first half's goal posture (rad).
    """

    n_params = 12

    def __init__(self, *, masses=(1.0, 1.0, 2.0), inertia=(6.0, 3.0, 2.0), torque_limits=(100.0, 55.0, 25.0),
                 damping: float = 1.0, g: float = 9.81, T: float = 4.0, dt: float = 0.02, via=(0.3, 1.0, -1.0)):
        self.m, self.I = _positive3("masses", masses), _positive3("inertia", inertia)
        self.M = np.flip(np.cumsum(np.flip(self.m)))              # mass beyond each link
        self.tau_max = _positive3("torque_limits", torque_limits)
        self.b = check_real("damping", damping, low=0.0)
        self.g = check_real("g", g, low=0.0, low_open=True)
        self.T = check_real("T", T, low=0.0, low_open=True)
        self.dt = check_real("dt", dt, low=0.0, low_open=True)
        if int(round(self.T / self.dt)) < 2:
            raise ValueError(f"T / dt must be at least 2 steps; got T = {T}, dt = {dt}")
        self.start = np.array([-np.pi / 2, 0.0, 0.0])
        self.target = np.array([np.pi / 2, 0.0, 0.0])
        self.via = check_array("via", via, (3,))

    def gravity(self, q) -> np.ndarray:
        r""":math:`G_i(q) = g\sum_{k\ge i}\cos(q_1+\dots+q_k)M_k` with :math:`M_k = \sum_{j\ge k}m_j` (the sums swapped); (B, 3)."""
        return self._gravity(check_array("q", q, (None, 3)))

    def _gravity(self, q):
        c = np.cos(np.cumsum(q, axis=1)) * self.M
        return self.g * np.flip(np.cumsum(np.flip(c, 1), 1), 1)

    def step(self, q, dq, tau) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """One step of a batch (pure): angles, velocities, torques (B, 3) -> ``(q', dq', tau_applied)``.

        The torques are clipped to the limits; the velocity is stepped first by explicit Euler and
        the angles move with the new velocity (semi-implicit Euler).
        """
        q = check_array("q", q, (None, 3))
        dq = check_array("dq", dq, (len(q), 3))
        tau = check_array("tau", tau, (len(q), 3))
        return self._step(q, dq, tau)

    def _step(self, q, dq, tau):
        tau = np.clip(tau, -self.tau_max, self.tau_max)
        ddq = (tau - self._gravity(q) - self.b * dq) / self.I
        dq = dq + self.dt * ddq
        return q + self.dt * dq, dq, tau

    def _params(self, params):
        p = np.atleast_2d(check_array("params", params))
        if p.ndim != 2 or p.shape[1] != self.n_params:
            raise ValueError(f"params must have {self.n_params} entries per row; "
                             f"got shape {np.shape(params)}")
        return p

    def simulate(self, params) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Joint angles (steps+1, B, 3), torques (steps, B, 3) and final velocities (B, 3) for
        parameters (B, 12) or (12,)."""
        p = self._params(params)
        B = len(p)
        gains = np.abs(p).reshape(B, 2, 2, 3)                    # phase, (Kp, Kd), joint; gains are non-negative
        q, dq = np.repeat(self.start[None], B, 0), np.zeros((B, 3))
        qs, taus = [q.copy()], []
        n = int(round(self.T / self.dt))
        for k in range(n):
            phase = 0 if k < n // 2 else 1
            goal = self.via if phase == 0 else self.target
            tau = self._gravity(q) + gains[:, phase, 0] * (goal - q) - gains[:, phase, 1] * dq
            q, dq, tau = self._step(q, dq, tau)
            qs.append(q.copy())
            taus.append(tau)
        return np.array(qs), np.array(taus), dq

    def cost(self, params) -> np.ndarray:
        """The lift's cost per parameter row (B,): torque integral plus 100 x squared final error."""
        qs, taus, dq = self.simulate(params)
        effort = np.abs(taus).sum(axis=(0, 2)) * self.dt
        miss = ((qs[-1] - self.target) ** 2).sum(axis=1) + (dq ** 2).sum(axis=1)
        return effort + 100.0 * miss


def simple_random_search(f: Callable, theta0, *, n_iters: int, sigma: float, sigma_min: float, decay: float,
                         beta: float, n_runs: int = 1, rng=None) -> tuple[np.ndarray, np.ndarray]:
    """Rosenstein & Barto's SRS minimising ``f``, ``n_runs`` independent searches at once.

    ``f`` maps parameters (R, P) to values (R,) (``inf`` allowed, NaN refused); ``theta0`` (P,).
    Needs ``0 < sigma_min <= sigma``, ``0 < decay <= 1``, ``0 <= beta <= 1``, ``n_iters >= 0``.
    Returns the best parameters (R, P) and the best value so far after each iteration, shape
    (R, n_iters + 1).
    """
    if not callable(f):
        raise TypeError(f"f must be a function of parameters (R, P) -> values (R,); got {type(f).__name__}")
    theta0 = check_array("theta0", theta0, (None,))
    n_iters, n_runs = check_int("n_iters", n_iters, low=0), check_int("n_runs", n_runs)
    sigma = check_real("sigma", sigma, low=0.0, low_open=True)
    sigma_min = check_real("sigma_min", sigma_min, low=0.0, high=sigma, low_open=True)
    decay = check_real("decay", decay, low=0.0, high=1.0, low_open=True)
    beta = check_real("beta", beta, low=0.0, high=1.0)
    g = as_generator(rng)

    def values(theta):
        v = check_array("f(theta)", f(theta), (n_runs,), finite=False)
        if np.isnan(v).any():
            raise ValueError("f(theta) must not be NaN")
        return v

    current = np.repeat(theta0[None], n_runs, axis=0)
    best, f_best = current.copy(), values(current)
    history = [f_best.copy()]
    for _ in range(n_iters):
        candidate = current + sigma * g.standard_normal(current.shape)
        f_c = values(candidate)
        better = f_c < f_best
        best[better], f_best[better] = candidate[better], f_c[better]
        current = np.where((g.random(n_runs) < beta)[:, None], candidate, best)
        sigma = max(decay * sigma, sigma_min)
        history.append(f_best.copy())
    return best, np.array(history).T
