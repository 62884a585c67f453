r"""URIS target following (thesis section 6.1): a planar underwater vehicle with surge and yaw dynamics.

**Dynamics.** Velocities obey the identified models

.. math:: \dot v_x = \alpha_x v_x + \beta_x v_x|v_x| + \gamma_x\tau_x + \delta_x, \qquad (6.3)

.. math:: \dot v_\psi = \alpha_\psi v_\psi + \beta_\psi v_\psi|v_\psi| + \gamma_\psi\tau_\psi + \delta_\psi, \qquad (6.4)

and the pose follows :math:`\dot x = v_x\cos\psi`, :math:`\dot y = v_x\sin\psi`, :math:`\dot\psi = v_\psi`
(no sway: URIS does not control it and the thesis models two DOFs).  Integration:
semi-implicit (symplectic) Euler with ``substeps`` (10) substeps per 0.1-s sample -- each substep
steps the velocities by explicit Euler, then moves the pose with the *updated* velocity (and the
heading of the start of the substep).

**Table 6.1 as printed is not physical.**  Surge has :math:`\alpha_x = -0.3222` (damping) but yaw
has :math:`\alpha_\psi = +1.2426`: in (6.4) as printed any yaw rate grows like :math:`e^{1.24t}`.
The table's values match the *other* sign convention, eq. (6.1)/(6.2), where the damping
term is :math:`-\alpha\,u`, for yaw only — so one of the two signs is a typo.
``params="corrected"`` (default) uses damping in both, :math:`\alpha_\psi = -1.2426`;
``params="as_printed"`` keeps the table, and the chapter shows what it does.

(6.1)-(6.2) have two further slips, neither of which affects this module (it uses (6.3)-(6.4)):
they call the constant term "gamma" and the thrust term "delta", the reverse of (6.3)-(6.4)
(Table 6.1's units show the "gamma" label wrong -- gamma in 1/kg can only multiply the thrust; the
"delta" label is shown wrong by the form of (6.3) and the thesis's text, since tau_p/(m - X_u) has the
table's delta unit, N/kg); and their
denominators read :math:`m - X_u` (:math:`m - N_r`) where the added mass :math:`X_{\dot u}` (and, for
yaw, :math:`I_z - N_{\dot r}`) is meant -- with m = 30 kg (section 6.1.2) the one-symbol reading
contradicts the table (chapter 8 shows the check).

**Choices the thesis leaves open** (documented, and checked in the chapter): thruster
magnitudes ``surge_force`` = 60 N and ``yaw_torque`` = 2 N m (terminal speeds about 3.4 m/s
and 0.79 rad/s); the four actions apply one of :math:`\pm\tau_x`, :math:`\pm\tau_\psi` at a time
(the other DOF unforced); angles wrapped to :math:`(-\pi, \pi]`; the derivative inputs are
one-step finite differences (0 at a reset).

**Task.** Reward 0 within 1 m of the target, -1 elsewhere, per 0.1-s step; episodes of
50 s (500 steps).  ``variant="random"``: robot (with random heading) and target uniform
in :math:`[-20, 20]^2` (section 6.1.1); ``variant="fixed"``: target at the origin, robot at
one of :math:`(\pm20, \pm20)` (section 6.1.4, used for Figures 6.3-6.5).

**Observation** (4): distance to the target, heading error, and their time derivatives.
"""
from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ..rng import as_generator

__all__ = ["URISTargetFollowing", "URISBatch", "TABLE_6_1", "uris_parameters"]

TABLE_6_1 = {"surge": {"alpha": -0.3222, "beta": 0.0, "gamma": 0.0184, "delta": 0.0012},
             "yaw": {"alpha": 1.2426, "beta": 0.0, "gamma": 0.5173, "delta": -0.050}}
"""Table 6.1 of the thesis, as printed."""

DT, SUBSTEPS, EPISODE_STEPS, RADIUS, HALF = 0.1, 10, 500, 1.0, 20.0


def uris_parameters(params: str = "corrected") -> dict:
    """Table 6.1 (``"as_printed"``) or with the yaw damping's sign corrected (``"corrected"``)."""
    if params not in ("corrected", "as_printed"):
        raise ValueError(f"params must be 'corrected' or 'as_printed'; got {params!r}")
    p = {dof: dict(v) for dof, v in TABLE_6_1.items()}
    if params == "corrected":
        p["yaw"]["alpha"] = -abs(p["yaw"]["alpha"])
    return p


def _wrap(a):
    return (a + np.pi) % (2 * np.pi) - np.pi


class URISBatch:
    r"""``n`` URIS vehicles at once; synchronous 500-step episodes.

    ``half`` is the start geometry's scale: the corners :math:`(\pm h, \pm h)` of the fixed
    variant, the box :math:`[-h, h]^2` of the random one (the thesis: 20 m).

    ``reset(rng)`` -> observations (n, 4); ``step(actions)`` -> observations, rewards (n,),
    ``episode_over`` (bool, the same for all runs).  State arrays: ``pose`` (n, 3) =
    (x, y, psi), ``vel`` (n, 2) = (v_x, v_psi), ``target`` (n, 2).
    """

    def __init__(self, n: int, *, variant: str = "fixed", params: str = "corrected", surge_force: float = 60.0,
                 yaw_torque: float = 2.0, substeps: int = SUBSTEPS, half: float = HALF, rng=None):
        if variant not in ("fixed", "random"):
            raise ValueError(f"variant must be 'fixed' or 'random'; got {variant!r}")
        if not (surge_force > 0 and yaw_torque > 0):
            raise ValueError("surge_force and yaw_torque must be positive")
        if isinstance(substeps, bool) or not isinstance(substeps, int) or substeps < 1:
            raise ValueError(f"substeps must be a positive integer; got {substeps!r}")
        if isinstance(half, bool) or not isinstance(half, (int, float)) or not half > 0:
            raise ValueError(f"half (the start box's half-width, m) must be a positive number; got {half!r}")
        self.n, self.variant, self.substeps, self.half = int(n), variant, substeps, float(half)
        self.p = uris_parameters(params)
        self.forces = np.array([[surge_force, 0.0], [-surge_force, 0.0], [0.0, yaw_torque], [0.0, -yaw_torque]])
        self.rng = as_generator(rng)
        self.t = 0

    def _observe(self):
        d_xy = self.target - self.pose[:, :2]
        dist = np.linalg.norm(d_xy, axis=1)
        err = _wrap(np.arctan2(d_xy[:, 1], d_xy[:, 0]) - self.pose[:, 2])
        return dist, err

    def observation(self):
        dist, err = self._observe()
        return np.stack([dist, err, (dist - self._prev[0]) / DT, _wrap(err - self._prev[1]) / DT], axis=1)

    def reset(self, rng=None):
        g = self.rng if rng is None else as_generator(rng)
        n = self.n
        if self.variant == "fixed":
            corner = g.integers(4, size=n)
            xy = self.half * np.stack([np.where(corner % 2, 1.0, -1.0), np.where(corner // 2, 1.0, -1.0)], axis=1)
            self.target = np.zeros((n, 2))
        else:
            xy = g.uniform(-self.half, self.half, (n, 2))
            self.target = g.uniform(-self.half, self.half, (n, 2))
        self.pose = np.column_stack([xy, g.uniform(-np.pi, np.pi, n)])
        self.vel = np.zeros((n, 2))
        self.t = 0
        self._prev = self._observe()
        return self.observation()

    def set_target(self, xy):
        """Move every vehicle's target to ``xy`` (n, 2) and return the observations (n, 4).

        The derivative inputs restart from the new target (the distance and heading error
        are re-read as "previous"), so the jump itself does not appear as a huge rate of
        change of distance; this is how Figure 6.6's target jumps are applied.
        """
        xy = np.asarray(xy, dtype=float)
        if xy.shape != (self.n, 2) or not np.isfinite(xy).all():
            raise ValueError(f"target must be a finite array of shape ({self.n}, 2); got shape {xy.shape}")
        if not hasattr(self, "pose"):
            raise RuntimeError("call reset() before set_target()")
        self.target = xy.copy()
        self._prev = self._observe()
        return self.observation()

    def accelerations(self, vel, tau):
        s, y = self.p["surge"], self.p["yaw"]
        ax = s["alpha"] * vel[:, 0] + s["beta"] * vel[:, 0] * np.abs(vel[:, 0]) + s["gamma"] * tau[:, 0] + s["delta"]   # (6.3)
        ay = y["alpha"] * vel[:, 1] + y["beta"] * vel[:, 1] * np.abs(vel[:, 1]) + y["gamma"] * tau[:, 1] + y["delta"]   # (6.4)
        return np.stack([ax, ay], axis=1)

    def step(self, actions):
        a = np.asarray(actions)
        if a.shape != (self.n,) or not np.issubdtype(a.dtype, np.integer) or a.min() < 0 or a.max() > 3:
            raise ValueError(f"actions must be integers in 0..3, one per vehicle (shape ({self.n},)); got {actions!r}")
        tau = self.forces[a]
        self._prev = self._observe()
        h = DT / self.substeps
        for _ in range(self.substeps):
            self.vel = self.vel + h * self.accelerations(self.vel, tau)
            psi = self.pose[:, 2]
            self.pose = self.pose + h * np.column_stack([self.vel[:, 0] * np.cos(psi), self.vel[:, 0] * np.sin(psi),
                                                         self.vel[:, 1]])
        self.pose[:, 2] = _wrap(self.pose[:, 2])
        self.t += 1
        dist, _ = self._observe()
        reward = np.where(dist <= RADIUS, 0.0, -1.0)
        return self.observation(), reward, self.t >= EPISODE_STEPS


class URISTargetFollowing(gym.Env):
    """Gymnasium environment for one vehicle (the dynamics of :class:`URISBatch`)."""

    metadata = {"render_modes": []}

    def __init__(self, *, variant: str = "random", params: str = "corrected", surge_force: float = 60.0,
                 yaw_torque: float = 2.0):
        self._kw = dict(variant=variant, params=params, surge_force=surge_force, yaw_torque=yaw_torque)
        self._batch = URISBatch(1, **self._kw)
        high = np.array([1e3, np.pi, 1e3, 1e3])                     # finite bounds; observations are clipped to them
        self.observation_space = spaces.Box(np.array([0.0, -np.pi, -1e3, -1e3]), high, dtype=np.float64)
        self.action_space = spaces.Discrete(4)
        self._ready = False

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        obs = self._batch.reset(self.np_random)
        self._ready = True
        return np.clip(obs[0], self.observation_space.low, self.observation_space.high), {}

    def step(self, action):
        if not self._ready:
            raise RuntimeError("call reset() before step()")
        if not self.action_space.contains(action):
            raise ValueError(f"action must be 0, 1, 2 or 3; got {action!r}")
        obs, r, over = self._batch.step(np.array([int(action)]))
        obs = np.clip(obs[0], self.observation_space.low, self.observation_space.high)
        return obs, float(r[0]), False, bool(over), {}
