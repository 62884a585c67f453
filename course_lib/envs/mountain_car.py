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

Inside: :func:`mountain_car_step` (the pure step function: the one implementation of the
physics), :func:`mountain_car_starts` (the start distribution), :class:`MountainCar` (one car,
a :class:`gymnasium.Env`) and :class:`MountainCarBatch` (many cars, a
:class:`~course_lib.envs.batched.BatchEnv`: the one implementation of episodes, restarts and
the 200-step clock, which chapter 9's learners and evaluations step).  Used by chapters 1 and 9.
"""
from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space

from .._checks import check_array, check_bool, check_choice, check_int
from ..rng import as_generator
from .batched import BatchEnv, check_batch_actions
from .episode import ENDED, check_step

__all__ = ["MountainCar", "MountainCarBatch", "mountain_car_step", "mountain_car_starts",
           "P_MIN", "P_MAX", "V_MAX", "THRUST", "GRAVITY", "MAX_STEPS"]

P_MIN, P_MAX = -1.2, 0.5
V_MAX = 0.07
THRUST, GRAVITY = 0.001, 0.0025
MAX_STEPS = 200
_THRUSTS = {2: np.array([-1.0, 1.0]), 3: np.array([-1.0, 0.0, 1.0])}


def mountain_car_step(p, v, thrust):
    """One step of eqs. (6.6)–(6.7), vectorised: the one implementation of the car's physics.

    Parameters
    ----------
    p, v : float or ndarray, shape (N,)
        Position and velocity (finite; broadcastable against each other and ``thrust``).
    thrust : float or ndarray, shape (N,)
        :math:`a_t \\in \\{-1, 0, +1\\}` (any value in :math:`[-1, 1]` is accepted).

    Returns
    -------
    p_next, v_next : ndarray, shape (N,)
    reached : ndarray of bool, shape (N,)
        ``p_next`` hit the upper bound 0.5 (the goal).
    """
    p, v, thrust = check_array("p", p), check_array("v", v), check_array("thrust", thrust)
    try:
        np.broadcast_shapes(p.shape, v.shape, thrust.shape)
    except ValueError:
        raise ValueError(f"p, v and thrust must have broadcastable shapes; got shapes {p.shape}, {v.shape} "
                         f"and {thrust.shape}") from None
    if (np.abs(thrust) > 1).any():
        raise ValueError(f"thrust must lie in [-1, 1]; got values up to {np.abs(thrust).max():g} "
                         "in magnitude")
    return _step(p, v, thrust)


def _step(p, v, thrust):
    """:func:`mountain_car_step` without the argument checks (the batch's inner loop)."""
    # np.minimum(np.maximum(...)) is np.clip without its per-call overhead (the same numbers)
    v_next = np.minimum(np.maximum(v + THRUST * thrust - GRAVITY * np.cos(3.0 * p), -V_MAX), V_MAX)  # (6.6)
    p_raw = p + v_next
    p_next = np.minimum(np.maximum(p_raw, P_MIN), P_MAX)  # (6.7)
    v_next = np.where(p_raw <= P_MIN, 0.0, v_next)  # hitting the left wall stops the car
    return p_next, v_next, p_raw >= P_MAX


def mountain_car_starts(n: int, rng) -> tuple[np.ndarray, np.ndarray]:
    """``n`` start states: ``p ~ U[-1.2, 0.5)`` then ``v ~ U[-0.07, 0.07)``, each of shape (n,).

    The positions are drawn first, then the velocities (the order every record relies on).
    """
    n = check_int("n", n, low=0)
    g = as_generator(rng)
    return g.uniform(P_MIN, P_MAX, n), g.uniform(-V_MAX, V_MAX, n)


def _check_states(state, n: int) -> np.ndarray:
    """Start states (n, 2) inside the box: ``-1.2 <= p < 0.5``, ``|v| <= 0.07``."""
    state = check_array("state", state)
    if state.shape != (n, 2):
        raise ValueError(f"state must have shape (n_envs, 2) = {(n, 2)}; got shape {state.shape}")
    p, v = state[:, 0], state[:, 1]
    bad = ~((P_MIN <= p) & (p < P_MAX) & (np.abs(v) <= V_MAX))
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        where = "" if n == 1 else f" (row {i})"
        got = tuple(map(float, state[i]))
        raise ValueError(f"state must satisfy -1.2 <= p < 0.5 and |v| <= 0.07; got {got}{where}")
    return state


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
    ``max_steps`` (200) steps.  Stepping after either raises ``RuntimeError`` until ``reset()``.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 30}

    def __init__(self, actions: int = 2, *, max_steps: int = MAX_STEPS, render_mode=None):
        if isinstance(actions, (bool, np.bool_)) or actions not in _THRUSTS:
            raise ValueError("actions must be 2 (thesis: {-1, +1}) or 3 (Q-learning: {-1, 0, +1}); "
                             f"got {actions!r}")
        actions = int(actions)
        self.max_steps = check_int("max_steps", max_steps, low=1)
        check_choice("render_mode", render_mode, (None, "rgb_array"))
        self.thrusts = _THRUSTS[actions]
        self.render_mode = render_mode
        self.action_space = spaces.Discrete(actions)
        self.observation_space = spaces.Box(np.array([P_MIN, -V_MAX]), np.array([P_MAX, V_MAX]),
                                            dtype=np.float64)
        self.state = None
        self._t = 0
        self._ended = False

    def reset(self, *, seed=None, options=None):
        """Start an episode; ``options={"state": (p, v)}`` fixes the start.  Returns ``(obs, info)``.

        ``seed`` is None or an integer >= 0 (Gymnasium's rule, checked here so the message names it).
        """
        super().reset(seed=None if seed is None else check_int("seed", seed, low=0))
        state = _state_option(options)
        if state is not None:
            p, v = _check_states(np.reshape(check_array("state", state, (2,)), (1, 2)), 1)[0]
        else:
            p = self.np_random.uniform(P_MIN, P_MAX)
            v = self.np_random.uniform(-V_MAX, V_MAX)
        self.state = np.array([p, v])
        self._t = 0
        self._ended = False
        return self.state.copy(), {}

    def step(self, action):
        """Apply thrust ``action``; returns ``(obs, reward, terminated, truncated, info)``."""
        check_step(self.state is not None, self._ended)
        if isinstance(action, (bool, np.bool_)) or not self.action_space.contains(action):
            raise ValueError(f"action must be an integer in [0, {self.action_space.n}); got {action!r}")
        p, v, reached = _step(self.state[0], self.state[1], self.thrusts[int(action)])
        self.state = np.array([float(p), float(v)])
        self._t += 1
        terminated = bool(reached)
        truncated = (not terminated) and self._t >= self.max_steps
        self._ended = terminated or truncated
        return self.state.copy(), (1.0 if terminated else -1.0), terminated, truncated, {}

    def render(self):
        """An RGB image (100, 170, 3) of the hill and the car when ``render_mode="rgb_array"``, else None."""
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


def _state_option(options):
    """The start state(s) in ``reset``'s ``options`` (``{"state": ...}``), or None."""
    if options is None:
        return None
    if not isinstance(options, dict) or not set(options) <= {"state"}:
        raise ValueError(f"options must be None or a dict with the key 'state'; got {options!r:.80}")
    return options.get("state")


class MountainCarBatch(BatchEnv):
    """``n_envs`` independent thesis mountain cars stepped as one array computation.

    Same dynamics, rewards and episode rules as :class:`MountainCar`.  With ``autoreset=True``
    (``metadata["autoreset_mode"]`` is ``SAME_STEP``) an episode that ends is restarted in
    the same call, from :func:`mountain_car_starts` on the batch's generator, its last
    observation kept in ``info["final_obs"]``.  With ``autoreset=False`` (``DISABLED``) a copy
    whose episode ended holds its final state: later steps leave it unchanged, with reward 0
    and ``terminated``/``truncated`` False (``ended`` marks it), and once every copy has ended
    ``step`` raises ``RuntimeError`` until ``reset()`` -- one episode per copy, no random
    number drawn after the starts.

    Parameters
    ----------
    n_envs : int
    actions : {2, 3}
    max_steps : int
    rng : None, int or numpy.random.Generator
        The starts and restarts are drawn from it (a Generator is used as is, so a learner
        may share it with its own draws).
    kernel : {"numba", "numpy"}, optional
        ``"numpy"`` steps with :func:`mountain_car_step` (the readable reference, bit for bit
        the arithmetic of the records in ``results/``); ``"numba"`` (the default with
        auto-reset) with the compiled twin in ``_mountain_car_kernel`` -- the same
        arithmetic in one loop, about 4x faster at 100 cars (same results to round-off,
        tested).  ``autoreset=False`` steps with NumPy.
    autoreset : bool

    Attributes
    ----------
    p, v : ndarray, shape (n_envs,)
        Current state of each copy.
    t : ndarray of int, shape (n_envs,)
        Steps taken in the current episode.
    ended : ndarray of bool, shape (n_envs,)
        Copies whose episode has ended (always False with auto-reset).

    ==================  ==============  =================================================
    ``step`` returns    shape           meaning
    ==================  ==============  =================================================
    ``obs``             (n_envs, 2)     ``(p, v)`` after auto-reset
    ``reward``          (n_envs,)       -1, or +1 on reaching the goal (0 once ended)
    ``terminated``      (n_envs,)       reached ``p = 0.5`` on this step
    ``truncated``       (n_envs,)       hit ``max_steps`` on this step
    ``info``            dict            ``final_obs`` (n_envs, 2), ``episode_length`` (n_envs,)
    ==================  ==============  =================================================
    """

    metadata = {"autoreset_mode": AutoresetMode.SAME_STEP}

    def __init__(self, n_envs: int, actions: int = 2, *, max_steps: int = MAX_STEPS, rng=None,
                 kernel: str | None = None, autoreset: bool = True):
        self.num_envs = check_int("n_envs", n_envs)
        self.autoreset = check_bool("autoreset", autoreset)
        if kernel is None:
            kernel = "numba" if self.autoreset else "numpy"
        self.kernel = check_choice("kernel", kernel, ("numba", "numpy"))
        if kernel == "numba" and not self.autoreset:
            raise ValueError("kernel must be 'numpy' when autoreset=False; got 'numba'")
        if not self.autoreset:
            self.metadata = {**type(self).metadata, "autoreset_mode": AutoresetMode.DISABLED}
        self.single = MountainCar(actions, max_steps=max_steps)  # validates actions/max_steps
        self.thrusts, self.max_steps = self.single.thrusts, self.single.max_steps
        self.single_observation_space = self.single.observation_space
        self.single_action_space = self.single.action_space
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.rng = as_generator(rng)
        self.p = self.v = None
        self.t = np.zeros(self.num_envs, dtype=np.int64)
        self.ended = np.zeros(self.num_envs, dtype=bool)

    def reset(self, *, seed=None, options=None):
        """Start all copies; ``options={"state": (n_envs, 2)}`` fixes the starts.  Returns ``(obs, info)``.

        ``seed`` (None, int or Generator) replaces the batch's generator.
        """
        if seed is not None:
            self.rng = as_generator(seed, name="seed")
        state = _state_option(options)
        if state is not None:
            state = _check_states(state, self.num_envs)
            self.p, self.v = state[:, 0].copy(), state[:, 1].copy()
        else:
            self.p, self.v = mountain_car_starts(self.num_envs, self.rng)
        self.t[:] = 0
        self.ended[:] = False
        return np.stack([self.p, self.v], axis=1), {}

    def step(self, actions):
        """Step every copy; returns ``(obs, reward, terminated, truncated, info)`` (table above)."""
        self._require_reset(self.p is not None)
        if self.kernel == "numba":
            return self._step_compiled(actions)
        actions = self._actions(actions)
        if not self.autoreset:
            return self._step_held(actions)
        self.p, self.v, terminated = _step(self.p, self.v, self.thrusts[actions])
        self.t += 1
        truncated = ~terminated & (self.t >= self.max_steps)
        reward = np.where(terminated, 1.0, -1.0)
        final_obs = np.stack([self.p, self.v], axis=1)
        done = terminated | truncated
        info = {"final_obs": final_obs, "episode_length": np.where(done, self.t, 0)}
        obs = final_obs.copy()
        if done.any():
            self.p[done], self.v[done] = mountain_car_starts(int(done.sum()), self.rng)
            self.t[done] = 0
            obs[done, 0], obs[done, 1] = self.p[done], self.v[done]
        return obs, reward, terminated, truncated, info

    def _actions(self, actions) -> np.ndarray:
        """``actions`` checked (:func:`check_batch_actions`), with a fast path for a right integer array."""
        a = actions
        if (isinstance(a, np.ndarray) and a.dtype.kind in "iu" and a.shape == (self.num_envs,)
                and 0 <= a.min() and a.max() < len(self.thrusts)):
            return a
        return check_batch_actions(a, self.num_envs, len(self.thrusts))

    def _step_held(self, actions):
        """The ``autoreset=False`` step: ended copies hold still."""
        if self.ended.all():
            raise RuntimeError(ENDED)
        live = ~self.ended
        p2, v2, reached = _step(self.p, self.v, self.thrusts[actions])
        self.p, self.v = np.where(live, p2, self.p), np.where(live, v2, self.v)
        self.t += live
        terminated = live & reached
        truncated = live & ~reached & (self.t >= self.max_steps)
        done = terminated | truncated
        self.ended |= done
        reward = np.where(terminated, 1.0, np.where(live, -1.0, 0.0))
        obs = np.stack([self.p, self.v], axis=1)
        info = {"final_obs": obs.copy(), "episode_length": np.where(done, self.t, 0)}
        return obs, reward, terminated, truncated, info

    def _step_compiled(self, actions):
        from ._mountain_car_kernel import step_kernel

        a = np.asarray(actions)
        if a.shape != (self.num_envs,) or a.dtype.kind not in "iu":
            check_batch_actions(a, self.num_envs, len(self.thrusts))          # raises, the standard message
        n = self.num_envs
        obs, reward, lengths = np.empty((n, 2)), np.empty(n), np.empty(n, dtype=np.int64)
        terminated, truncated = np.empty(n, dtype=bool), np.empty(n, dtype=bool)
        n_done = step_kernel(self.p, self.v, self.t, a, self.thrusts, self.max_steps, obs, reward, terminated,
                             truncated, lengths)
        if n_done < 0:
            check_batch_actions(a, self.num_envs, len(self.thrusts))          # raises: an action out of range
        info = {"final_obs": obs, "episode_length": lengths}
        obs = obs.copy()
        if n_done:
            done = np.flatnonzero(lengths)                                    # the same copies, same order
            p0, v0 = mountain_car_starts(n_done, self.rng)
            self.p[done], self.v[done], self.t[done] = p0, v0, 0
            obs[done, 0], obs[done, 1] = p0, v0
        return obs, reward, terminated, truncated, info
