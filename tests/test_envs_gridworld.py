import re
import warnings

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from course_lib.envs import BARRIER_MAP, DEFAULT_MAP, GridWorld

TINY = """
#####
#S.G#
#####
"""


@pytest.mark.parametrize("kwargs", [{}, {"slip": 0.2}, {"goal_conditioned": True},
                                    {"goal_conditioned": True, "goal_anywhere": True, "grid": BARRIER_MAP}])
def test_check_env(kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(GridWorld(**kwargs), skip_render_check=True)


def test_tiny_world_by_hand():
    env = GridWorld(TINY, goal_reward=1.0, step_reward=0.0)
    mdp = env.to_mdp(gamma=0.5)
    # cells 0 (S), 1, 2 (G): from S two steps east, so V*(S) = gamma * 1, V*(1) = 1
    v = mdp.policy_iteration().v
    np.testing.assert_allclose(v, [0.5, 1.0, 0.0])
    obs, _ = env.reset(seed=0)
    assert obs == 0
    assert env.step(1)[:4] == (1, 0.0, False, False)
    assert env.step(1)[:4] == (2, 1.0, True, False)


def test_walls_block():
    env = GridWorld(TINY)
    env.reset(seed=0)
    assert env.step(0)[0] == 0 and env.step(3)[0] == 0  # north and west are walls


def test_to_mdp_matches_sampled_transitions():
    env = GridWorld(DEFAULT_MAP, slip=0.3)
    P = env.move_probabilities()
    s, a, n = 5, 1, 20000
    counts = np.zeros(env.n_cells)
    env.reset(seed=1)
    for _ in range(n):
        env.reset(options={"start": s})          # the same random stream: a start given draws nothing
        counts[env.step(a)[0]] += 1
    p_hat = counts / n
    se = np.sqrt(P[s, a] * (1 - P[s, a]) / n)
    assert np.all(np.abs(p_hat - P[s, a]) <= 4 * se + 1e-12)


def test_goal_is_absorbing_in_mdp():
    mdp = GridWorld(DEFAULT_MAP).to_mdp()
    g = GridWorld(DEFAULT_MAP).goals[0]
    np.testing.assert_array_equal(mdp.P[g, :, g], 1.0)
    np.testing.assert_array_equal(mdp.R[g], 0.0)


def test_seeded_determinism():
    def rollout(seed):
        env = GridWorld(DEFAULT_MAP, slip=0.5)
        obs, _ = env.reset(seed=seed)
        traj = [obs]
        for a in [0, 1, 2, 3] * 10:
            traj.append(env.step(a)[0])
        return traj
    assert rollout(3) == rollout(3)
    assert rollout(3) != rollout(4)


def test_truncation():
    env = GridWorld(TINY, max_steps=3)
    env.reset(seed=0)
    out = [env.step(3) for _ in range(3)]
    assert [o[3] for o in out] == [False, False, True]


def test_goal_conditioned():
    env = GridWorld(BARRIER_MAP, goal_conditioned=True, goal_anywhere=True)
    obs, _ = env.reset(seed=0, options={"goal": (3, 1)})
    assert obs["desired_goal"] == env.index[(3, 1)]
    assert env.compute_reward(np.array([1, 2]), np.array([1, 3]), {}).tolist() == [1.0, 0.0]
    mdp = env.to_mdp(goal=(3, 1))
    assert mdp.P[env.index[(3, 1)], 0, env.index[(3, 1)]] == 1.0


def test_barrier_map_needs_detour():
    env = GridWorld(BARRIER_MAP)
    mdp = env.to_mdp(gamma=0.9)
    v = mdp.policy_iteration().v
    s0 = env.starts[0]
    # goal is 3 rows north but the wall forces a detour of 3 + 2*3 = 9 steps: V = gamma^8
    assert np.isclose(v[s0], 0.9 ** 8)


def test_render_ansi():
    env = GridWorld(TINY, render_mode="ansi")
    env.reset(seed=0)
    assert env.render() == "#####\n#A.G#\n#####"


@pytest.mark.parametrize("grid, kwargs, exc, msg", [
    (123, {}, TypeError, "grid must be an ASCII map string"),
    ("", {}, ValueError, "grid is empty"),
    ("###\n#S.G#\n#####", {}, ValueError, "same length"),
    ("#####\n#SxG#\n#####", {}, ValueError, r"only '#', '.', 'S', 'G'; found \['x'\]"),
    ("#####\n.S.G#\n#####", {}, ValueError, "enclosed by walls"),
    ("#####\n#S..#\n#####", {}, ValueError, "needs at least one goal cell"),
    (TINY, {"slip": 1.5}, ValueError, r"slip must satisfy 0 <= slip <= 1; got 1.5"),
    (TINY, {"max_steps": 0}, ValueError, "max_steps must be an integer >= 1; got 0"),
    (TINY, {"render_mode": "human"}, ValueError, "render_mode must be None or 'ansi'"),
])
def test_bad_construction(grid, kwargs, exc, msg):
    with pytest.raises(exc, match=msg):
        GridWorld(grid, **kwargs)


def test_bad_step_and_goal():
    env = GridWorld(TINY)
    with pytest.raises(RuntimeError, match="call reset"):
        env.step(0)
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"action must be an integer in \{0, 1, 2, 3\}; got 7"):
        env.step(7)
    with pytest.raises(ValueError, match=r"goal \(0, 0\) is not a free cell"):
        env.to_mdp(goal=(0, 0))
    with pytest.raises(ValueError, match=r"goal must be a cell index in \[0, 3\)"):
        env.to_mdp(goal=9)


def test_step_after_the_episode_ended_raises_until_reset():
    """Old: the goal reward with terminated=True on every step after the end. Now: RuntimeError(ENDED)."""
    from gymnasium.utils.env_checker import check_env

    from course_lib.envs.episode import ENDED

    env = GridWorld(TINY, goal_reward=1.0, step_reward=0.0)
    env.reset(seed=0, options={"start": (1, 2)})
    _, r, term, trunc, _ = env.step(1)              # east, into the goal
    assert (r, term, trunc) == (1.0, True, False)
    with pytest.raises(RuntimeError, match=re.escape(ENDED)):
        env.step(1)
    env.reset(seed=0)
    env.step(0)                                     # usable again after reset
    short = GridWorld(TINY, max_steps=1)
    short.reset(seed=0, options={"start": (1, 1)})
    assert short.step(3)[3]                         # truncated
    with pytest.raises(RuntimeError, match=re.escape(ENDED)):
        short.step(3)
    check_env(GridWorld(TINY), skip_render_check=True)
    with pytest.raises(ValueError, match="goal_reward must be a finite real"):
        GridWorld(TINY, goal_reward=np.nan)


def test_bad_arguments_are_named():
    env = GridWorld()
    with pytest.raises(ValueError, match="seed must be an integer >= 0"):
        env.reset(seed=-1)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action must be an integer"):
        env.step(True)
    with pytest.raises(ValueError, match="desired_goal must have the shape"):
        env.compute_reward(np.array([1, 2]), np.array([[1, 2], [1, 2]]))
    with pytest.raises(TypeError, match="achieved_goal must be integer"):
        env.compute_reward(np.array(["a", "b"]), np.array([1, 2]))
