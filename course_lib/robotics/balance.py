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

**Interface** (as every body in :mod:`course_lib.robotics`): :class:`Pendulum` holds the physical
parameters and no state; ``sample_starts(n, rng)`` draws start states and ``step(s, u)`` is a pure
function of the states and torques of a whole batch.  Used by chapter 7.
"""
from __future__ import annotations

import numpy as np

from .._checks import check_array, check_finite_state, check_int, check_real
from ..rng import as_generator

__all__ = ["Pendulum", "rbf_features", "balance_actor_critic"]


class Pendulum:
    """A torque-limited inverted pendulum near upright: parameters only; its methods are pure.

    Parameters
    ----------
    g, length, mass : float
        Gravity (m/s^2), length (m) and mass (kg), each > 0.
    damping : float
        Viscous damping ``b`` (1/s), >= 0.
    u_max : float
        Torque limit (N m), > 0.
    dt : float
        Time step (s), > 0.
    fail_angle : float
        The episode fails beyond this angle (rad), in (0, pi).
    """

    def __init__(self, *, g: float = 9.81, length: float = 1.0, mass: float = 1.0, damping: float = 0.1,
                 u_max: float = 4.0, dt: float = 0.05, fail_angle: float = 0.8):
        self.g = check_real("g", g, low=0.0, low_open=True)
        self.l = check_real("length", length, low=0.0, low_open=True)
        self.m = check_real("mass", mass, low=0.0, low_open=True)
        self.b = check_real("damping", damping, low=0.0)
        self.u_max = check_real("u_max", u_max, low=0.0, low_open=True)
        self.dt = check_real("dt", dt, low=0.0, low_open=True)
        self.fail = check_real("fail_angle", fail_angle, low=0.0, high=np.pi, low_open=True, high_open=True)

    def sample_starts(self, n: int, rng=None) -> np.ndarray:
        """``n`` start states (n, 2): angle uniform in [-0.3, 0.3] rad, at rest."""
        n = check_int("n", n)
        return np.stack([as_generator(rng).uniform(-0.3, 0.3, n), np.zeros(n)], axis=1)

    def step(self, s, u) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """One explicit-Euler step of a batch: ``(s_next (N, 2), reward (N,), fell (N,))``.

        ``s`` (N, 2) = (angle, angular velocity), ``u`` (N,) torques (clipped to ``u_max``).
        The velocity is stepped first and the angle moves with the new velocity
        (semi-implicit Euler).
        """
        s = check_array("s", s, (None, 2))
        u = check_array("u", u, (len(s),))
        return self._step(s, u)

    def _step(self, s, u):
        phi, dphi = s.T
        u = np.clip(u, -self.u_max, self.u_max)
        ddphi = self.g / self.l * np.sin(phi) - self.b * dphi + u / (self.m * self.l ** 2)
        dphi = dphi + self.dt * ddphi
        phi = phi + self.dt * dphi
        fell = np.abs(phi) > self.fail
        r = np.where(fell, -5.0, 1.0 - (phi / self.fail) ** 2)
        return np.stack([phi, dphi], axis=1), r, fell


_CENTRES_PHI, _CENTRES_DPHI = np.linspace(-0.8, 0.8, 7), np.linspace(-3, 3, 7)


def _check_centres(name, c):
    c = check_array(name, c, (None,))
    if len(c) < 2 or not (np.diff(c) > 0).all():
        raise ValueError(f"{name} must be an increasing grid of at least 2 centres; got {c}")
    return c


def rbf_features(s, centres_phi=_CENTRES_PHI, centres_dphi=_CENTRES_DPHI) -> np.ndarray:
    """Normalised Gaussian RBFs on a grid of centres (7 x 7 by default), shape (N, n_phi * n_dphi).

    ``s`` (N, 2) states; each centre grid is increasing, its first spacing is the RBF's width.
    """
    s = check_array("s", s, (None, 2))
    centres_phi = _check_centres("centres_phi", centres_phi)
    centres_dphi = _check_centres("centres_dphi", centres_dphi)
    return _rbf(s, centres_phi, centres_dphi)


def _rbf(s, centres_phi=_CENTRES_PHI, centres_dphi=_CENTRES_DPHI):
    wp, wd = centres_phi[1] - centres_phi[0], centres_dphi[1] - centres_dphi[0]
    a = np.exp(-0.5 * ((s[:, 0:1] - centres_phi) / wp) ** 2)
    b = np.exp(-0.5 * ((s[:, 1:2] - centres_dphi) / wd) ** 2)
    f = (a[:, :, None] * b[:, None, :]).reshape(len(s), -1)
    return f / f.sum(axis=1, keepdims=True)


def balance_actor_critic(n_episodes: int, *, n_runs: int = 1, max_steps: int = 200, sigma: float = 1.0,
                         alpha_p: float = 2.0, alpha_v: float = 0.5, gamma: float = 0.95, beta: float = 0.7,
                         lam: float = 0.7, rng=None, body: Pendulum | None = None
                         ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Train ``n_runs`` balancing controllers; returns (steps balanced per episode (R, n_episodes), theta, v).

    ``sigma > 0`` (exploration; ``sigma ** 2`` finite), step sizes ``alpha_p, alpha_v >= 0``, ``gamma`` and ``lam`` in
    [0, 1], ``beta`` in [0, 1); the weights start at 0.  Raises ``FloatingPointError`` if the
    weights become NaN/inf or exceed 1e12 in magnitude (the step sizes are too large).
    """
    n_episodes, n_runs = check_int("n_episodes", n_episodes), check_int("n_runs", n_runs)
    max_steps = check_int("max_steps", max_steps)
    sigma = check_real("sigma", sigma, low=0.0, low_open=True)
    try:
        var = sigma ** 2
    except OverflowError:
        raise ValueError(f"sigma must be small enough that sigma ** 2 is finite; got {sigma!r}") from None
    alpha_p, alpha_v = check_real("alpha_p", alpha_p, low=0.0), check_real("alpha_v", alpha_v, low=0.0)
    gamma = check_real("gamma", gamma, low=0.0, high=1.0)
    beta = check_real("beta", beta, low=0.0, high=1.0, high_open=True)
    lam = check_real("lam", lam, low=0.0, high=1.0)
    if body is not None and not isinstance(body, Pendulum):
        raise TypeError(f"body must be a Pendulum or None; got {type(body).__name__}")
    g = as_generator(rng)
    body = body or Pendulum()
    n_f = _rbf(np.zeros((1, 2))).shape[1]
    theta, v = np.zeros((n_runs, n_f)), np.zeros((n_runs, n_f))
    lengths = np.zeros((n_runs, n_episodes), dtype=int)
    for ep in range(n_episodes):
        s = body.sample_starts(n_runs, g)
        D, E = np.zeros_like(theta), np.zeros_like(v)
        alive = np.ones(n_runs, dtype=bool)
        for t in range(max_steps):
            f = _rbf(s)
            mu = (theta * f).sum(1)
            u = mu + sigma * g.standard_normal(n_runs)
            s2, r, fell = body._step(s, u)
            v2 = np.where(fell, 0.0, (v * _rbf(s2)).sum(1))
            delta = r + gamma * v2 - (v * f).sum(1)                              # (3.26)
            D = beta * D + ((u - mu) / var)[:, None] * f                  # (3.27)-(3.28)
            E = gamma * lam * E + f
            a = alive[:, None]
            theta = theta + a * alpha_p * delta[:, None] * D                     # (3.29)-(3.30)
            v = v + a * alpha_v * delta[:, None] * E
            lengths[:, ep] += alive
            alive &= ~fell
            if not alive.any():
                break
            s = np.where(alive[:, None], s2, s)
        check_finite_state(np.concatenate([theta, v], axis=1), step=ep, learner="balance_actor_critic",
                           cause="reduce the learning rates alpha_p and alpha_v")
    return lengths, theta, v
