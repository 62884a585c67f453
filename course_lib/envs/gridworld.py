"""A grid world drawn from an ASCII map, with its exact finite MDP.

Used by the MDP chapter (solve it three ways) and, goal-conditioned, by the
hindsight chapter.
"""
from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from .._checks import check_bool, check_index, check_int, check_real
from ..mdp import FiniteMDP
from .episode import check_step

__all__ = ["GridWorld", "DEFAULT_MAP", "BARRIER_MAP", "MOVES", "ACTION_NAMES"]

#: Row/column offsets of the four actions: 0 north, 1 east, 2 south, 3 west.
MOVES = np.array([(-1, 0), (0, 1), (1, 0), (0, -1)])
ACTION_NAMES = ["N", "E", "S", "W"]

DEFAULT_MAP = """
#########
#S..#...#
#...#.#G#
#.....#.#
#...#...#
#########
"""

#: The talk's navigation example: a goal behind a wall, north of the start.
BARRIER_MAP = """
#########
#...G...#
#.#####.#
#.......#
#...S...#
#.......#
#########
"""


class GridWorld(gym.Env):
    """Deterministic or slippery grid navigation from an ASCII map.

    **Map.** ``#`` is a wall, ``.`` a free cell, ``S`` a start cell (any number; if
    none, every non-goal free cell is a start), ``G`` a goal cell (absorbing).  The
    outer border must be walls.  Free cells are numbered row by row; that index is
    the state.

    **Dynamics.** Actions ``0..3`` = north, east, south, west.  With probability
    ``1 - slip`` the intended move is made; with probability ``slip`` a move is drawn
    uniformly from the four (so the intended one has total probability
    ``1 - 3 slip / 4``).  A move into a wall leaves the agent in place.

    **Observation space.** ``Discrete(n_cells)``: the cell index.  With
    ``goal_conditioned=True`` a ``Dict`` in the Gymnasium-Robotics style with keys
    ``observation``, ``achieved_goal`` (both the current cell) and ``desired_goal``
    (the goal cell), each ``Discrete(n_cells)``.

    **Action space.** ``Discrete(4)``.

    **Reward.** ``goal_reward`` on the step that enters a goal cell, ``step_reward``
    on every other step.  Goal-conditioned, see :meth:`compute_reward`.

    **Start.** A start cell drawn uniformly from ``S`` cells.  Goal-conditioned, the
    goal is drawn uniformly from the ``G`` cells (or from all free cells other than the
    start if ``goal_anywhere=True``), or given by ``reset(options={"goal": cell})``.

    **Episode end.** ``terminated`` on entering the goal; ``truncated`` after
    ``max_steps`` steps.

    Parameters
    ----------
    grid : str
        The ASCII map (leading/trailing blank lines ignored).
    slip : float
        Probability in ``[0, 1]`` of a uniformly random move.
    step_reward, goal_reward : float
    max_steps : int
    goal_conditioned : bool
    goal_anywhere : bool
        Goal-conditioned only: sample goals from every free cell, not just ``G``.
    render_mode : {None, "ansi"}
    """

    metadata = {"render_modes": ["ansi"], "render_fps": 4}

    def __init__(self, grid: str = DEFAULT_MAP, *, slip: float = 0.0, step_reward: float = 0.0,
                 goal_reward: float = 1.0, max_steps: int = 100, goal_conditioned: bool = False,
                 goal_anywhere: bool = False, render_mode=None):
        if not isinstance(grid, str):
            raise TypeError(f"grid must be an ASCII map string; got {type(grid).__name__}")
        rows = [r for r in grid.strip("\n").split("\n")]
        rows = [r.rstrip() for r in rows if r.strip()]
        if not rows:
            raise ValueError("grid is empty")
        width = max(len(r) for r in rows)
        if any(len(r) != width for r in rows):
            raise ValueError(f"every row of grid must have the same length; got lengths {[len(r) for r in rows]}")
        bad = sorted(set("".join(rows)) - set("#.SG"))
        if bad:
            raise ValueError(f"grid may contain only '#', '.', 'S', 'G'; found {bad}")
        chars = np.array([list(r) for r in rows])
        border = np.concatenate([chars[0], chars[-1], chars[:, 0], chars[:, -1]])
        if (border != "#").any():
            raise ValueError("grid must be enclosed by walls '#' on all four sides")
        slip = check_real("slip", slip, low=0, high=1)
        step_reward, goal_reward = check_real("step_reward", step_reward), check_real("goal_reward", goal_reward)
        max_steps = check_int("max_steps", max_steps)
        goal_conditioned, goal_anywhere = check_bool("goal_conditioned", goal_conditioned), check_bool(
            "goal_anywhere", goal_anywhere)
        if render_mode not in (None, "ansi"):
            raise ValueError(f"render_mode must be None or 'ansi'; got {render_mode!r}")

        self.chars = chars
        self.cells = [tuple(map(int, rc)) for rc in np.argwhere(chars != "#")]  # row-major order
        self.index = {rc: i for i, rc in enumerate(self.cells)}
        self.n_cells = len(self.cells)
        self.goals = [self.index[rc] for rc in self.cells if chars[rc] == "G"]
        starts = [self.index[rc] for rc in self.cells if chars[rc] == "S"]
        self.starts = starts or [i for i in range(self.n_cells) if i not in self.goals]
        if not goal_conditioned and not self.goals:
            raise ValueError("grid needs at least one goal cell 'G' (or use goal_conditioned=True)")
        if goal_conditioned and not goal_anywhere and not self.goals:
            raise ValueError("goal_conditioned without goal_anywhere needs at least one 'G' cell")
        self.slip = float(slip)
        self.step_reward, self.goal_reward = float(step_reward), float(goal_reward)
        self.max_steps = int(max_steps)
        self.goal_conditioned, self.goal_anywhere = bool(goal_conditioned), bool(goal_anywhere)
        self.render_mode = render_mode

        # next_cell[s, a]: the cell reached by a successful move a from s (walls block).
        self.next_cell = np.empty((self.n_cells, 4), dtype=np.int64)
        for s, (r, c) in enumerate(self.cells):
            for a, (dr, dc) in enumerate(MOVES):
                self.next_cell[s, a] = self.index.get((r + dr, c + dc), s)

        self.action_space = spaces.Discrete(4)
        cell_space = spaces.Discrete(self.n_cells)
        if self.goal_conditioned:
            self.observation_space = spaces.Dict(
                {"observation": cell_space, "achieved_goal": cell_space, "desired_goal": spaces.Discrete(self.n_cells)}
            )
        else:
            self.observation_space = cell_space
        self._s = self._goal = None
        self._t, self._ended = 0, False

    # ------------------------------------------------------------ exact model
    def move_probabilities(self) -> np.ndarray:
        """Transition kernel of the *moves*, ignoring goals: shape (S, A, S)."""
        S = self.n_cells
        P = np.zeros((S, 4, S))
        for a in range(4):
            P[np.arange(S), a, self.next_cell[:, a]] += 1.0 - self.slip
            for b in range(4):
                P[np.arange(S), a, self.next_cell[:, b]] += self.slip / 4.0
        return P

    def to_mdp(self, gamma: float = 0.95, *, goal=None) -> FiniteMDP:
        """The exact :class:`~course_lib.mdp.FiniteMDP` of this world.

        Goal cells are absorbing with zero reward; entering one pays ``goal_reward``,
        any other step ``step_reward``.  ``goal`` (a cell index or ``(row, col)``)
        replaces the map's goals, as in a goal-conditioned episode.
        """
        goals = self.goals if goal is None else [self._cell_index(goal, "goal")]
        P = self.move_probabilities()
        is_goal = np.zeros(self.n_cells, dtype=bool)
        is_goal[goals] = True
        R = self.step_reward + (self.goal_reward - self.step_reward) * (P @ is_goal.astype(float))
        P[is_goal] = 0.0
        for g in goals:
            P[g, :, g] = 1.0
        R[is_goal] = 0.0
        names = [f"{r},{c}" for r, c in self.cells]
        return FiniteMDP(P, R, gamma, state_names=names, action_names=ACTION_NAMES)

    def start_distribution(self) -> np.ndarray:
        """Uniform distribution over the start cells, shape (S,)."""
        mu = np.zeros(self.n_cells)
        mu[self.starts] = 1.0 / len(self.starts)
        return mu

    def _cell_index(self, cell, name: str) -> int:
        if isinstance(cell, tuple):
            if cell not in self.index:
                raise ValueError(f"{name} {cell} is not a free cell of the grid")
            return self.index[cell]
        try:
            return check_index(name, cell, self.n_cells, shape=())
        except ValueError:
            raise ValueError(f"{name} must be a cell index in [0, {self.n_cells}) or a free (row, col); "
                             f"got {cell!r}") from None

    # ------------------------------------------------------------ gym API
    def _obs(self):
        if self.goal_conditioned:
            return {"observation": self._s, "achieved_goal": self._s, "desired_goal": self._goal}
        return self._s

    def reset(self, *, seed=None, options=None):
        if seed is not None:
            seed = check_int("seed", seed, low=0)   # Gymnasium's own check would name no argument
        super().reset(seed=seed)
        options = {} if options is None else options
        if not isinstance(options, dict) or set(options) - {"start", "goal"}:
            raise ValueError(f"options must be None or a dict with keys 'start' and/or 'goal'; got {options!r}")
        self._s = int(self.np_random.choice(self.starts)) if "start" not in options \
            else self._cell_index(options["start"], "start")
        if self.goal_conditioned:
            if "goal" in options:
                self._goal = self._cell_index(options["goal"], "goal")
            else:
                pool = self.goals if not self.goal_anywhere else [i for i in range(self.n_cells) if i != self._s]
                self._goal = int(self.np_random.choice(pool))
        self._t, self._ended = 0, False
        return self._obs(), {}

    def step(self, action):
        check_step(self._s is not None, self._ended)
        if isinstance(action, (bool, np.bool_)) or not self.action_space.contains(action):
            raise ValueError(f"action must be an integer in {{0, 1, 2, 3}}; got {action!r}")
        a = int(action)
        if self.slip > 0 and self.np_random.random() < self.slip:
            a = int(self.np_random.integers(4))
        self._s = int(self.next_cell[self._s, a])
        self._t += 1
        goals = [self._goal] if self.goal_conditioned else self.goals
        terminated = self._s in goals
        reward = self.goal_reward if terminated else self.step_reward
        truncated = (not terminated) and self._t >= self.max_steps
        self._ended = terminated or truncated
        return self._obs(), reward, terminated, truncated, {}

    def compute_reward(self, achieved_goal, desired_goal, info=None):
        """Goal-env reward, vectorised: ``goal_reward`` where achieved == desired, else ``step_reward``.

        Parameters
        ----------
        achieved_goal, desired_goal : int or array_like of int, the same shape
            Cell indices in ``[0, n_cells)``.
        info : dict, optional
            Ignored (Gymnasium-Robotics' signature).

        Returns
        -------
        ndarray of float, the shape of ``achieved_goal``
        """
        achieved = np.asarray(check_index("achieved_goal", achieved_goal, self.n_cells))
        desired = np.asarray(check_index("desired_goal", desired_goal, self.n_cells))
        if desired.shape != achieved.shape:
            raise ValueError(f"desired_goal must have the shape of achieved_goal {achieved.shape}; "
                             f"got shape {desired.shape}")
        return np.where(achieved == desired, self.goal_reward, self.step_reward)

    def render(self):
        if self.render_mode != "ansi":
            return None
        chars = self.chars.copy()
        if self.goal_conditioned and self._goal is not None:
            chars[chars == "G"] = "."
            chars[self.cells[self._goal]] = "G"
        if self._s is not None:
            chars[self.cells[self._s]] = "A"
        return "\n".join("".join(r) for r in chars)

    def batch(self, n_envs: int, *, goal=None):
        """``n_envs`` independent copies stepped as one array computation (see :mod:`.batched`)."""
        from .batched import TabularBatchEnv

        goals = self.goals if goal is None else [self._cell_index(goal, "goal")]
        terminal = np.zeros(self.n_cells, dtype=bool)
        terminal[goals] = True
        reward = np.where(terminal[None, None, :], self.goal_reward, self.step_reward) * np.ones((1, 4, 1))
        reward = np.broadcast_to(reward, (self.n_cells, 4, self.n_cells))
        return TabularBatchEnv(self.move_probabilities(), reward, self.start_distribution(), n_envs,
                               terminal=terminal, max_steps=self.max_steps)
