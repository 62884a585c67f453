"""Tests for the tile-coded HER baseline on PointReach (course_lib.hindsight.her_reach)."""
import numpy as np
import pytest

from course_lib.envs import PointReach
from course_lib.hindsight import pchid_reach as cont
from course_lib.hindsight import her_reach as hr


def test_action_lattice_reaches_every_goal():
    # the 25 commands move on a lattice of spacing v_max / 2: any point is within (v/2)/sqrt(2) of it
    env = PointReach()
    steps = np.unique(np.round(env.max_speed * hr.ACTIONS[:, 0], 12))
    assert len(hr.ACTIONS) == 25 and np.allclose(np.diff(steps), env.max_speed / 2)
    assert env.max_speed / 2 / np.sqrt(2) < env.radius


def test_tiles_cover_each_point_once_per_tiling():
    tiles = hr.DisplacementTiles(n_tilings=4, width=0.5)
    d = np.random.default_rng(0).uniform(-2, 2, (1000, 2))
    idx = tiles(d)
    assert idx.shape == (1000, 4) and idx.min() >= 0 and idx.max() < tiles.n_features
    per_tiling = tiles.per_side ** 2
    assert np.array_equal(idx // per_tiling, np.broadcast_to(np.arange(4), idx.shape))   # one tile in each tiling
    # points closer than the smallest offset step share tiles in most tilings; far points share none
    assert np.all((tiles(d) == tiles(d + 3.0 * tiles.width * np.sign(-d))).sum(axis=1) == 0)


def test_same_seed_same_weights_and_learning_happens():
    env = PointReach()
    tiles = hr.DisplacementTiles(n_tilings=8, width=0.5)
    w1 = hr.reach_q_learning(env, 800, her=True, tiles=tiles, rng=3)
    w2 = hr.reach_q_learning(env, 800, her=True, tiles=tiles, rng=3)
    assert np.array_equal(w1, w2)
    rng = np.random.default_rng(1)
    x, g = rng.uniform(-1, 1, (400, 2)), rng.uniform(-1, 1, (400, 2))
    untrained = hr.greedy_success(env, np.zeros_like(w1), tiles, x, g)
    assert hr.greedy_success(env, w1, tiles, x, g) > untrained + 0.2


def test_learnt_values_respect_the_return_bounds():
    # every return lies in [-1/(1-gamma), 0]; the learnt Q of visited pairs should too (within a little overshoot)
    env, gamma = PointReach(), 0.9
    tiles = hr.DisplacementTiles(n_tilings=8, width=0.5)
    w = hr.reach_q_learning(env, 400, her=True, gamma=gamma, tiles=tiles, rng=0)
    rng = np.random.default_rng(2)
    x, g = rng.uniform(-1, 1, (500, 2)), rng.uniform(-1, 1, (500, 2))
    q = hr.q_values(w, tiles, x, g)
    assert q.max() <= 1e-9 and q.min() >= -1 / (1 - gamma) - 1e-6


def test_greedy_value_orders_tasks_by_distance():
    # tasks needing more steps get lower greedy values: the Q-function learnt the geometry
    env = PointReach()
    tiles = hr.DisplacementTiles(n_tilings=16, width=0.5)
    w = hr.reach_q_learning(env, 1600, her=True, tiles=tiles, rng=4)
    rng = np.random.default_rng(5)
    x, g = rng.uniform(-1, 1, (2000, 2)), rng.uniform(-1, 1, (2000, 2))
    j = cont.min_steps(env, x, g)
    v = hr.q_values(w, tiles, x, g).max(axis=1)
    means = [v[j == k].mean() for k in (2, 5, 10) if (j == k).any()]
    assert len(means) == 3 and means[0] > means[1] > means[2]


def test_bad_inputs():
    env = PointReach()
    with pytest.raises(TypeError, match="PointReach"):
        hr.reach_q_learning("env", 10, her=True)
    for kw, msg in ((dict(n_episodes=0), "n_episodes"), (dict(batch=0), "batch"), (dict(epsilon=2.0), "epsilon"),
                    (dict(alpha=0.0), "alpha"), (dict(gamma=1.5), "gamma"), (dict(n_relabel=-1), "n_relabel")):
        args = dict(n_episodes=10, her=True) | kw
        with pytest.raises(ValueError, match=msg):
            hr.reach_q_learning(env, **args)
    with pytest.raises(ValueError, match="n_tilings"):
        hr.DisplacementTiles(n_tilings=0)
    with pytest.raises(ValueError, match="width"):
        hr.DisplacementTiles(width=-1.0)
    with pytest.raises(ValueError, match=r"displacements must have shape \(any, 2\)"):
        hr.DisplacementTiles()(np.zeros(3))


def test_divergence_is_reported():
    tiles = hr.DisplacementTiles(n_tilings=2, width=0.5)

    def poison(episodes, w):                     # a NaN written after the first batch ...
        w[0, 0] = np.nan

    with pytest.raises(FloatingPointError, match="reach_q_learning diverged at step 32"):   # ... is caught after the second
        hr.reach_q_learning(PointReach(), 32, her=False, batch=16, tiles=tiles, rng=0, callback=poison)


def test_more_bad_inputs_are_named():
    env, tiles = PointReach(), hr.DisplacementTiles(n_tilings=2)
    w = np.zeros((tiles.n_features, 25))
    x = np.zeros((3, 2))
    for call, exc, msg in (
            (lambda: hr.reach_q_learning(env, 10, her=1), TypeError, "her must be True or False"),
            (lambda: hr.reach_q_learning(env, 10, her=True, tiles="tiles"), TypeError, "tiles must be a Disp"),
            (lambda: hr.reach_q_learning(env, 10, her=True, batch=2.0), TypeError, "batch must be an integer"),
            (lambda: hr.reach_q_learning(env, 10, her=True, callback=1), TypeError, "callback must be callable"),
            (lambda: hr.greedy_success(env, w[:5], tiles, x, x), ValueError, "w must have shape"),
            (lambda: hr.greedy_success(env, w, tiles, x[:0], x[:0]), ValueError, "x0 must hold at least 1"),
            (lambda: hr.greedy_success(env, w, tiles, x, x[:2]), ValueError, "goals must have as many rows"),
            (lambda: hr.greedy_success(env, w, tiles, x, x, max_steps=-1), ValueError, "max_steps must be"),
            (lambda: hr.greedy_success("env", w, tiles, x, x), TypeError, "env must be a PointReach"),
            (lambda: hr.q_values(w, None, x, x), TypeError, "tiles must be a DisplacementTiles"),
            (lambda: hr.DisplacementTiles()(np.full((2, 2), np.nan)), ValueError, "displacements must be finite"),
            (lambda: hr.DisplacementTiles(n_tilings=2.5), TypeError, "n_tilings must be an integer")):
        with pytest.raises(exc, match=msg):
            call()


def test_divergence_by_magnitude_is_reported():
    tiles = hr.DisplacementTiles(n_tilings=2, width=0.5)

    def blow_up(episodes, w):
        w[0, 0] = 1e300

    with pytest.raises(FloatingPointError, match="exceed 1e\\+12 in magnitude; reduce alpha"):
        hr.reach_q_learning(PointReach(), 32, her=False, batch=16, tiles=tiles, rng=0, callback=blow_up)


def test_zero_step_budget_and_zero_relabels():
    env = PointReach(max_steps=5)
    tiles = hr.DisplacementTiles(n_tilings=2, width=0.5)
    w = np.zeros((tiles.n_features, 25))
    x0, goals = np.array([[0.0, 0.0], [0.0, 0.0]]), np.array([[0.01, 0.0], [0.5, 0.0]])
    assert hr.greedy_success(env, w, tiles, x0, goals, max_steps=0) == 0.5     # only the task already there
    # n_relabel = 0 with HER replays the episode's own goal only: the same weights as without HER
    kw = dict(batch=2, sweeps=1, tiles=tiles, rng=1)
    np.testing.assert_array_equal(hr.reach_q_learning(env, 4, her=True, n_relabel=0, **kw),
                                  hr.reach_q_learning(env, 4, her=False, **kw))
