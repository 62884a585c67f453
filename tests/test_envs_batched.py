import re

import numpy as np
import pytest

from course_lib.envs import DEFAULT_MAP, GridWorld, MountainCar, MountainCarBatch, TabularBatchEnv
from course_lib.envs.mountain_car import mountain_car_step


def test_mountain_car_batch_matches_single_env_dynamics():
    rng = np.random.default_rng(0)
    batch = MountainCarBatch(64, actions=3, rng=1)
    state = np.stack([rng.uniform(-1.2, 0.49, 64), rng.uniform(-0.07, 0.07, 64)], axis=1)
    batch.reset(options={"state": state})
    actions = rng.integers(3, size=64)
    _, reward, term, trunc, info = batch.step(actions)
    single = MountainCar(actions=3)
    for i in range(64):
        single.reset(options={"state": state[i]})
        obs, r, t, _, _ = single.step(int(actions[i]))
        np.testing.assert_array_equal(info["final_obs"][i], obs)
        assert reward[i] == r and term[i] == t


def test_mountain_car_batch_autoreset_and_lengths():
    batch = MountainCarBatch(8, rng=0)
    batch.reset()
    lengths = []
    for _ in range(400):
        obs, _, term, trunc, info = batch.step(np.ones(8, dtype=int))
        lengths.extend(info["episode_length"][term | trunc].tolist())
        assert (batch.t <= 200).all()
    assert max(lengths) <= 200 and len(lengths) >= 8


def test_mountain_car_batch_seeded():
    def run(seed):
        b = MountainCarBatch(4, rng=seed)
        out = [b.reset()[0]]
        for t in range(300):
            out.append(b.step(np.full(4, t % 2))[0])
        return np.array(out)
    np.testing.assert_array_equal(run(2), run(2))


def test_compiled_step_equals_numpy_reference_step_by_step():
    actions = np.random.default_rng(3).integers(3, size=(1500, 50))
    runs = {}
    for kernel in ("numpy", "numba"):
        b = MountainCarBatch(50, actions=3, rng=9, kernel=kernel)
        out = [b.reset()[0]]
        for a in actions:
            obs, r, term, trunc, info = b.step(a)
            out.append((obs, r, term, trunc, info["final_obs"], info["episode_length"]))
        runs[kernel] = out
    n_ends = 0
    for ref, fast in zip(runs["numpy"][1:], runs["numba"][1:]):
        for x, y in zip(ref, fast):
            assert x.dtype == y.dtype and x.shape == y.shape
            np.testing.assert_allclose(y, x, rtol=0, atol=1e-15)
        n_ends += int((ref[2] | ref[3]).sum())
    assert n_ends > 100                       # episodes ended and restarted, so auto-reset was compared too


def test_compiled_step_returns_fresh_arrays():
    b = MountainCarBatch(4, rng=0)
    b.reset()
    obs, *_, info = b.step(np.ones(4, dtype=int))
    assert obs is not info["final_obs"] and not np.shares_memory(obs, b.p)
    obs2, *_ = b.step(np.ones(4, dtype=int))
    assert not np.shares_memory(obs, obs2)


def test_tabular_batch_next_state_frequencies_match_P():
    env = GridWorld(DEFAULT_MAP, slip=0.4)
    n = 20000
    batch = env.batch(n)
    batch.reset(seed=0)
    s = 3
    batch.s[:] = s
    obs, *_ , info = batch.step(np.full(n, 2))
    p_hat = np.bincount(info["final_obs"], minlength=env.n_cells) / n
    p = env.move_probabilities()[s, 2]
    se = np.sqrt(p * (1 - p) / n)
    assert np.all(np.abs(p_hat - p) <= 4 * se + 1e-12)


def test_tabular_batch_rewards_and_termination_match_gridworld():
    env = GridWorld(DEFAULT_MAP)
    batch = env.batch(2)
    batch.reset(seed=0)
    g = env.goals[0]
    before = env.index[(3, 7)]  # the cell south of the goal
    batch.s[:] = before
    _, reward, term, trunc, info = batch.step(np.array([0, 2]))
    assert info["final_obs"][0] == g and term.tolist() == [True, False]
    assert reward.tolist() == [1.0, 0.0]


def test_tabular_batch_matches_mdp_value():
    """Mean discounted return from the batch equals V^pi from the linear solve (4 SE)."""
    env = GridWorld(DEFAULT_MAP, slip=0.2)
    mdp = env.to_mdp(gamma=0.9)
    n, T = 4000, 120
    batch = TabularBatchEnv(env.move_probabilities(), env.batch(1).reward, env.start_distribution(), n,
                            terminal=None, max_steps=None, rng=4)
    # no terminal states in the batch: returns stop accruing once the goal is entered (the MDP's convention)
    s, _ = batch.reset()
    G, alive, disc = np.zeros(n), np.ones(n, bool), 1.0
    for _ in range(T):
        s, r, *_ = batch.step(np.ones(n, dtype=int))  # always "east"
        G += disc * r * alive
        alive &= ~np.isin(s, env.goals)
        disc *= mdp.gamma
    pi = np.tile(np.eye(4)[1], (mdp.n_states, 1))
    v = env.start_distribution() @ mdp.policy_evaluation(pi)
    se = G.std(ddof=1) / np.sqrt(n)
    assert abs(G.mean() - v) <= 4 * se + 1e-9


@pytest.mark.parametrize("kwargs, msg", [
    ({"n_envs": 0}, "n_envs must be an integer >= 1"),
    ({"mu0": np.ones(3)}, r"mu0 must have shape \(S,\)"),
    ({"reward": np.zeros((2, 2))}, r"reward must have shape \(S, A, S\)"),
    ({"max_steps": 0}, "max_steps must be an integer >= 1"),
    ({"terminal": [True]}, r"terminal must have shape \(S,\)"),
])
def test_tabular_batch_validation(kwargs, msg):
    P = np.full((2, 2, 2), 0.5)
    base = dict(P=P, reward=np.zeros((2, 2, 2)), mu0=np.array([1.0, 0.0]), n_envs=3)
    base.update(kwargs)
    with pytest.raises(ValueError, match=msg):
        TabularBatchEnv(**base)


@pytest.mark.parametrize("kernel", ["numba", "numpy"])
def test_batch_step_validation(kernel):
    b = MountainCarBatch(3, kernel=kernel)
    with pytest.raises(RuntimeError, match="call reset"):
        b.step(np.zeros(3, int))
    b.reset(seed=0)
    with pytest.raises(ValueError, match=r"actions must be an integer array of shape \(3,\)"):
        b.step(np.zeros(2, int))
    with pytest.raises(ValueError, match=r"actions must lie in \[0, 2\)"):
        b.step(np.array([0, 1, 5]))
    with pytest.raises(ValueError, match=r"state must have shape \(n_envs, 2\)"):
        b.reset(options={"state": np.zeros((2, 2))})
    with pytest.raises(ValueError, match=r"actions must lie in \[0, 2\)"):
        b.step(np.array([-1, 0, 0]))
    with pytest.raises(ValueError, match=r"actions must be an integer array"):
        b.step(np.array([0.0, 1.0, 1.0]))
    with pytest.raises(ValueError, match="n_envs must be .*an integer >= 1"):   # check_int's message
        MountainCarBatch(0)
    with pytest.raises(ValueError, match="kernel must be"):
        MountainCarBatch(2, kernel="fortran")


def test_tabular_batch_is_a_batch_env():
    """TabularBatchEnv follows the one batch interface: num_envs, SAME_STEP, NOT_RESET, reset(options=)."""
    from course_lib.envs.batched import AutoresetMode, BatchEnv
    from course_lib.envs.episode import NOT_RESET

    batch = GridWorld(DEFAULT_MAP).batch(3)
    assert isinstance(batch, BatchEnv) and batch.num_envs == batch.n_envs == 3
    assert batch.metadata["autoreset_mode"] == AutoresetMode.SAME_STEP
    with pytest.raises(RuntimeError, match=re.escape(NOT_RESET)):
        batch.step(np.zeros(3, int))
    obs, info = batch.reset(seed=0, options=None)
    assert obs.shape == (3,) and info == {}
    with pytest.raises(ValueError, match="options must be None"):
        batch.reset(options={"state": 1})


def test_check_batch_actions_names_its_counts():
    from course_lib.envs.batched import check_batch_actions
    with pytest.raises(ValueError, match="n_envs must be an integer >= 1; got 0"):
        check_batch_actions(np.array([0, 1]), 0, 2)
    with pytest.raises(TypeError, match="n_actions must be an integer >= 1; got 2.5"):
        check_batch_actions(np.array([0, 1]), 2, 2.5)
    with pytest.raises(TypeError, match="seed must be None"):
        TabularBatchEnv(np.full((2, 2, 2), 0.5), np.zeros((2, 2, 2)), np.array([1.0, 0.0]), 2).reset(seed=1.5)


def test_step_unchecked_is_step():
    P = np.full((2, 2, 2), 0.5)
    make = lambda: TabularBatchEnv(P, np.arange(8.0).reshape(2, 2, 2), np.array([0.5, 0.5]), 4, max_steps=3, rng=0)
    a, b = make(), make()
    a.reset(), b.reset()
    for t in range(7):
        acts = np.array([0, 1, 1, 0])
        for x, y in zip(a.step(acts), b.step_unchecked(acts)):
            np.testing.assert_array_equal(x["final_obs"] if isinstance(x, dict) else x,
                                          y["final_obs"] if isinstance(y, dict) else y)
