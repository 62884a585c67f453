import warnings

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from course_lib.envs import PointReach


def test_check_env():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(PointReach(), skip_render_check=True)


def test_dynamics_reward_and_termination_by_hand():
    env = PointReach(max_speed=0.1, radius=0.05)
    obs, info = env.reset(options={"state": [0.0, 0.0], "goal": [0.3, 0.0]})
    assert not info["is_success"]
    for t in range(2):
        obs, r, term, trunc, info = env.step(np.array([1.0, 0.0]))
        assert r == -1.0 and not term
    obs, r, term, trunc, info = env.step(np.array([5.0, 0.0]))      # clipped to speed 0.1
    np.testing.assert_allclose(obs["observation"], [0.3, 0.0])
    assert r == 0.0 and term and info["is_success"]
    np.testing.assert_array_equal(obs["achieved_goal"], obs["observation"])


def test_walls_clip_position():
    env = PointReach()
    env.reset(options={"state": [0.98, -0.99], "goal": [0.0, 0.0]})
    obs, *_ = env.step(np.array([1.0, -1.0]))
    np.testing.assert_array_equal(obs["observation"], [1.0, -1.0])


def test_truncation_and_vectorised_reward():
    env = PointReach(max_steps=3)
    env.reset(options={"state": [0.0, 0.0], "goal": [0.9, 0.9]})
    flags = [env.step(np.zeros(2))[3] for _ in range(3)]
    assert flags == [False, False, True]
    achieved = np.array([[0.0, 0.0], [0.9, 0.88], [0.5, 0.5]])
    assert env.compute_reward(achieved, np.array([0.9, 0.9]), {}).tolist() == [-1.0, 0.0, -1.0]


def test_seeded_determinism():
    def run(seed):
        env = PointReach()
        obs, _ = env.reset(seed=seed)
        rng = np.random.default_rng(0)
        return [env.step(rng.uniform(-1, 1, 2))[0]["observation"] for _ in range(10)], obs["desired_goal"]
    a, b = run(4), run(4)
    np.testing.assert_array_equal(a[0], b[0]) and np.testing.assert_array_equal(a[1], b[1])


@pytest.mark.parametrize("kwargs, msg", [({"max_speed": 0}, "max_speed must be a number in"),
                                         ({"radius": -1}, "radius must be a number in"),
                                         ({"max_steps": 0}, "max_steps must be a positive integer")])
def test_bad_construction(kwargs, msg):
    with pytest.raises(ValueError, match=msg):
        PointReach(**kwargs)


def test_bad_step_and_reset():
    env = PointReach()
    with pytest.raises(RuntimeError, match="call reset"):
        env.step(np.zeros(2))
    with pytest.raises(ValueError, match=r"goal must be a finite point in \[-1, 1\]\^2"):
        env.reset(options={"goal": [2.0, 0.0]})
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"action must be a finite array of shape \(2,\)"):
        env.step(np.array([np.nan, 0.0]))
