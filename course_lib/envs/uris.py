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

**Interfaces.** :class:`URISBatch` is a :class:`~course_lib.envs.batched.BatchEnv` (Gymnasium's
vector conventions): ``reset(*, seed=None, options=None) -> (obs, info)``, ``step(actions) ->
(obs, reward, terminated, truncated, info)``.  Its episodes are synchronous and of fixed length, so
there is no auto-reset (``AutoresetMode.DISABLED``): after ``max_steps`` steps every copy reports
``truncated`` and stepping again raises ``RuntimeError`` until ``reset()``.
:class:`URISTargetFollowing` is one vehicle as a :class:`gymnasium.Env`.  Used by chapter 8.
"""
from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space

from .._checks import check_array, check_choice, check_index, check_int, check_real
from ..rng import as_generator
from .batched import BatchEnv
from .episode import check_step

__all__ = ["URISTargetFollowing", "URISBatch", "TABLE_6_1", "uris_parameters"]

TABLE_6_1 = {"surge": {"alpha": -0.3222, "beta": 0.0, "gamma": 0.0184, "delta": 0.0012},
             "yaw": {"alpha": 1.2426, "beta": 0.0, "gamma": 0.5173, "delta": -0.050}}
"""Table 6.1 of the thesis, as printed."""

DT, SUBSTEPS, EPISODE_STEPS, RADIUS, HALF = 0.1, 10, 500, 1.0, 20.0
PARAMS = ("corrected", "as_printed")
VARIANTS = ("fixed", "random")


def uris_parameters(params: str = "corrected") -> dict:
    """Table 6.1 (``"as_printed"``) or with the yaw damping's sign corrected (``"corrected"``)."""
    check_choice("params", params, PARAMS)
    p = {dof: dict(v) for dof, v in TABLE_6_1.items()}
    if params == "corrected":
        p["yaw"]["alpha"] = -abs(p["yaw"]["alpha"])
    return p


def _wrap(a):
    return (a + np.pi) % (2 * np.pi) - np.pi


class URISBatch(BatchEnv):
    r"""``n_envs`` URIS vehicles at once; synchronous episodes of ``max_steps`` (500) steps.

    Parameters
    ----------
    n_envs : int
        Number of vehicles (>= 1).
    variant : {"fixed", "random"}
        Start geometry, see the module docstring.
    params : {"corrected", "as_printed"}
        Table 6.1 with the yaw damping's sign corrected, or as printed.
    surge_force, yaw_torque : float
        Thruster magnitudes (> 0), N and N m.
    substeps : int
        Integration substeps per 0.1-s sample (>= 1).
    half : float
        The start geometry's scale (> 0, m): the corners :math:`(\pm h, \pm h)` of the fixed
        variant, the box :math:`[-h, h]^2` of the random one (the thesis: 20 m).
    max_steps : int or None
        Steps per episode (the thesis: 500, i.e. 50 s); ``None`` never truncates (Figure 6.6's
        long runs after target jumps).
    rng : None, int or numpy.random.Generator
        Start positions; ``reset(seed=...)`` replaces it.

    ==================  ==============  ===============================================
    ``step`` returns    shape           meaning
    ==================  ==============  ===============================================
    ``obs``             (n_envs, 4)     distance, heading error, their one-step rates
    ``reward``          (n_envs,)       0 within 1 m of the target, -1 elsewhere
    ``terminated``      (n_envs,)       always False (the task has no terminal state)
    ``truncated``       (n_envs,)       True for every copy at step ``max_steps``
    ``info``            dict            empty
    ==================  ==============  ===============================================

    No auto-reset (``metadata["autoreset_mode"]`` is ``DISABLED``): after the truncating step,
    ``step`` raises ``RuntimeError`` until ``reset()``.  State arrays: ``pose`` (n_envs, 3) =
    (x, y, psi), ``vel`` (n_envs, 2) = (v_x, v_psi), ``target`` (n_envs, 2), ``previous`` = the
    (distance, heading error) pair the rates are taken from, ``t`` = steps taken.
    """

    metadata = {"autoreset_mode": AutoresetMode.DISABLED}

    def __init__(self, n_envs: int, *, variant: str = "fixed", params: str = "corrected",
                 surge_force: float = 60.0, yaw_torque: float = 2.0, substeps: int = SUBSTEPS,
                 half: float = HALF, max_steps: int | None = EPISODE_STEPS, rng=None):
        self.num_envs = check_int("n_envs", n_envs, low=1)
        self.variant = check_choice("variant", variant, VARIANTS)
        self.p = uris_parameters(params)
        surge_force = check_real("surge_force", surge_force, low=0.0, low_open=True)
        yaw_torque = check_real("yaw_torque", yaw_torque, low=0.0, low_open=True)
        self.substeps = check_int("substeps", substeps, low=1)
        self.half = check_real("half", half, low=0.0, low_open=True)
        self.max_steps = None if max_steps is None else check_int("max_steps", max_steps, low=1)
        self.forces = np.array([[surge_force, 0.0], [-surge_force, 0.0], [0.0, yaw_torque], [0.0, -yaw_torque]])
        self.rng = as_generator(rng)
        self.single_observation_space = spaces.Box(np.array([0.0, -np.pi, -np.inf, -np.inf]),
                                                   np.array([np.inf, np.pi, np.inf, np.inf]), dtype=np.float64)
        self.single_action_space = spaces.Discrete(4)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = spaces.MultiDiscrete(np.full(self.num_envs, 4))
        self.t = 0
        self.previous = None

    @property
    def ended(self) -> bool:
        """Whether the episode has been truncated (``t`` reached ``max_steps``)."""
        return self.max_steps is not None and self.t >= self.max_steps

    def _observe(self):
        d_xy = self.target - self.pose[:, :2]
        dist = np.linalg.norm(d_xy, axis=1)
        err = _wrap(np.arctan2(d_xy[:, 1], d_xy[:, 0]) - self.pose[:, 2])
        return dist, err

    def observation(self) -> np.ndarray:
        """The current observations, shape (n_envs, 4) (after ``reset``)."""
        self._require_reset(self.previous is not None)
        dist, err = self._observe()
        prev = self.previous
        return np.stack([dist, err, (dist - prev[0]) / DT, _wrap(err - prev[1]) / DT], axis=1)

    def reset(self, *, seed=None, options: dict | None = None):
        """Start every vehicle's episode: ``(obs (n_envs, 4), {})``; a ``seed`` replaces the generator."""
        if seed is not None:
            self.rng = as_generator(seed, name="seed")
        g, n = self.rng, self.num_envs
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
        self.previous = self._observe()
        return self.observation(), {}

    def set_target(self, target) -> np.ndarray:
        """Move every vehicle's target to ``target`` (n_envs, 2) and return the observations (n_envs, 4).

        The derivative inputs restart from the new target (the distance and heading error
        are re-read as "previous"), so the jump itself does not appear as a huge rate of
        change of distance; this is how Figure 6.6's target jumps are applied.
        """
        target = check_array("target", target, shape=(self.num_envs, 2))
        self._require_reset(self.previous is not None)
        self.target = target.copy()
        self.previous = self._observe()
        return self.observation()

    def accelerations(self, vel, tau) -> np.ndarray:
        """(6.3)-(6.4): the surge and yaw accelerations, shape (N, 2), for velocities and thrusts (N, 2)."""
        vel = check_array("vel", vel, shape=(None, 2))
        tau = check_array("tau", tau, shape=(len(vel), 2))
        return self._accelerations(vel, tau)

    def _accelerations(self, vel, tau):
        s, y = self.p["surge"], self.p["yaw"]
        ax = s["alpha"] * vel[:, 0] + s["beta"] * vel[:, 0] * np.abs(vel[:, 0]) + s["gamma"] * tau[:, 0] + s["delta"]   # (6.3)
        ay = y["alpha"] * vel[:, 1] + y["beta"] * vel[:, 1] * np.abs(vel[:, 1]) + y["gamma"] * tau[:, 1] + y["delta"]   # (6.4)
        return np.stack([ax, ay], axis=1)

    def step(self, actions):
        """One 0.1-s sample: ``(obs, reward, terminated, truncated, info)``, see the class docstring.

        Integration: ``substeps`` semi-implicit Euler substeps -- the velocities by explicit
        Euler, then the pose with the updated velocities and the substep's starting heading.
        """
        check_step(self.previous is not None, self.ended)
        a = check_index("actions", actions, 4, shape=(self.num_envs,))
        tau = self.forces[a]
        self.previous = self._observe()
        h = DT / self.substeps
        for _ in range(self.substeps):
            self.vel = self.vel + h * self._accelerations(self.vel, tau)
            psi = self.pose[:, 2]
            self.pose = self.pose + h * np.column_stack([self.vel[:, 0] * np.cos(psi), self.vel[:, 0] * np.sin(psi),
                                                         self.vel[:, 1]])
        self.pose[:, 2] = _wrap(self.pose[:, 2])
        self.t += 1
        dist, _ = self._observe()
        reward = np.where(dist <= RADIUS, 0.0, -1.0)
        truncated = np.full(self.num_envs, self.ended)
        return self.observation(), reward, np.zeros(self.num_envs, dtype=bool), truncated, {}


class URISTargetFollowing(gym.Env):
    """Gymnasium environment for one vehicle (the dynamics of :class:`URISBatch`); truncated at 500 steps.

    Parameters as :class:`URISBatch`.  ``step`` before ``reset`` or after the episode was
    truncated raises ``RuntimeError``.
    """

    metadata = {"render_modes": []}

    def __init__(self, *, variant: str = "random", params: str = "corrected", surge_force: float = 60.0,
                 yaw_torque: float = 2.0):
        self._batch = URISBatch(1, variant=variant, params=params, surge_force=surge_force, yaw_torque=yaw_torque)
        high = np.array([1e3, np.pi, 1e3, 1e3])                     # finite bounds; observations are clipped to them
        self.observation_space = spaces.Box(np.array([0.0, -np.pi, -1e3, -1e3]), high, dtype=np.float64)
        self.action_space = spaces.Discrete(4)

    def reset(self, *, seed=None, options: dict | None = None):
        """Start an episode: ``(obs (4,), {})``; ``seed`` is None or an integer >= 0 (Gymnasium's rule)."""
        super().reset(seed=None if seed is None else check_int("seed", seed, low=0))
        obs, _ = self._batch.reset(seed=self.np_random)
        return np.clip(obs[0], self.observation_space.low, self.observation_space.high), {}

    def step(self, action):
        check_step(self._batch.previous is not None, self._batch.ended)
        a = check_index("action", action, 4, shape=())
        obs, r, terminated, truncated, _ = self._batch.step(np.array([a]))
        obs = np.clip(obs[0], self.observation_space.low, self.observation_space.high)
        return obs, float(r[0]), bool(terminated[0]), bool(truncated[0]), {}
