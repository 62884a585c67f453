r"""An actor-critic with eligibility traces learning to balance (Tedrake's and Matsubara's studies, thesis 4.4-4.5).

**The body**: a torque-limited inverted pendulum, the smallest body that must be balanced,
:math:`\ddot\phi = (g/\ell)\sin\phi - b\dot\phi + u/(m\ell^2)`, :math:`|u| \le u_{\max}`, time step
0.05 s; an episode starts at a random angle in :math:`[-0.3, 0.3]` rad and fails when
:math:`|\phi| > 0.8` rad or ends after ``max_steps``.  Reward per step: :math:`1 - (\phi/0.8)^2`, and
:math:`-5` on a fall.  At rest, full torque balances gravity only within
:math:`\arcsin(u_{\max}/(mg\ell))` of upright (0.42 rad with the defaults).

**The learner** (Kimura's traced actor-critic, section 3.2.4, as both studies used it):
Gaussian policy :math:`u \sim N(\theta^T\phi(s), \sigma^2)` and critic :math:`V(s) = v^T\phi(s)`, both
*linear in non-linear features* — normalised Gaussian radial basis functions on a grid
over :math:`(\phi, \dot\phi)` (Matsubara's NGnet).  TD error
:math:`\delta = r + \gamma V(s') - V(s)` (3.26); actor trace :math:`D \leftarrow \beta D + \nabla\ln\pi`
(3.27)-(3.28) and step :math:`\theta \mathrel{+}= \alpha_p\delta D` (3.29)-(3.30); critic TD(λ) with
trace :math:`E \leftarrow \gamma\lambda E + \phi(s)`, :math:`v \mathrel{+}= \alpha_v\delta E`.  Batched over runs.
"""
from __future__ import annotations

import numpy as np

from ..rng import as_generator

__all__ = ["Pendulum", "rbf_features", "balance_actor_critic"]


class Pendulum:
    """Batched torque-limited inverted pendulum near upright."""

    def __init__(self, *, g=9.81, length=1.0, mass=1.0, damping=0.1, u_max=4.0, dt=0.05, fail_angle=0.8):
        self.g, self.l, self.m, self.b, self.u_max, self.dt, self.fail = g, length, mass, damping, u_max, dt, fail_angle

    def reset(self, n, rng):
        return np.stack([rng.uniform(-0.3, 0.3, n), np.zeros(n)], axis=1)

    def step(self, s, u):
        phi, dphi = s.T
        u = np.clip(u, -self.u_max, self.u_max)
        ddphi = self.g / self.l * np.sin(phi) - self.b * dphi + u / (self.m * self.l ** 2)
        dphi = dphi + self.dt * ddphi
        phi = phi + self.dt * dphi
        fell = np.abs(phi) > self.fail
        r = np.where(fell, -5.0, 1.0 - (phi / self.fail) ** 2)
        return np.stack([phi, dphi], axis=1), r, fell


def rbf_features(s, centres_phi=np.linspace(-0.8, 0.8, 7), centres_dphi=np.linspace(-3, 3, 7)):
    """Normalised Gaussian RBFs on a 7 x 7 grid, shape (N, 49)."""
    wp, wd = centres_phi[1] - centres_phi[0], centres_dphi[1] - centres_dphi[0]
    a = np.exp(-0.5 * ((s[:, 0:1] - centres_phi) / wp) ** 2)
    b = np.exp(-0.5 * ((s[:, 1:2] - centres_dphi) / wd) ** 2)
    f = (a[:, :, None] * b[:, None, :]).reshape(len(s), -1)
    return f / f.sum(axis=1, keepdims=True)


def balance_actor_critic(n_episodes: int, *, n_runs: int = 1, max_steps: int = 200, sigma: float = 1.0,
                         alpha_p: float = 2.0, alpha_v: float = 0.5, gamma: float = 0.95, beta: float = 0.7,
                         lam: float = 0.7, rng=None, body: Pendulum | None = None):
    """Train ``n_runs`` balancing controllers; returns (steps balanced per episode (R, n_episodes), theta, v)."""
    g = as_generator(rng)
    body = body or Pendulum()
    n_f = rbf_features(np.zeros((1, 2))).shape[1]
    theta, v = np.zeros((n_runs, n_f)), np.zeros((n_runs, n_f))
    lengths = np.zeros((n_runs, n_episodes), dtype=int)
    for ep in range(n_episodes):
        s = body.reset(n_runs, g)
        D, E = np.zeros_like(theta), np.zeros_like(v)
        alive = np.ones(n_runs, dtype=bool)
        for t in range(max_steps):
            f = rbf_features(s)
            mu = (theta * f).sum(1)
            u = mu + sigma * g.standard_normal(n_runs)
            s2, r, fell = body.step(s, u)
            v2 = np.where(fell, 0.0, (v * rbf_features(s2)).sum(1))
            delta = r + gamma * v2 - (v * f).sum(1)                              # (3.26)
            D = beta * D + ((u - mu) / sigma ** 2)[:, None] * f                  # (3.27)-(3.28)
            E = gamma * lam * E + f
            a = alive[:, None]
            theta = theta + a * alpha_p * delta[:, None] * D                     # (3.29)-(3.30)
            v = v + a * alpha_v * delta[:, None] * E
            lengths[:, ep] += alive
            alive &= ~fell
            if not alive.any():
                break
            s = np.where(alive[:, None], s2, s)
        if not (np.all(np.isfinite(theta)) and np.all(np.isfinite(v))):
            raise FloatingPointError(f"balance_actor_critic diverged in episode {ep}; reduce the learning rates")
    return lengths, theta, v
