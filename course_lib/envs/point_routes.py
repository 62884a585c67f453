r"""A planar point mass that must go around an obstacle — a task with two equally good routes.

Used by the chapter on social influences: a learner that reaches the goal passing left
of the obstacle and one passing right are both optimal and clearly different.

**Dynamics.** Position :math:`x \in [-1.5, 1.5]^2`; action :math:`u \in [-1, 1]^2` (clipped), a
velocity command: :math:`x' = \operatorname{clip}(x + v_{\max}u)`, then, if :math:`x'` is inside
the obstacle disc (centre 0, radius ``obstacle_radius``), it is pushed radially back to the
disc's edge — the point slides along the obstacle instead of passing through.

**Reward.** Progress towards the goal :math:`g = (0, 1)` along the shortest obstacle-free path,
:math:`r = D(x) - D(x')` with :math:`D` the geodesic distance (:func:`geodesic_distance`), plus 1
on arrival (:math:`\|x' - g\| \le` ``goal_radius``), which terminates the episode.  With the
straight-line distance instead the obstacle would be a trap (sidestepping it first costs
reward) in which about a quarter of PPO runs stuck; the geodesic makes both routes equally
and immediately rewarding, so that differences between learners are about *which* route
they take.

**Start.** :math:`x_0 = (0, -1) + \mathcal U[-0.05, 0.05]^2`.  ``truncated`` after ``max_steps`` (30).

**Observation.** ``Box(-1.5, 1.5, (2,), float64)``, the position.

Inside: :func:`geodesic_distance`, the pure batched step :func:`point_routes_step`, the
single environment :class:`PointRoutes` (a :class:`gymnasium.Env`) and the batch
:class:`PointRoutesBatch` (a :class:`~course_lib.envs.batched.BatchEnv`, what
:mod:`course_lib.ppo` rolls out).
"""
from __future__ import annotations


import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space

from .._checks import ArgumentTypeError, check_array, check_int, check_real
from ..rng import as_generator
from .batched import BatchEnv
from .episode import check_continuous_action, check_step

__all__ = ["PointRoutes", "PointRoutesBatch", "point_routes_step", "geodesic_distance", "GOAL", "START"]

GOAL = np.array([0.0, 1.0])
START = np.array([0.0, -1.0])
BOUND = 1.5


def geodesic_distance(x, radius: float = 0.5) -> np.ndarray:
    r"""Length of the shortest path from ``x`` (..., 2) to :data:`GOAL` avoiding the open disc; shape (...).

    If the straight segment misses the disc it is the Euclidean distance; otherwise the
    path is a tangent segment to the circle, an arc, and a tangent segment to the goal:
    :math:`\sqrt{|x|^2-R^2} + \sqrt{|g|^2-R^2}
    + R(\angle(x, g) - \arccos\frac{R}{|x|} - \arccos\frac{R}{|g|})`.
    """
    x = _positions("x", x)
    radius = check_real("radius", radius, low=0, high=1, low_open=True, high_open=True)
    return _geodesic(x, radius)


def _geodesic(x: np.ndarray, radius: float) -> np.ndarray:
    """:func:`geodesic_distance` without its argument checks (called at every step)."""
    straight = np.linalg.norm(x - GOAL, axis=-1)
    nx, ng = np.maximum(np.linalg.norm(x, axis=-1), radius), np.linalg.norm(GOAL)
    d = GOAL - x                                                      # does the segment x -> g cut the disc?
    t = np.clip(-(x * d).sum(axis=-1) / np.maximum((d * d).sum(axis=-1), 1e-300), 0.0, 1.0)
    closest = np.linalg.norm(x + t[..., None] * d, axis=-1)
    angle = np.arccos(np.clip((x @ GOAL) / (nx * ng), -1.0, 1.0))
    around = (np.sqrt(nx ** 2 - radius ** 2) + np.sqrt(ng ** 2 - radius ** 2)
              + radius * (angle - np.arccos(radius / nx) - np.arccos(radius / ng)))
    return np.where(closest < radius, around, straight)


def _positions(name: str, x) -> np.ndarray:
    """``x`` as a finite float array with a last axis of length 2, or a ValueError naming it."""
    x = check_array(name, x)
    if x.ndim < 1 or x.shape[-1] != 2:
        raise ValueError(f"{name} must have shape (..., 2) (planar points); got shape {x.shape}")
    return x


def _physics(max_speed, obstacle_radius, goal_radius) -> dict:
    """The three physical settings, each a real in (0, 1), as a keyword dict."""
    kw = {"max_speed": max_speed, "obstacle_radius": obstacle_radius, "goal_radius": goal_radius}
    return {k: check_real(k, v, low=0, high=1, low_open=True, high_open=True) for k, v in kw.items()}


def point_routes_step(x, u, *, max_speed: float = 0.15, obstacle_radius: float = 0.5,
                      goal_radius: float = 0.2) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One step of every point: the pure dynamics, reward and arrival test of the module docstring.

    Parameters
    ----------
    x : array_like, shape (N, 2)
        Positions.
    u : array_like, shape (N, 2)
        Velocity commands (clipped to [-1, 1]^2).
    max_speed, obstacle_radius, goal_radius : float in (0, 1)

    Returns
    -------
    next_x : ndarray (N, 2)
    reward : ndarray (N,)
        Geodesic progress, plus 1 on arrival.
    arrived : ndarray of bool (N,)
    """
    x, u = _positions("x", x), _positions("u", u)
    if x.ndim != 2 or u.shape != x.shape:
        raise ValueError(f"x and u must both have shape (N, 2); got shapes {x.shape} and {u.shape}")
    kw = _physics(max_speed, obstacle_radius, goal_radius)
    return _step(x, u, None, kw["max_speed"], kw["obstacle_radius"], kw["goal_radius"])[:3]


def _step(x, u, dist_x, max_speed=0.15, obstacle_radius=0.5, goal_radius=0.2):
    """:func:`point_routes_step` that also returns the geodesic distance of the new positions.

    ``dist_x`` (N,), if not None, is ``geodesic_distance(x)`` already known (from the previous
    step), which saves one of the two distance evaluations; the result is identical.
    """
    u = np.clip(u, -1.0, 1.0)
    nx = np.clip(x + max_speed * u, -BOUND, BOUND)
    r = np.linalg.norm(nx, axis=-1, keepdims=True)
    inside = r < obstacle_radius
    nx = np.where(inside, nx / np.maximum(r, 1e-12) * obstacle_radius, nx)
    arrived = np.linalg.norm(nx - GOAL, axis=-1) <= goal_radius
    dist_nx = _geodesic(nx, obstacle_radius)
    if dist_x is None:
        dist_x = _geodesic(x, obstacle_radius)
    return nx, (dist_x - dist_nx) + arrived, arrived, dist_nx


class PointRoutes(gym.Env):
    """Gymnasium environment for one point mass; :func:`point_routes_step` is the batched dynamics."""

    metadata = {"render_modes": []}

    def __init__(self, *, max_speed: float = 0.15, obstacle_radius: float = 0.5, goal_radius: float = 0.2,
                 max_steps: int = 30):
        self.kw = _physics(max_speed, obstacle_radius, goal_radius)
        self.max_steps = check_int("max_steps", max_steps)
        self.observation_space = spaces.Box(-BOUND, BOUND, shape=(2,), dtype=np.float64)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float64)
        self._x, self._t, self._ended = None, 0, False

    def reset(self, *, seed=None, options=None):
        """Start at :data:`START` + U[-0.05, 0.05]^2; ``seed`` None or an int >= 0; returns ``(obs, {})``."""
        if seed is not None:
            seed = check_int("seed", seed, low=0)
        super().reset(seed=seed)                       # options are ignored (gymnasium's check_env passes {})
        self._x = START + self.np_random.uniform(-0.05, 0.05, 2)
        self._t, self._ended = 0, False
        return self._x.copy(), {}

    def step(self, action):
        """One step; after ``terminated`` or ``truncated`` it raises ``RuntimeError`` until :meth:`reset`."""
        u = check_continuous_action(action)
        check_step(self._x is not None, self._ended)
        nx, r, arrived = point_routes_step(self._x[None], u[None], **self.kw)
        self._x, self._t = nx[0], self._t + 1
        terminated = bool(arrived[0])
        truncated = (not terminated) and self._t >= self.max_steps
        self._ended = terminated or truncated
        return self._x.copy(), float(r[0]), terminated, truncated, {}


class PointRoutesBatch(BatchEnv):
    """``num_envs`` PointRoutes episodes stepped as one array computation (what PPO rolls out).

    Parameters
    ----------
    n_envs : int
        Number of copies (``num_envs``).
    max_speed, obstacle_radius, goal_radius : float in (0, 1)
        As for :class:`PointRoutes`.
    max_steps : int, optional
        Copies are ``truncated`` after this many steps; ``None`` (the default) leaves the
        time limit to the caller's loop (:func:`course_lib.ppo.collect` runs ``max_steps``).
    rng : None, int or numpy.random.Generator
        The start states' generator, replaced by ``reset(seed=...)``.

    Auto-reset is ``DISABLED``: a copy whose episode ended (arrival or truncation) stays
    ended until :meth:`reset` -- its observation is repeated, its reward is 0 and its flags
    are ``False`` -- while the other copies go on.  Observations and actions have shape
    ``(num_envs, 2)``; ``reward``, ``terminated``, ``truncated`` shape ``(num_envs,)``.
    """

    metadata = {"autoreset_mode": AutoresetMode.DISABLED}
    n_obs, n_act = 2, 2

    def __init__(self, n_envs: int, *, max_speed: float = 0.15, obstacle_radius: float = 0.5,
                 goal_radius: float = 0.2, max_steps: int | None = None, rng=None):
        self.num_envs = check_int("n_envs", n_envs)
        self.kw = _physics(max_speed, obstacle_radius, goal_radius)
        self.max_steps = None if max_steps is None else check_int("max_steps", max_steps)
        self.single_observation_space = spaces.Box(-BOUND, BOUND, shape=(2,), dtype=np.float64)
        self.single_action_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float64)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.rng = as_generator(rng)
        self.x = None

    def reset(self, *, seed=None, options=None):
        """Start every copy at :data:`START` + U[-0.05, 0.05]^2; returns ``(obs, {})``, ``obs`` (num_envs, 2).

        ``seed`` (None, int or Generator) replaces the generator first; a Generator is used
        as is (not copied), so the caller's stream advances.
        """
        if options is not None:
            raise ValueError(f"options must be None (PointRoutesBatch takes no reset options); "
                             f"got {options!r}")
        if seed is not None:
            self.rng = as_generator(seed, name="seed")      # the rng rule, with the argument's name
        self.x = START + self.rng.uniform(-0.05, 0.05, (self.num_envs, 2))
        self._dist = _geodesic(self.x, self.kw["obstacle_radius"])
        self.t = np.zeros(self.num_envs, dtype=np.int64)
        self.done = np.zeros(self.num_envs, dtype=bool)
        return self.x.copy(), {}

    def step(self, actions):
        """Step every running copy with ``actions`` (num_envs, 2); returns the class docstring's 5-tuple."""
        self._require_reset(self.x is not None)
        a = check_array("actions", actions)
        if a.shape != (self.num_envs, 2):
            raise ValueError(f"actions must have shape ({self.num_envs}, 2); got shape {a.shape}")
        nx, r, arrived, dist = _step(self.x, a, self._dist, self.kw["max_speed"], self.kw["obstacle_radius"],
                                     self.kw["goal_radius"])
        run = ~self.done
        self.t += run
        terminated = arrived & run
        truncated = (run & ~terminated & (self.t >= self.max_steps) if self.max_steps is not None
                     else np.zeros(self.num_envs, dtype=bool))
        self.x = np.where(run[:, None], nx, self.x)
        self._dist = np.where(run, dist, self._dist)
        self.done = self.done | terminated | truncated
        return self.x.copy(), np.where(run, r, 0.0), terminated, truncated, {}
