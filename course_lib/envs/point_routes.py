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
"""
from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from .episode import check_continuous_action, check_step

__all__ = ["PointRoutes", "point_routes_step", "geodesic_distance", "GOAL", "START"]

GOAL = np.array([0.0, 1.0])
START = np.array([0.0, -1.0])
BOUND = 1.5


def geodesic_distance(x, radius: float = 0.5) -> np.ndarray:
    r"""Length of the shortest path from ``x`` (..., 2) to :data:`GOAL` that avoids the open disc; shape (...).

    If the straight segment misses the disc it is the Euclidean distance; otherwise the
    path is a tangent segment to the circle, an arc, and a tangent segment to the goal:
    :math:`\sqrt{|x|^2-R^2} + \sqrt{|g|^2-R^2} + R(\angle(x, g) - \arccos\frac{R}{|x|} - \arccos\frac{R}{|g|})`.
    """
    x = np.asarray(x, dtype=float)
    straight = np.linalg.norm(x - GOAL, axis=-1)
    nx, ng = np.maximum(np.linalg.norm(x, axis=-1), radius), np.linalg.norm(GOAL)
    d = GOAL - x                                                      # does the segment x -> g cut the disc?
    t = np.clip(-(x * d).sum(axis=-1) / np.maximum((d * d).sum(axis=-1), 1e-300), 0.0, 1.0)
    closest = np.linalg.norm(x + t[..., None] * d, axis=-1)
    angle = np.arccos(np.clip((x @ GOAL) / (nx * ng), -1.0, 1.0))
    around = (np.sqrt(nx ** 2 - radius ** 2) + np.sqrt(ng ** 2 - radius ** 2)
              + radius * (angle - np.arccos(radius / nx) - np.arccos(radius / ng)))
    return np.where(closest < radius, around, straight)


def point_routes_step(x, u, *, max_speed=0.15, obstacle_radius=0.5, goal_radius=0.2):
    """One step for a batch: positions (N, 2), actions (N, 2) -> next positions, rewards (N,), arrived (N,)."""
    return _step(x, u, None, max_speed, obstacle_radius, goal_radius)[:3]


def _step(x, u, dist_x, max_speed=0.15, obstacle_radius=0.5, goal_radius=0.2):
    """:func:`point_routes_step` that also returns the geodesic distance of the new positions.

    ``dist_x`` (N,), if not None, is ``geodesic_distance(x)`` already known (from the previous
    step), which saves one of the two distance evaluations; the result is identical.
    """
    x, u = np.asarray(x, dtype=float), np.clip(np.asarray(u, dtype=float), -1.0, 1.0)
    nx = np.clip(x + max_speed * u, -BOUND, BOUND)
    r = np.linalg.norm(nx, axis=-1, keepdims=True)
    inside = r < obstacle_radius
    nx = np.where(inside, nx / np.maximum(r, 1e-12) * obstacle_radius, nx)
    arrived = np.linalg.norm(nx - GOAL, axis=-1) <= goal_radius
    dist_nx = geodesic_distance(nx, obstacle_radius)
    if dist_x is None:
        dist_x = geodesic_distance(x, obstacle_radius)
    return nx, (dist_x - dist_nx) + arrived, arrived, dist_nx


class PointRoutes(gym.Env):
    """Gymnasium environment for one point mass; :func:`point_routes_step` is the batched dynamics."""

    metadata = {"render_modes": []}

    def __init__(self, *, max_speed: float = 0.15, obstacle_radius: float = 0.5, goal_radius: float = 0.2,
                 max_steps: int = 30):
        for name, v in (("max_speed", max_speed), ("obstacle_radius", obstacle_radius), ("goal_radius", goal_radius)):
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not 0 < v < 1:
                raise ValueError(f"{name} must be a number in (0, 1); got {v!r}")
        if isinstance(max_steps, bool) or not isinstance(max_steps, int) or max_steps < 1:
            raise ValueError(f"max_steps must be a positive integer; got {max_steps!r}")
        self.kw = dict(max_speed=float(max_speed), obstacle_radius=float(obstacle_radius),
                       goal_radius=float(goal_radius))
        self.max_steps = max_steps
        self.observation_space = spaces.Box(-BOUND, BOUND, shape=(2,), dtype=np.float64)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float64)
        self._x, self._t = None, 0

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self._x = START + self.np_random.uniform(-0.05, 0.05, 2)
        self._t = 0
        return self._x.copy(), {}

    def step(self, action):
        check_step(self._x is not None, False)
        u = check_continuous_action(action)
        nx, r, arrived = point_routes_step(self._x[None], u[None], **self.kw)
        self._x, self._t = nx[0], self._t + 1
        terminated = bool(arrived[0])
        return self._x.copy(), float(r[0]), terminated, (not terminated) and self._t >= self.max_steps, {}
