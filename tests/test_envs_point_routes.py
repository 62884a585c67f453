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
