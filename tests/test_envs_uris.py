import warnings

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from course_lib.envs.uris import TABLE_6_1, URISBatch, URISTargetFollowing, uris_parameters


def test_check_env():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(URISTargetFollowing(), skip_render_check=True)


def test_terminal_velocities_under_constant_thrust():
    b = URISBatch(2, rng=0)
    b.reset()
    for _ in range(400):                                  # 40 s >> the time constants 1/0.32 s and 1/1.24 s
        b.step(np.array([0, 2]))
    s, y = uris_parameters()["surge"], uris_parameters()["yaw"]
    np.testing.assert_allclose(b.vel[0, 0], -(s["gamma"] * 60 + s["delta"]) / s["alpha"], rtol=1e-4)
    np.testing.assert_allclose(b.vel[1, 1], -(y["gamma"] * 2 + y["delta"]) / y["alpha"], rtol=1e-4)


def test_table_as_printed_makes_yaw_unstable():
    assert TABLE_6_1["yaw"]["alpha"] > 0 > TABLE_6_1["surge"]["alpha"]
    b = URISBatch(1, params="as_printed", rng=0)
    b.reset()
    rates = []
    for _ in range(30):
        b.step(np.array([2]))
        rates.append(b.vel[0, 1])
    growth = np.log(rates[-1] / rates[-11]) / 1.0          # over the last second
    assert growth == pytest.approx(TABLE_6_1["yaw"]["alpha"], rel=0.05)


def test_reward_episode_length_and_observations():
    b = URISBatch(4, variant="fixed", rng=1)
    obs = b.reset()
    np.testing.assert_allclose(obs[:, 0], np.hypot(20, 20))
    assert np.allclose(np.abs(b.pose[:, :2]), 20) and np.allclose(b.target, 0)
    overs = []
    for _ in range(500):
        obs, r, over = b.step(np.zeros(4, dtype=int))
        overs.append(over)
    assert overs.index(True) == 499 and set(np.unique(r)) <= {0.0, -1.0}
    # the derivative inputs are one-step differences
    d_prev = obs[:, 0].copy()
    obs2, _, _ = b.step(np.zeros(4, dtype=int))
    np.testing.assert_allclose(obs2[:, 2], (obs2[:, 0] - d_prev) / 0.1)


def test_bad_inputs():
    with pytest.raises(ValueError, match="params"):
        uris_parameters("made_up")
    with pytest.raises(ValueError, match="variant"):
        URISBatch(1, variant="moving")
    b = URISBatch(2, rng=0)
    b.reset()
    with pytest.raises(ValueError, match="0..3"):
        b.step(np.array([0, 4]))
    env = URISTargetFollowing()
    with pytest.raises(RuntimeError, match="reset"):
        env.step(0)


def test_set_target_restarts_the_derivative_inputs():
    b = URISBatch(3, variant="random", rng=4)
    b.reset()
    for _ in range(20):
        b.step(np.zeros(3, dtype=int))                  # moving: the derivative inputs are non-zero
    new = np.array([[5.0, 5.0], [-5.0, 0.0], [0.0, 19.0]])
    obs = b.set_target(new)
    np.testing.assert_array_equal(b.target, new)
    np.testing.assert_allclose(obs[:, 0], np.hypot(*(new - b.pose[:, :2]).T))
    np.testing.assert_array_equal(obs[:, 2:], 0.0)      # the jump is not read as a rate of change
    obs2, _, _ = b.step(np.zeros(3, dtype=int))
    np.testing.assert_allclose(obs2[:, 2], (obs2[:, 0] - obs[:, 0]) / 0.1)
    for bad in (np.zeros((2, 2)), np.full((3, 2), np.nan)):
        with pytest.raises(ValueError, match="target"):
            b.set_target(bad)
    with pytest.raises(RuntimeError, match="reset"):
        URISBatch(1).set_target(np.zeros((1, 2)))


def test_half_sets_the_start_geometry():
    from course_lib.envs.uris import URISBatch

    b = URISBatch(64, variant="fixed", half=3.0, rng=0)
    b.reset()
    np.testing.assert_array_equal(np.abs(b.pose[:, :2]), 3.0)
    r = URISBatch(64, variant="random", half=2.0, rng=0)
    r.reset()
    assert np.abs(r.pose[:, :2]).max() <= 2.0 and np.abs(r.target).max() <= 2.0
    for bad in (0.0, -1.0, "20", True):
        with pytest.raises(ValueError, match="half"):
            URISBatch(2, half=bad)
