import warnings

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from course_lib.envs import PointReach
from course_lib.envs.episode import ENDED
from course_lib.envs.point_reach import point_reach_step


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


@pytest.mark.parametrize("kwargs, msg", [({"max_speed": 0}, r"max_speed must satisfy 0.0 < max_speed < 2.0"),
                                         ({"radius": -1}, r"radius must satisfy 0.0 < radius < 2.0"),
                                         ({"max_steps": 0}, "max_steps must be an integer >= 1"),
                                         ({"max_steps": 2.5}, "max_steps must be an integer"),
                                         ({"max_speed": float("nan")}, "max_speed must be a finite real"),
                                         ({"radius": "0.1"}, "radius must be a finite real")])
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
    with pytest.raises(ValueError, match="options may contain only"):
        env.reset(options={"start": [0.0, 0.0]})
    with pytest.raises(TypeError, match="options must be a dict"):
        env.reset(options=[0.0, 0.0])
    with pytest.raises(ValueError, match="state must be a finite point"):
        env.reset(options={"state": [0.0, 0.0, 0.0]})


@pytest.mark.parametrize("ending", ["terminated", "truncated"])
def test_stepping_after_the_end_raises_until_reset(ending):
    env = PointReach(max_steps=2)
    goal = [0.1, 0.0] if ending == "terminated" else [0.9, 0.9]
    env.reset(options={"state": [0.0, 0.0], "goal": goal})
    out = [env.step(np.array([1.0, 0.0])) for _ in range(1 if ending == "terminated" else 2)]
    assert out[-1][2 if ending == "terminated" else 3]
    for _ in range(2):                                    # no goal reward paid again, every time
        with pytest.raises(RuntimeError, match=ENDED.replace("(", r"\(").replace(")", r"\)")):
            env.step(np.zeros(2))
    env.reset(options={"state": [0.0, 0.0], "goal": [0.9, 0.9]})
    assert env.step(np.zeros(2))[1] == -1.0


def test_pure_step_is_the_environment_step_batched():
    rng = np.random.default_rng(0)
    x, u = rng.uniform(-1, 1, (4, 3, 2)), rng.uniform(-3, 3, (4, 3, 2))
    nx = point_reach_step(x, u, 0.1)
    assert nx.shape == (4, 3, 2)
    env = PointReach()
    for i in range(4):
        env.reset(options={"state": x[i, 0], "goal": [1.0, 1.0] if x[i, 0, 0] < 0.5 else [-1.0, -1.0]})
        np.testing.assert_array_equal(env.step(u[i, 0])[0]["observation"], nx[i, 0])
    assert np.all(np.abs(nx - x) <= 0.1 + 1e-12)               # never faster than max_speed per axis
    np.testing.assert_array_equal(point_reach_step(x, np.array([0.5, -0.5]), 0.1), point_reach_step(
        x, np.broadcast_to([0.5, -0.5], x.shape), 0.1))        # u broadcasts against x


@pytest.mark.parametrize("call, exc, msg", [
    (lambda: point_reach_step(np.zeros(3), np.zeros(3), 0.1), ValueError, r"x must have shape \(..., 2\)"),
    (lambda: point_reach_step(np.zeros((2, 2)), np.zeros((3, 2)), 0.1), ValueError, "u must broadcast against x"),
    (lambda: point_reach_step(np.zeros(2), [np.nan, 0.0], 0.1), ValueError, "u must be finite"),
    (lambda: point_reach_step(np.zeros(2), np.zeros(2), 0.0), ValueError, "max_speed must satisfy"),
    (lambda: point_reach_step("x", np.zeros(2), 0.1), TypeError, "x must be a real array"),
    (lambda: PointReach().compute_reward(np.zeros((3, 2)), np.zeros((2, 2))), ValueError, "desired_goal must broadcast"),
    (lambda: PointReach().compute_reward(np.zeros(3), np.zeros(3)), ValueError, r"achieved_goal must have shape"),
])
def test_bad_pure_step_and_reward(call, exc, msg):
    with pytest.raises(exc, match=msg):
        call()


@pytest.mark.parametrize("seed, exc", [(1.5, TypeError), ("a", TypeError), (-1, ValueError)])
def test_bad_seed_is_named(seed, exc):
    with pytest.raises(exc, match="seed must be an integer"):
        PointReach().reset(seed=seed)
