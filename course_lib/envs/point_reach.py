r"""A FetchReach-like sparse-reward reaching task for a point in the plane (chapters 10 and 11).

:func:`point_reach_step` is the physics, :math:`x' = \operatorname{clip}(x + v_{\max}
\operatorname{clip}(u, -1, 1), -1, 1)`, batched over leading axes; :class:`PointReach` (the
Gymnasium environment) and every learner in :mod:`course_lib.hindsight` step through it.
"""
from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from .._checks import ArgumentTypeError, check_array, check_int, check_real
from .episode import check_continuous_action, check_step

__all__ = ["PointReach", "point_reach_step"]


def point_reach_step(x, u, max_speed: float) -> np.ndarray:
    r"""PointReach's step :math:`x' = \operatorname{clip}(x + v_{\max}\operatorname{clip}(u, -1, 1), -1, 1)`.

    The action is a velocity command in the box :math:`[-1, 1]^2`; a command outside it is
    clipped to it (so no step is longer than :math:`v_{\max}` per axis), and the new position
    is clipped to the arena :math:`[-1, 1]^2`.

    Parameters
    ----------
    x : array_like, shape (..., 2)
        Positions (any leading batch axes).
    u : array_like, shape (..., 2)
        Velocity commands, broadcastable against ``x``.
    max_speed : float
        :math:`v_{\max}`, in (0, 2).

    Returns
    -------
    ndarray of float, the broadcast shape of ``x`` and ``u``
        The next positions.

    >>> point_reach_step([0.0, 0.95], [5.0, 1.0], 0.1).tolist()      # command and wall clipped
    [0.1, 1.0]
    """
    max_speed = check_real("max_speed", max_speed, low=0.0, high=2.0, low_open=True, high_open=True)
    x, u = _points("x", x), _points("u", u)
    try:
        np.broadcast_shapes(x.shape, u.shape)
    except ValueError:
        raise ValueError(f"u must broadcast against x (shape {x.shape}); got shape {u.shape}") from None
    return np.clip(x + max_speed * np.clip(u, -1.0, 1.0), -1.0, 1.0)


def _points(name: str, p) -> np.ndarray:
    """``p`` as a finite float array whose last axis has length 2."""
    if isinstance(p, np.ndarray) and p.dtype == np.float64:        # the fast path of the learners' loops
        arr = p
        if arr.ndim == 0 or arr.shape[-1] != 2:
            raise ValueError(f"{name} must have shape (..., 2); got shape {arr.shape}")
        if not np.isfinite(arr).all():
            raise ValueError(f"{name} must be finite; got {int((~np.isfinite(arr)).sum())} NaN/inf entries")
        return arr
    arr = check_array(name, p)
    if arr.ndim == 0 or arr.shape[-1] != 2:
        raise ValueError(f"{name} must have shape (..., 2); got shape {arr.shape}")
    return arr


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
        self.max_speed = check_real("max_speed", max_speed, low=0.0, high=2.0, low_open=True, high_open=True)
        self.radius = check_real("radius", radius, low=0.0, high=2.0, low_open=True, high_open=True)
        self.max_steps = check_int("max_steps", max_steps)
        box = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float64)
        self.observation_space = spaces.Dict({"observation": box, "achieved_goal": box, "desired_goal": box})
        self.action_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float64)
        self._x = self._g = None
        self._t = 0
        self._ended = False

    def _obs(self):
        return {"observation": self._x.copy(), "achieved_goal": self._x.copy(),
                "desired_goal": self._g.copy()}

    def _point(self, value, name):
        try:
            p = np.asarray(value, dtype=np.float64)
        except (TypeError, ValueError):
            raise ArgumentTypeError(f"{name} must be a finite point in [-1, 1]^2; got {value!r}") from None
        if p.shape != (2,) or not np.all(np.isfinite(p)) or np.any(np.abs(p) > 1):
            raise ValueError(f"{name} must be a finite point in [-1, 1]^2; got {value!r}")
        return p.copy()

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Start an episode: ``(obs, {"is_success": bool})``; ``options`` may fix ``"state"``, ``"goal"``."""
        if seed is not None:
            check_int("seed", seed, low=0)
        if options is not None and not isinstance(options, dict):
            raise ArgumentTypeError(f"options must be a dict or None; got {options!r}")
        unknown = set(options or {}) - {"state", "goal"}
        if unknown:
            raise ValueError(f"options may contain only 'state' and 'goal'; got {sorted(map(str, unknown))}")
        super().reset(seed=seed)
        options = options or {}
        if "state" in options:
            self._x = self._point(options["state"], "state")
        else:
            self._x = self.np_random.uniform(-1, 1, 2)
        if "goal" in options:
            self._g = self._point(options["goal"], "goal")
        else:
            self._g = self.np_random.uniform(-1, 1, 2)
            while np.linalg.norm(self._g - self._x) <= self.radius:
                self._g = self.np_random.uniform(-1, 1, 2)
        self._t = 0
        self._ended = False
        return self._obs(), {"is_success": bool(np.linalg.norm(self._x - self._g) <= self.radius)}

    def step(self, action):
        """One move (:func:`point_reach_step`); after the episode ends, ``RuntimeError`` until reset."""
        check_step(self._x is not None, self._ended)
        u = check_continuous_action(action)
        self._x = point_reach_step(self._x, u, self.max_speed)
        self._t += 1
        reward = float(self.compute_reward(self._x, self._g, {}))
        terminated = reward == 0.0
        truncated = (not terminated) and self._t >= self.max_steps
        self._ended = terminated or truncated
        return self._obs(), reward, terminated, truncated, {"is_success": terminated}

    def compute_reward(self, achieved_goal, desired_goal, info: dict | None = None) -> np.ndarray:
        """0 where ``||achieved - desired|| <= radius``, else -1; shapes (..., 2) -> (...) (broadcast)."""
        a, d = _points("achieved_goal", achieved_goal), _points("desired_goal", desired_goal)
        try:
            np.broadcast_shapes(a.shape, d.shape)
        except ValueError:
            raise ValueError(f"desired_goal must broadcast against achieved_goal (shape {a.shape}); "
                             f"got shape {d.shape}") from None
        d = np.linalg.norm(a - d, axis=-1)
        return np.where(d <= self.radius, 0.0, -1.0)
