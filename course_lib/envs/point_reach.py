"""A FetchReach-like sparse-reward reaching task for a point in the plane."""
from __future__ import annotations

import numbers

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from .episode import check_continuous_action, check_step

__all__ = ["PointReach"]


class PointReach(gym.Env):
    """Move a point to a goal; reward only for being there.

    **Dynamics.** Position :math:`x \\in [-1, 1]^2`; the action :math:`u \\in [-1, 1]^2` is a
    velocity command, :math:`x_{t+1} = \\operatorname{clip}(x_t + v_{\\max} u_t, -1, 1)`.

    **Observation space.** ``Dict`` in the Gymnasium-Robotics goal-env layout:
    ``observation`` (the position), ``achieved_goal`` (the position again: :math:`m(x) = x`)
    and ``desired_goal``, each ``Box(-1, 1, (2,), float64)``.

    **Action space.** ``Box(-1, 1, (2,), float64)``; actions outside are clipped.

    **Reward.** :meth:`compute_reward`: 0 when :math:`\\|x - g\\| \\le` ``radius``, else -1
    (as in FetchReach), vectorised over leading axes so hindsight relabelling can call it on
    batches.

    **Start.** Position and goal uniform in :math:`[-1, 1]^2` (the goal redrawn until it is
    farther than ``radius``); ``reset(options={"state": x, "goal": g})`` fixes them.

    **Episode end.** ``terminated`` on success; ``truncated`` after ``max_steps`` (50) steps.

    Parameters
    ----------
    max_speed : float
        :math:`v_{\\max}`, the largest move per step (default 0.1).
    radius : float
        Success radius (default 0.05).
    max_steps : int
    """

    metadata = {"render_modes": []}

    def __init__(self, *, max_speed: float = 0.1, radius: float = 0.05, max_steps: int = 50):
        for name, v in (("max_speed", max_speed), ("radius", radius)):
            if isinstance(v, bool) or not isinstance(v, numbers.Real) or not 0 < v < 2:
                raise ValueError(f"{name} must be a number in (0, 2); got {v!r}")
        if isinstance(max_steps, bool) or not isinstance(max_steps, numbers.Integral) or max_steps < 1:
            raise ValueError(f"max_steps must be a positive integer; got {max_steps!r}")
        self.max_speed, self.radius, self.max_steps = float(max_speed), float(radius), int(max_steps)
        box = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float64)
        self.observation_space = spaces.Dict({"observation": box, "achieved_goal": box, "desired_goal": box})
        self.action_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float64)
        self._x = self._g = None
        self._t = 0

    def _obs(self):
        return {"observation": self._x.copy(), "achieved_goal": self._x.copy(), "desired_goal": self._g.copy()}

    def _point(self, value, name):
        p = np.asarray(value, dtype=np.float64)
        if p.shape != (2,) or not np.all(np.isfinite(p)) or np.any(np.abs(p) > 1):
            raise ValueError(f"{name} must be a finite point in [-1, 1]^2; got {value!r}")
        return p.copy()

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        options = options or {}
        self._x = self._point(options["state"], "state") if "state" in options else self.np_random.uniform(-1, 1, 2)
        if "goal" in options:
            self._g = self._point(options["goal"], "goal")
        else:
            self._g = self.np_random.uniform(-1, 1, 2)
            while np.linalg.norm(self._g - self._x) <= self.radius:
                self._g = self.np_random.uniform(-1, 1, 2)
        self._t = 0
        return self._obs(), {"is_success": bool(np.linalg.norm(self._x - self._g) <= self.radius)}

    def step(self, action):
        check_step(self._x is not None, False)
        u = check_continuous_action(action)
        self._x = np.clip(self._x + self.max_speed * np.clip(u, -1, 1), -1.0, 1.0)
        self._t += 1
        reward = float(self.compute_reward(self._x, self._g, {}))
        terminated = reward == 0.0
        truncated = (not terminated) and self._t >= self.max_steps
        return self._obs(), reward, terminated, truncated, {"is_success": terminated}

    def compute_reward(self, achieved_goal, desired_goal, info=None):
        """0 where ``||achieved - desired|| <= radius``, else -1; shapes (..., 2) -> (...)."""
        d = np.linalg.norm(np.asarray(achieved_goal, float) - np.asarray(desired_goal, float), axis=-1)
        return np.where(d <= self.radius, 0.0, -1.0)
