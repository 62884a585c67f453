"""course_lib.envs.gym_vector: a Gymnasium task as a BatchEnv (Pendulum-v1 needs no extra package)."""
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

from course_lib.envs import GymVectorBatch
from course_lib.envs.batched import BatchEnv


def test_reset_seeds_and_repeats_the_ended_copies():
    env = GymVectorBatch("Pendulum-v1", 2)
    assert isinstance(env, BatchEnv) and env.num_envs == 2 and (env.n_obs, env.n_act) == (3, 1)
    assert env.metadata["autoreset_mode"] == AutoresetMode.DISABLED
    with pytest.raises(RuntimeError, match=r"call reset\(\) before step\(\)"):
        env.step(np.zeros((2, 1)))
    a, _ = env.reset(seed=np.random.default_rng(0))
    b, _ = env.reset(seed=np.random.default_rng(0))
    np.testing.assert_array_equal(a, b)
    c, _ = env.reset(seed=7)
    d, _ = GymVectorBatch("Pendulum-v1", 2).reset(seed=7)
    np.testing.assert_array_equal(c, d)
    for t in range(200):                                   # Pendulum's time limit is 200 steps
        obs, r, term, trunc, _ = env.step(np.zeros((2, 1)))
    assert trunc.all() and not term.any()
    obs2, r2, term2, trunc2, _ = env.step(np.zeros((2, 1)))
    np.testing.assert_array_equal(obs2, obs)
    assert (r2 == 0).all() and not trunc2.any() and not term2.any()


def test_bad_inputs():
    with pytest.raises(TypeError, match="env_id"):
        GymVectorBatch(3, 2)
    with pytest.raises(ValueError, match="n_envs"):
        GymVectorBatch("Pendulum-v1", 0)
    with pytest.raises(ValueError, match="Box action space"):
        GymVectorBatch("CartPole-v1", 1)
    env = GymVectorBatch("Pendulum-v1", 2)
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"actions must have shape \(2, 1\)"):
        env.step(np.zeros(2))
