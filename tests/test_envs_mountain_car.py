import re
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
            obs, _, term, trunc, _ = env.step(t % 2)
            out.append(obs)
            if term or trunc:                     # stepping an ended episode is an error: start again
                out.append(env.reset()[0])
        return np.array(out)
    np.testing.assert_array_equal(rollout(5), rollout(5))
    assert not np.array_equal(rollout(5), rollout(6))


@pytest.mark.parametrize("kwargs, msg", [
    ({"actions": 4}, r"actions must be 2 \(thesis: \{-1, \+1\}\) or 3"),
    ({"max_steps": -1}, "max_steps must be an integer >= 1; got -1"),
    ({"max_steps": 2.5}, "max_steps must be an integer >= 1; got 2.5"),
    ({"actions": True}, r"actions must be 2"),
    ({"render_mode": "human"}, "render_mode must be one of None, 'rgb_array'"),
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


def test_stepping_after_the_end_raises_until_reset():
    from course_lib.envs.episode import ENDED

    env = MountainCar()
    env.reset(options={"state": (0.49, 0.07)})
    assert env.step(1)[2]                                   # terminated
    with pytest.raises(RuntimeError, match=re.escape(ENDED)):
        env.step(1)                                         # (it used to pay +1 again, terminated=True)
    env.reset(options={"state": (-0.52, 0.0)})
    for _ in range(200):
        *_, trunc, _ = env.step(1)
    assert trunc
    with pytest.raises(RuntimeError, match="has ended"):
        env.step(1)
    env.reset(seed=1)
    env.step(0)                                             # a reset clears it


@pytest.mark.parametrize("options, msg", [
    ({"state": (0.1,)}, r"state must have shape \(2,\)"),
    ({"state": (np.nan, 0.0)}, "state must be finite"),
    ({"state": (0.0, 0.08)}, "state must satisfy"),
    ({"start": (0.0, 0.0)}, "options must be None or a dict with the key 'state'"),
])
def test_bad_reset_options(options, msg):
    with pytest.raises(ValueError, match=msg):
        MountainCar().reset(options=options)


def test_bad_actions():
    env = MountainCar()
    env.reset(seed=0)
    for bad in (-1, 2, 0.5, True, "1"):
        with pytest.raises(ValueError, match="action must be an integer"):
            env.step(bad)


def test_batch_is_a_batch_env():
    from gymnasium.vector import AutoresetMode

    from course_lib.envs import MountainCarBatch
    from course_lib.envs.batched import BatchEnv
    from course_lib.envs.episode import NOT_RESET

    b = MountainCarBatch(3, actions=3, rng=0)
    assert isinstance(b, BatchEnv) and b.num_envs == b.n_envs == 3
    assert b.metadata["autoreset_mode"] == AutoresetMode.SAME_STEP
    assert b.action_space.shape == (3,) and b.observation_space.shape == (3, 2)
    with pytest.raises(RuntimeError, match=re.escape(NOT_RESET)):
        b.step(np.zeros(3, int))
    state = np.array([[0.0, 0.01], [-0.5, 0.0], [0.3, -0.02]])
    obs, info = b.reset(options={"state": state})
    np.testing.assert_array_equal(obs, state) and info == {}
    with pytest.raises(TypeError, match="state"):
        b.reset(state=state)                       # the older spelling is gone: options={"state": ...}
    with pytest.raises(ValueError, match=r"state must satisfy .* \(row 1\)"):
        b.reset(options={"state": [[0.0, 0.0], [0.7, 0.0], [0.0, 0.0]]})
    for kw, msg in (({"n_envs": 2.5}, "n_envs must be an integer >= 1"),
                    ({"autoreset": 1}, "autoreset must be"),
                    ({"autoreset": False, "kernel": "numba"}, "kernel must be 'numpy' when autoreset=False")):
        with pytest.raises(ValueError, match=msg):
            MountainCarBatch(**{"n_envs": 2, **kw})


def test_batch_without_autoreset_runs_one_episode_per_copy():
    from gymnasium.vector import AutoresetMode

    from course_lib.envs import MountainCarBatch
    from course_lib.envs.episode import ENDED

    b = MountainCarBatch(2, autoreset=False)
    assert b.metadata["autoreset_mode"] == AutoresetMode.DISABLED
    assert MountainCarBatch.metadata["autoreset_mode"] == AutoresetMode.SAME_STEP   # the class: untouched
    b.reset(options={"state": [[0.49, 0.07], [-0.52, 0.0]]})
    obs, r, term, trunc, info = b.step(np.array([1, 1]))
    assert term.tolist() == [True, False] and r.tolist() == [1.0, -1.0] and info["episode_length"][0] == 1
    held = obs[0].copy()
    for t in range(2, 201):
        obs, r, term, trunc, info = b.step(np.array([0, 1]))
        np.testing.assert_array_equal(obs[0], held)                  # the ended copy holds still, unpaid
        assert r[0] == 0.0 and not term[0] and not trunc[0]
    assert trunc[1] and info["episode_length"][1] == 200 and b.ended.all()
    with pytest.raises(RuntimeError, match=re.escape(ENDED)):
        b.step(np.array([0, 0]))
    b.reset(seed=0)
    assert not b.ended.any()


def test_step_function_bad_input():
    with pytest.raises(ValueError, match="p must be finite"):
        mountain_car_step(np.nan, 0.0, 1.0)
    with pytest.raises(ValueError, match="p, v and thrust must have broadcastable shapes"):
        mountain_car_step(np.zeros(3), np.zeros(2), 1.0)
    with pytest.raises(ValueError, match=r"thrust must lie in \[-1, 1\]"):
        mountain_car_step(0.0, 0.0, 2.0)
    with pytest.raises(TypeError, match="thrust must be a real array"):
        mountain_car_step(0.0, 0.0, "forward")


def test_starts_bad_input():
    from course_lib.envs.mountain_car import mountain_car_starts

    p, v = mountain_car_starts(5, 0)
    assert p.shape == v.shape == (5,) and (P_MIN <= p).all() and (p < P_MAX).all() and (abs(v) <= V_MAX).all()
    with pytest.raises(TypeError, match="n must be an integer >= 0; got 2.5"):
        mountain_car_starts(2.5, 0)
