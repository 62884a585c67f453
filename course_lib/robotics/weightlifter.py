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
"""
from __future__ import annotations

import numpy as np

from ..rng import as_generator

__all__ = ["Weightlifter", "simple_random_search"]


class Weightlifter:
    """Three-joint lift; ``cost(params)`` for one parameter vector or a batch (B, 12)."""

    n_params = 12

    def __init__(self, *, masses=(1.0, 1.0, 2.0), inertia=(6.0, 3.0, 2.0), torque_limits=(100.0, 55.0, 25.0),
                 damping=1.0, g=9.81, T=4.0, dt=0.02, via=(0.3, 1.0, -1.0)):
        self.m, self.I = np.array(masses), np.array(inertia)
        self.M = np.flip(np.cumsum(np.flip(self.m)))              # mass beyond each link
        self.tau_max, self.b, self.g, self.T, self.dt = np.array(torque_limits), damping, g, T, dt
        self.start = np.array([-np.pi / 2, 0.0, 0.0])
        self.target = np.array([np.pi / 2, 0.0, 0.0])
        self.via = np.array(via)

    def gravity(self, q):
        r""":math:`G_i(q) = g\sum_{k\ge i}\cos(q_1+\dots+q_k)M_k` with :math:`M_k = \sum_{j\ge k}m_j` (the sums swapped); (B, 3)."""
        c = np.cos(np.cumsum(q, axis=1)) * self.M
        return self.g * np.flip(np.cumsum(np.flip(c, 1), 1), 1)

    def simulate(self, params):
        """Joint angles (steps+1, B, 3), torques (steps, B, 3) for parameters (B, 12)."""
        p = np.atleast_2d(np.asarray(params, dtype=float))
        if p.shape[1] != self.n_params:
            raise ValueError(f"params must have {self.n_params} entries per row; got shape {p.shape}")
        B = len(p)
        gains = np.abs(p).reshape(B, 2, 2, 3)                    # phase, (Kp, Kd), joint; gains are non-negative
        q, dq = np.repeat(self.start[None], B, 0), np.zeros((B, 3))
        qs, taus = [q.copy()], []
        n = int(round(self.T / self.dt))
        for k in range(n):
            phase = 0 if k < n // 2 else 1
            goal = self.via if phase == 0 else self.target
            tau = self.gravity(q) + gains[:, phase, 0] * (goal - q) - gains[:, phase, 1] * dq
            tau = np.clip(tau, -self.tau_max, self.tau_max)
            ddq = (tau - self.gravity(q) - self.b * dq) / self.I
            dq = dq + self.dt * ddq
            q = q + self.dt * dq
            qs.append(q.copy())
            taus.append(tau)
        return np.array(qs), np.array(taus), dq

    def cost(self, params):
        qs, taus, dq = self.simulate(params)
        effort = np.abs(taus).sum(axis=(0, 2)) * self.dt
        miss = ((qs[-1] - self.target) ** 2).sum(axis=1) + (dq ** 2).sum(axis=1)
        return effort + 100.0 * miss


def simple_random_search(f, theta0, *, n_iters: int, sigma: float, sigma_min: float, decay: float, beta: float,
                         n_runs: int = 1, rng=None):
    """Rosenstein & Barto's SRS minimising ``f``, ``n_runs`` independent searches at once.

    ``f`` maps parameters (R, P) to values (R,).  Returns the best parameters (R, P) and
    the best value so far after each iteration, shape (R, n_iters + 1).
    """
    if not (0 < sigma_min <= sigma and 0 < decay <= 1 and 0 <= beta <= 1):
        raise ValueError("need 0 < sigma_min <= sigma, 0 < decay <= 1 and 0 <= beta <= 1")
    g = as_generator(rng)
    current = np.repeat(np.atleast_2d(np.asarray(theta0, dtype=float)), n_runs, axis=0)
    best, f_best = current.copy(), np.asarray(f(current), dtype=float)
    history = [f_best.copy()]
    for _ in range(n_iters):
        candidate = current + sigma * g.standard_normal(current.shape)
        f_c = np.asarray(f(candidate), dtype=float)
        better = f_c < f_best
        best[better], f_best[better] = candidate[better], f_c[better]
        current = np.where((g.random(n_runs) < beta)[:, None], candidate, best)
        sigma = max(decay * sigma, sigma_min)
        history.append(f_best.copy())
    return best, np.array(history).T
