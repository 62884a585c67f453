import warnings

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from course_lib.envs import PointRoutes, point_routes_step
from course_lib.envs.point_routes import GOAL, geodesic_distance


def test_check_env():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(PointRoutes(), skip_render_check=True)


def test_progress_reward_telescopes_and_arrival_bonus():
    # up the free side: rewards sum to the geodesic distance covered, plus 1 on arrival
    x0 = np.array([[0.8, -1.0]])
    x, total = x0, 0.0
    for _ in range(40):
        x, r, arrived = point_routes_step(x, [[-0.35, 1.0]])
        total += r[0]
        if arrived[0]:
            break
    assert arrived[0]
    np.testing.assert_allclose(total, geodesic_distance(x0[0]) - geodesic_distance(x[0]) + 1.0)


def test_geodesic_distance_known_values_and_continuity():
    # from the start: two tangents of length sqrt(1 - R^2) and an arc of angle pi - 2 arccos(R)
    R = 0.5
    assert geodesic_distance([0.0, -1.0]) == pytest.approx(2 * np.sqrt(1 - R ** 2) + R * (np.pi - 2 * np.arccos(R)))
    assert geodesic_distance([1.0, 0.0]) == pytest.approx(np.sqrt(2.0))          # the segment misses the disc
    assert geodesic_distance(GOAL) == 0.0
    rng = np.random.default_rng(0)
    x = rng.uniform(-1.5, 1.5, (20000, 2))
    x = x[np.linalg.norm(x, axis=1) > R]
    step = rng.normal(0, 1e-5, x.shape)
    ok = np.linalg.norm(x + step, axis=1) > R
    change = np.abs(geodesic_distance(x[ok] + step[ok]) - geodesic_distance(x[ok]))
    assert change.max() <= np.linalg.norm(step[ok], axis=1).max() * 1.0001     # 1-Lipschitz, as a distance is
    assert np.all(geodesic_distance(x) >= np.linalg.norm(x - GOAL, axis=1) - 1e-12)


def test_obstacle_pushes_back_to_its_edge():
    x, r, _ = point_routes_step([[0.0, -0.55]], [[0.0, 1.0]])        # would enter the disc
    np.testing.assert_allclose(np.linalg.norm(x[0]), 0.5)
    x2, _, _ = point_routes_step(x, [[0.0, 1.0]])                      # pushing straight in: stuck, no progress
    np.testing.assert_allclose(x2, x)
    assert point_routes_step(x, [[0.0, 1.0]])[1][0] == pytest.approx(0.0, abs=1e-12)


def test_mirror_symmetry_of_the_two_routes():
    rng = np.random.default_rng(0)
    x, u = rng.uniform(-1.4, 1.4, (200, 2)), rng.uniform(-1, 1, (200, 2))
    flip = np.array([-1.0, 1.0])
    a, ra, _ = point_routes_step(x, u)
    b, rb, _ = point_routes_step(x * flip, u * flip)
    np.testing.assert_allclose(a * flip, b)
    np.testing.assert_allclose(ra, rb)


def test_truncation_and_bad_inputs():
    env = PointRoutes(max_steps=3)
    env.reset(seed=0)
    flags = [env.step(np.zeros(2))[3] for _ in range(3)]
    assert flags == [False, False, True]
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(3))
    with pytest.raises(ValueError, match="max_speed"):
        PointRoutes(max_speed=2.0)
    with pytest.raises(ValueError, match="max_steps"):
        PointRoutes(max_steps=0)
    with pytest.raises(RuntimeError, match="reset"):
        PointRoutes().step(np.zeros(2))


def test_stepping_after_the_episode_ended_raises_until_reset():
    from course_lib.envs.episode import ENDED
    env = PointRoutes(max_steps=200)
    env.reset(seed=0)
    env._x = GOAL + np.array([0.0, -0.25])                  # one step below the goal
    _, r, terminated, truncated, _ = env.step(np.array([0.0, 1.0]))
    assert terminated and not truncated and r > 1.0
    with pytest.raises(RuntimeError, match="episode has ended") as err:
        env.step(np.zeros(2))                              # no second goal reward
    assert str(err.value) == ENDED
    env.reset(seed=1)
    env.step(np.zeros(2))                                  # a new episode steps again
    env = PointRoutes(max_steps=1)
    env.reset(seed=0)
    assert env.step(np.zeros(2))[3]
    with pytest.raises(RuntimeError, match="episode has ended"):
        env.step(np.zeros(2))


def test_batch_follows_the_pure_step_and_freezes_ended_copies():
    from course_lib.envs import PointRoutesBatch
    from course_lib.envs.batched import BatchEnv
    from course_lib.envs.point_routes import START
    from gymnasium.vector import AutoresetMode
    batch = PointRoutesBatch(3, max_steps=4)
    assert isinstance(batch, BatchEnv) and batch.num_envs == 3
    assert batch.metadata["autoreset_mode"] == AutoresetMode.DISABLED
    with pytest.raises(RuntimeError, match=r"call reset\(\) before step\(\)"):
        batch.step(np.zeros((3, 2)))
    g, g_copy = np.random.default_rng(5), np.random.default_rng(5)
    obs, info = batch.reset(seed=g)                          # a Generator is used as is
    np.testing.assert_array_equal(obs, START + g_copy.uniform(-0.05, 0.05, (3, 2)))
    assert g.random() == g_copy.random()
    def towards_goal(x):                                    # right of the disc first, then up to the goal
        u = np.where((x[:, :1] < 0.7) & (x[:, 1:] < 0.3), [[1.0, 0.3]], GOAL - x)
        return u / np.maximum(np.abs(u).max(axis=1, keepdims=True), 1e-12)
    ended_at = None
    for t in range(4):
        x0 = batch.x.copy()
        u = np.vstack([towards_goal(x0[:1]), np.zeros((2, 2))]) if t == 0 else np.zeros((3, 2))
        x, r, term, trunc, _ = batch.step(u)
        ex, er, earr = point_routes_step(x0, u)             # a running copy follows the pure step
        np.testing.assert_allclose(x[1:], ex[1:])
        np.testing.assert_allclose(r[1:], er[1:])
    assert trunc.tolist() == [True, True, True]             # truncated at max_steps = 4
    batch = PointRoutesBatch(2, rng=0)
    batch.reset()
    for t in range(60):
        x0 = batch.x.copy()
        u = towards_goal(x0)
        x, r, term, trunc, _ = batch.step(u)
        if ended_at is None:
            ex, er, earr = point_routes_step(x0, u)
            np.testing.assert_allclose(x, ex)
            np.testing.assert_allclose(r, er)
            if term.any():
                assert term.all() and r.min() > 1.0          # same start region, same route: both arrive
                ended_at, x_end = t, x.copy()
        else:                                               # ended copies stay ended: same obs, no reward, no flags
            np.testing.assert_array_equal(x, x_end)
            assert (r == 0).all() and not term.any() and not trunc.any()
    assert ended_at is not None and ended_at < 50


def test_bad_inputs_of_the_step_and_the_batch():
    from course_lib.envs import PointRoutesBatch
    with pytest.raises(ValueError, match="x and u must both have shape"):
        point_routes_step(np.zeros((2, 2)), np.zeros((3, 2)))
    with pytest.raises(ValueError, match="x must be finite"):
        point_routes_step([[np.nan, 0.0]], [[0.0, 0.0]])
    with pytest.raises(ValueError, match="goal_radius"):
        point_routes_step([[0.0, -1.0]], [[0.0, 0.0]], goal_radius=0.0)
    with pytest.raises(ValueError, match="radius"):
        geodesic_distance([0.0, -1.0], radius=1.0)
    with pytest.raises(ValueError, match=r"shape \(\.\.\., 2\)"):
        geodesic_distance([0.0, -1.0, 0.0])
    with pytest.raises(ValueError, match="n_envs"):
        PointRoutesBatch(0)
    with pytest.raises(TypeError, match="n_envs"):
        PointRoutesBatch(2.5)
    batch = PointRoutesBatch(2)
    batch.reset(seed=0)
    with pytest.raises(ValueError, match=r"actions must have shape \(2, 2\)"):
        batch.step(np.zeros(2))
    with pytest.raises(ValueError, match="options"):
        batch.reset(options={"reset_mask": np.ones(2, bool)})
