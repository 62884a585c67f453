import re
import warnings

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from course_lib.envs.uris import EPISODE_STEPS, TABLE_6_1, URISBatch, URISTargetFollowing, uris_parameters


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
    obs, info = b.reset()
    assert info == {} and b.num_envs == b.n_envs == 4
    np.testing.assert_allclose(obs[:, 0], np.hypot(20, 20))
    assert np.allclose(np.abs(b.pose[:, :2]), 20) and np.allclose(b.target, 0)
    overs = []
    for _ in range(500):
        d_prev = obs[:, 0].copy()
        obs, r, terminated, truncated, _ = b.step(np.zeros(4, dtype=int))
        assert not terminated.any() and truncated.shape == (4,) and len(set(truncated)) == 1
        overs.append(bool(truncated[0]))
    assert overs.index(True) == 499 and set(np.unique(r)) <= {0.0, -1.0}
    # the derivative inputs are one-step differences
    np.testing.assert_allclose(obs[:, 2], (obs[:, 0] - d_prev) / 0.1)


def test_bad_inputs():
    with pytest.raises(ValueError, match="params"):
        uris_parameters("made_up")
    with pytest.raises(ValueError, match="variant"):
        URISBatch(1, variant="moving")
    b = URISBatch(2, rng=0)
    b.reset()
    with pytest.raises(ValueError, match="actions"):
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
    obs2, *_ = b.step(np.zeros(3, dtype=int))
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


def test_batch_follows_the_vector_interface_and_stops_after_truncation():
    from gymnasium.vector import AutoresetMode

    from course_lib.envs.batched import BatchEnv
    from course_lib.envs.episode import ENDED, NOT_RESET

    b = URISBatch(3, max_steps=4, rng=0)
    assert isinstance(b, BatchEnv) and b.metadata["autoreset_mode"] == AutoresetMode.DISABLED
    with pytest.raises(RuntimeError, match=re.escape(NOT_RESET)):
        b.step(np.zeros(3, dtype=int))
    with pytest.raises(RuntimeError, match=re.escape(NOT_RESET)):
        b.observation()
    obs, _ = b.reset(seed=5)
    again, _ = URISBatch(3, max_steps=4).reset(seed=5)
    np.testing.assert_array_equal(obs, again)                      # a seed replaces the generator
    assert b.observation_space.shape == (3, 4) and b.action_space.shape == (3,)
    for t in range(4):
        *_, truncated, _ = b.step(np.zeros(3, dtype=int))
        assert truncated.all() == (t == 3)
    with pytest.raises(RuntimeError, match="ended"):
        b.step(np.zeros(3, dtype=int))
    assert ENDED.startswith("the episode has ended")
    b.reset()
    b.step(np.zeros(3, dtype=int))                                  # reset makes it steppable again
    endless = URISBatch(1, max_steps=None, rng=0)
    endless.reset()
    for _ in range(EPISODE_STEPS + 1):
        *_, truncated, _ = endless.step(np.zeros(1, dtype=int))
    assert not truncated.any()


def test_single_env_refuses_to_step_after_truncation():
    env = URISTargetFollowing()
    env.reset(seed=0)
    for t in range(EPISODE_STEPS):
        _, _, terminated, truncated, _ = env.step(0)
        assert not terminated and truncated == (t == EPISODE_STEPS - 1)
    with pytest.raises(RuntimeError, match="ended"):
        env.step(0)
    env.reset()
    env.step(np.int64(1))                                           # numpy integers are actions too
    for bad in (-1, 4, 1.0, True, "2"):
        with pytest.raises(ValueError, match="action"):
            env.step(bad)


@pytest.mark.parametrize("kw, match", [
    ({"n_envs": 0}, "n_envs"), ({"n_envs": 2.5}, "n_envs"), ({"n_envs": True}, "n_envs"),
    ({"variant": 1}, "variant"), ({"params": "Corrected"}, "params"),
    ({"surge_force": 0.0}, "surge_force"), ({"surge_force": float("nan")}, "surge_force"),
    ({"yaw_torque": -2.0}, "yaw_torque"), ({"substeps": 0}, "substeps"), ({"substeps": 2.0}, "substeps"),
    ({"max_steps": 0}, "max_steps"), ({"rng": 1.5}, "rng"),
])
def test_batch_constructor_validates(kw, match):
    args = {"n_envs": 2, **kw}
    with pytest.raises((ValueError, TypeError), match=match):
        URISBatch(args.pop("n_envs"), **args)


def test_step_and_accelerations_validate():
    b = URISBatch(2, rng=0)
    b.reset()
    for bad in (np.array([0, -1]), np.array([0.0, 1.0]), np.array([0, 1, 2]), [[0, 1]]):
        with pytest.raises(ValueError, match="actions"):
            b.step(bad)
    np.testing.assert_array_equal(b.accelerations(np.zeros((2, 2)), np.zeros((2, 2)))[:, 0], TABLE_6_1["surge"]["delta"])
    with pytest.raises(ValueError, match="tau"):
        b.accelerations(np.zeros((2, 2)), np.zeros((3, 2)))
    with pytest.raises(ValueError, match="vel"):
        b.accelerations(np.full((2, 2), np.nan), np.zeros((2, 2)))


def test_public_functions_have_resolvable_type_hints():
    import typing

    for f in (uris_parameters, URISBatch.__init__, URISBatch.reset, URISBatch.step, URISBatch.set_target,
              URISBatch.observation, URISBatch.accelerations, URISTargetFollowing.__init__,
              URISTargetFollowing.reset, URISTargetFollowing.step):
        typing.get_type_hints(f)
