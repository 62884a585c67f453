r"""The thesis's mountain car, eqs. (6.6)–(6.7), in single and batched form.

.. math::

    v_{t+1} = \mathrm{bound}[v_t + 0.001\,a_t - 0.0025 \cos(3 p_t)]      \qquad (6.6)

    p_{t+1} = \mathrm{bound}[p_t + v_{t+1}]                                \qquad (6.7)

with :math:`-1.2 \le p \le 0.5`, :math:`-0.07 \le v \le 0.07`.

How this differs from Gymnasium's ``MountainCar-v0`` (same physics constants):

* positions are bounded above at 0.5, where the episode ends (Gymnasium clips at 0.6
  and ends once ``p >= 0.5``), so a terminal observation here has ``p = 0.5``;
* at the left bound the velocity is set to 0 (Gymnasium only zeroes a negative
  velocity; the two coincide because reaching the bound needs ``v <= 0``);
* the reward is -1 per step and **+1 on the step that reaches the top**
  (Gymnasium: -1 always);
* episodes start at a position *and* velocity drawn uniformly over their whole
  ranges (Gymnasium: ``p ~ U[-0.6, -0.4]``, ``v = 0``);
* the default has the thesis's two actions (Gymnasium has three).

Away from the right edge the transition is identical to Gymnasium's, which
``tests/test_envs_mountain_car.py`` checks.
"""
from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ..rng import as_generator
from .batched import check_batch_actions

__all__ = ["MountainCar", "MountainCarBatch", "mountain_car_step",
           "P_MIN", "P_MAX", "V_MAX", "THRUST", "GRAVITY", "MAX_STEPS"]

P_MIN, P_MAX = -1.2, 0.5
V_MAX = 0.07
THRUST, GRAVITY = 0.001, 0.0025
MAX_STEPS = 200
_THRUSTS = {2: np.array([-1.0, 1.0]), 3: np.array([-1.0, 0.0, 1.0])}


def mountain_car_step(p, v, thrust):
    """One step of eqs. (6.6)–(6.7), vectorised.

    Parameters
    ----------
    p, v : float or ndarray, shape (N,)
        Position and velocity.
    thrust : float or ndarray, shape (N,)
        :math:`a_t \\in \\{-1, 0, +1\\}`.

    Returns
    -------
    p_next, v_next : ndarray, shape (N,)
    reached : ndarray of bool, shape (N,)
        ``p_next`` hit the upper bound 0.5 (the goal).
    """
    v_next = np.clip(v + THRUST * thrust - GRAVITY * np.cos(3.0 * p), -V_MAX, V_MAX)  # (6.6)
    p_raw = p + v_next
    p_next = np.clip(p_raw, P_MIN, P_MAX)  # (6.7)
    v_next = np.where(p_raw <= P_MIN, 0.0, v_next)  # hitting the left wall stops the car
    return p_next, v_next, p_raw >= P_MAX


class MountainCar(gym.Env):
    """Mountain car exactly as in the thesis, §6.2.1.

    **Dynamics.** Eqs. (6.6)–(6.7) (see the module docstring).

    **Observation space.** ``Box([-1.2, -0.07], [0.5, 0.07], float64)``: ``(p, v)``.

    **Action space.** ``Discrete(2)``: 0 → reverse thrust (-1), 1 → forward thrust (+1).
    With ``actions=3``: ``Discrete(3)``, 0 → -1, 1 → 0, 2 → +1 (the Q-learning variant
    of §6.2.2).

    **Reward.** -1 per step, +1 on the step that reaches ``p = 0.5``.

    **Start.** ``p ~ U[-1.2, 0.5)``, ``v ~ U[-0.07, 0.07]``; ``reset(options={"state":
    (p, v)})`` starts from a given state.

    **Episode end.** ``terminated`` when ``p`` reaches 0.5; ``truncated`` after
    ``max_steps`` (200) steps.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 30}

    def __init__(self, actions: int = 2, *, max_steps: int = MAX_STEPS, render_mode=None):
        if actions not in _THRUSTS:
            raise ValueError(f"actions must be 2 (thesis: {{-1, +1}}) or 3 (Q-learning: {{-1, 0, +1}}); got {actions!r}")
        if isinstance(max_steps, bool) or not isinstance(max_steps, (int, np.integer)) or max_steps < 1:
            raise ValueError(f"max_steps must be a positive integer; got {max_steps!r}")
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array'; got {render_mode!r}")
        self.thrusts = _THRUSTS[actions]
        self.max_steps = int(max_steps)
        self.render_mode = render_mode
        self.action_space = spaces.Discrete(actions)
        self.observation_space = spaces.Box(np.array([P_MIN, -V_MAX]), np.array([P_MAX, V_MAX]), dtype=np.float64)
        self.state = None
        self._t = 0

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        if options and "state" in options:
            p, v = map(float, options["state"])
            if not (P_MIN <= p < P_MAX and -V_MAX <= v <= V_MAX):
                raise ValueError(f"state must satisfy -1.2 <= p < 0.5 and |v| <= 0.07; got {(p, v)}")
        else:
            p = self.np_random.uniform(P_MIN, P_MAX)
            v = self.np_random.uniform(-V_MAX, V_MAX)
        self.state = np.array([p, v])
        self._t = 0
        return self.state.copy(), {}

    def step(self, action):
        if self.state is None:
            raise RuntimeError("call reset() before step()")
        if not self.action_space.contains(action):
            raise ValueError(f"action must be an integer in [0, {self.action_space.n}); got {action!r}")
        p, v, reached = mountain_car_step(self.state[0], self.state[1], self.thrusts[int(action)])
        self.state = np.array([float(p), float(v)])
        self._t += 1
        terminated = bool(reached)
        truncated = (not terminated) and self._t >= self.max_steps
        return self.state.copy(), (1.0 if terminated else -1.0), terminated, truncated, {}

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        img = np.full((100, 170, 3), 255, dtype=np.uint8)
        xs = np.linspace(P_MIN, P_MAX, 170)
        ys = (70 - 25 * np.sin(3 * xs)).astype(int)
        img[ys, np.arange(170)] = 0
        if self.state is not None:
            x = int((self.state[0] - P_MIN) / (P_MAX - P_MIN) * 169)
            y = ys[x]
            img[max(y - 6, 0):y, max(x - 3, 0):x + 4] = (200, 30, 30)
        return img


class MountainCarBatch:
    """``n_envs`` independent thesis mountain cars stepped as one array computation.

    Same dynamics, rewards and episode rules as :class:`MountainCar`; an episode that
    ends is restarted in the same call (*same-step* auto-reset), its last observation
    kept in ``info["final_obs"]``.

    Parameters
    ----------
    n_envs : int
    actions : {2, 3}
    max_steps : int
    rng : None, int or numpy.random.Generator
    kernel : {"numba", "numpy"}
        ``"numpy"`` steps with :func:`mountain_car_step` (the readable reference);
        ``"numba"`` (default) with the compiled twin in ``_mountain_car_kernel`` —
        the same arithmetic in one loop, about 4x faster at 100 cars (same results
        to round-off, tested).

    Attributes
    ----------
    p, v : ndarray, shape (n_envs,)
        Current state of each copy.
    t : ndarray of int, shape (n_envs,)
        Steps taken in the current episode.

    ==================  ==============  =================================================
    ``step`` returns    shape           meaning
    ==================  ==============  =================================================
    ``obs``             (n_envs, 2)     ``(p, v)`` after auto-reset
    ``reward``          (n_envs,)       -1, or +1 on reaching the goal
    ``terminated``      (n_envs,)       reached ``p = 0.5``
    ``truncated``       (n_envs,)       hit ``max_steps``
    ``info``            dict            ``final_obs`` (n_envs, 2), ``episode_length`` (n_envs,)
    ==================  ==============  =================================================
    """

    def __init__(self, n_envs: int, actions: int = 2, *, max_steps: int = MAX_STEPS, rng=None,
                 kernel: str = "numba"):
        if isinstance(n_envs, bool) or not isinstance(n_envs, (int, np.integer)) or n_envs < 1:
            raise ValueError(f"n_envs must be a positive integer; got {n_envs!r}")
        if kernel not in ("numba", "numpy"):
            raise ValueError(f"kernel must be 'numba' or 'numpy'; got {kernel!r}")
        self.kernel = kernel
        self.single = MountainCar(actions, max_steps=max_steps)  # validates actions/max_steps
        self.n_envs, self.thrusts, self.max_steps = int(n_envs), self.single.thrusts, self.single.max_steps
        self.single_observation_space = self.single.observation_space
        self.single_action_space = self.single.action_space
        self.rng = as_generator(rng)
        self.p = self.v = None
        self.t = np.zeros(self.n_envs, dtype=np.int64)

    def _sample_starts(self, n):
        return self.rng.uniform(P_MIN, P_MAX, n), self.rng.uniform(-V_MAX, V_MAX, n)

    def reset(self, *, seed=None, state=None):
        """Start all copies; ``state`` (n_envs, 2) fixes the starts.  Returns ``(obs, info)``."""
        if seed is not None:
            self.rng = as_generator(seed)
        if state is not None:
            state = np.asarray(state, dtype=float)
            if state.shape != (self.n_envs, 2):
                raise ValueError(f"state must have shape (n_envs, 2) = {(self.n_envs, 2)}; got {state.shape}")
            self.p, self.v = state[:, 0].copy(), state[:, 1].copy()
        else:
            self.p, self.v = self._sample_starts(self.n_envs)
        self.t[:] = 0
        return np.stack([self.p, self.v], axis=1), {}

    def step(self, actions):
        if self.p is None:
            raise RuntimeError("call reset() before step()")
        if self.kernel == "numba":
            return self._step_compiled(actions)
        actions = check_batch_actions(actions, self.n_envs, len(self.thrusts))
        self.p, self.v, terminated = mountain_car_step(self.p, self.v, self.thrusts[actions])
        self.t += 1
        truncated = ~terminated & (self.t >= self.max_steps)
        reward = np.where(terminated, 1.0, -1.0)
        final_obs = np.stack([self.p, self.v], axis=1)
        info = {"final_obs": final_obs, "episode_length": np.where(terminated | truncated, self.t, 0)}
        done = terminated | truncated
        if done.any():
            self.p[done], self.v[done] = self._sample_starts(int(done.sum()))
            self.t[done] = 0
        return np.stack([self.p, self.v], axis=1), reward, terminated, truncated, info

    def _step_compiled(self, actions):
        from ._mountain_car_kernel import step_kernel

        a = np.asarray(actions)
        if a.shape != (self.n_envs,) or a.dtype.kind not in "iu":
            check_batch_actions(a, self.n_envs, len(self.thrusts))            # raises, with the standard message
        n = self.n_envs
        obs, reward, lengths = np.empty((n, 2)), np.empty(n), np.empty(n, dtype=np.int64)
        terminated, truncated = np.empty(n, dtype=bool), np.empty(n, dtype=bool)
        n_done = step_kernel(self.p, self.v, self.t, a, self.thrusts, self.max_steps, obs, reward, terminated,
                             truncated, lengths)
        if n_done < 0:
            check_batch_actions(a, self.n_envs, len(self.thrusts))            # raises: an action out of range
        info = {"final_obs": obs, "episode_length": lengths}
        obs = obs.copy()
        if n_done:
            done = np.flatnonzero(lengths)                                    # the same copies, in the same order
            p0, v0 = self._sample_starts(n_done)
            self.p[done], self.v[done], self.t[done] = p0, v0, 0
            obs[done, 0], obs[done, 1] = p0, v0
        return obs, reward, terminated, truncated, info
