import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from course_lib.envs import MountainCar
from course_lib.envs.mountain_car import P_MAX, P_MIN, V_MAX, mountain_car_step


@pytest.mark.parametrize("actions", [2, 3])
def test_check_env(actions):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(MountainCar(actions), skip_render_check=True)


def test_spaces_follow_the_thesis():
    env = MountainCar()
    assert env.action_space.n == 2 and env.thrusts.tolist() == [-1.0, 1.0]
    assert MountainCar(actions=3).thrusts.tolist() == [-1.0, 0.0, 1.0]
    np.testing.assert_array_equal(env.observation_space.low, [-1.2, -0.07])
    np.testing.assert_array_equal(env.observation_space.high, [0.5, 0.07])


def test_transition_equals_gymnasium_mountain_car_v0():
    """Eqs. (6.6)-(6.7) are Gymnasium's physics: compare from the same state and thrust."""
    rng = np.random.default_rng(0)
    ours = MountainCar(actions=3)
    ref = gym.make("MountainCar-v0").unwrapped
    ref.reset(seed=0)
    n_compared = 0
    for _ in range(3000):
        p, v = rng.uniform(P_MIN, P_MAX), rng.uniform(-V_MAX, V_MAX)
        if rng.random() < 0.1:
            p = P_MIN  # exercise the left wall
        a = int(rng.integers(3))
        ours.reset(options={"state": (p, v)})
        ref.state = np.array([p, v])
        (p1, v1), r1, term1, _, _ = ours.step(a)
        (p2, v2), _, term2, _, _ = ref.step(a)
        assert term1 == term2
        if not term2:  # Gymnasium lets p pass 0.5 on the terminal step; we bound it
            assert p1 == pytest.approx(p2, abs=1e-7) and v1 == pytest.approx(v2, abs=1e-7)
            n_compared += 1
        else:
            assert p1 == P_MAX and r1 == 1.0
    assert n_compared > 2500


def test_left_wall_resets_velocity():
    p, v, reached = mountain_car_step(-1.19, -0.07, -1.0)
    assert p == P_MIN and v == 0.0 and not reached


def test_rewards_and_termination():
    env = MountainCar()
    env.reset(options={"state": (0.49, 0.07)})
    obs, r, term, trunc, _ = env.step(1)
    assert term and not trunc and r == 1.0 and obs[0] == P_MAX
    env.reset(options={"state": (-0.5, 0.0)})
    assert env.step(0)[1] == -1.0


def test_truncation_at_200():
    env = MountainCar()
    env.reset(options={"state": (-0.52, 0.0)})
    for t in range(1, 201):
        _, _, term, trunc, _ = env.step(1)  # always forward from rest at the bottom never reaches the top
        assert not term
        assert trunc == (t == 200)


def test_start_distribution_covers_the_box():
    env = MountainCar()
    starts = np.array([env.reset(seed=s)[0] for s in range(2000)])
    assert starts[:, 0].min() < -1.1 and starts[:, 0].max() > 0.4
    assert starts[:, 1].min() < -0.06 and starts[:, 1].max() > 0.06
    # uniform: mean within 4 standard errors of the box centre
    for col, (lo, hi) in enumerate([(P_MIN, P_MAX), (-V_MAX, V_MAX)]):
        se = (hi - lo) / np.sqrt(12 * len(starts))
        assert abs(starts[:, col].mean() - (lo + hi) / 2) < 4 * se


def test_seeded_determinism():
    def rollout(seed):
        env = MountainCar()
        obs, _ = env.reset(seed=seed)
        out = [obs]
        for t in range(50):
            out.append(env.step(t % 2)[0])
        return np.array(out)
    np.testing.assert_array_equal(rollout(5), rollout(5))
    assert not np.array_equal(rollout(5), rollout(6))


@pytest.mark.parametrize("kwargs, msg", [
    ({"actions": 4}, r"actions must be 2 \(thesis: \{-1, \+1\}\) or 3"),
    ({"max_steps": -1}, "max_steps must be a positive integer"),
    ({"render_mode": "human"}, "render_mode must be None or 'rgb_array'"),
])
def test_bad_construction(kwargs, msg):
    with pytest.raises(ValueError, match=msg):
        MountainCar(**kwargs)


def test_bad_step_and_state():
    env = MountainCar()
    with pytest.raises(RuntimeError, match="call reset"):
        env.step(0)
    with pytest.raises(ValueError, match=r"state must satisfy -1.2 <= p < 0.5"):
        env.reset(options={"state": (0.6, 0.0)})
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"action must be an integer in \[0, 2\); got 2"):
        env.step(2)


def test_render_rgb_array():
    env = MountainCar(render_mode="rgb_array")
    env.reset(seed=0)
    img = env.render()
    assert img.shape == (100, 170, 3) and img.dtype == np.uint8
