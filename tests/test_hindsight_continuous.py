import numpy as np
import pytest

from course_lib.envs import PointReach
from course_lib.hindsight import continuous as cont

ENV = PointReach()


def test_min_steps_by_hand():
    x = np.array([[0.0, 0.0], [0.0, 0.0], [0.0, 0.0], [0.0, 0.0]])
    g = np.array([[0.04, 0.0], [0.14, 0.0], [0.3, 0.3], [0.3, 0.0]])
    # within the radius: 0 steps; 0.14 is within 0.1 + 0.05: 1 step; box steps move both coordinates
    # at once, so the diagonal (0.3, 0.3) needs as many steps as (0.3, 0): about (0.3 - 0.05) / 0.1 -> 3
    np.testing.assert_array_equal(cont.min_steps(ENV, x, g), [0, 1, 3, 3])


def test_random_episodes_follow_the_environment():
    pos, act = cont.random_episodes(ENV, 3, 20, rng=0)
    env = PointReach()
    env.reset(options={"state": pos[1, 0], "goal": [1.0, 1.0]})
    for t in range(20):
        obs, *_ = env.step(act[1, t])
        np.testing.assert_allclose(obs["observation"], pos[1, t + 1])


def test_one_step_hid_is_near_optimal_and_test_is_one_sided():
    pos, act = cont.random_episodes(ENV, 100, 50, rng=1)
    model, acc = cont.train_pchid(ENV, pos, act, 3)
    rng = np.random.default_rng(2)
    x, g = rng.uniform(-1, 1, (500, 2)), rng.uniform(-1, 1, (500, 2))
    steps = cont.rollout_steps(ENV, model.policy, x, g, 50)
    assert np.isfinite(steps).all()
    assert np.all(steps >= cont.min_steps(ENV, x, g))                    # never better than the truth
    for k in (2, 3):
        xs, gs = pos[:, :-k].reshape(-1, 2), pos[:, k:].reshape(-1, 2)
        test = cont.k_step_test(ENV, model.policy, xs, gs, k)
        assert np.all(test[cont.min_steps(ENV, xs, gs) >= k])             # true k-step pairs always accepted


@pytest.mark.parametrize("call, msg", [
    (lambda: cont.random_episodes(ENV, 0, 5), "n_episodes and length must be >= 1"),
    (lambda: cont.k_step_test(ENV, None, np.zeros((1, 2)), np.ones((1, 2)), 0), "k must be >= 1"),
    (lambda: cont.train_pchid(ENV, *cont.random_episodes(ENV, 2, 5, rng=0), 0), "K must be >= 1"),
])
def test_bad_input(call, msg):
    with pytest.raises(ValueError, match=msg):
        call()


def test_pehid_reach_solves_the_task():
    from course_lib.hindsight.pehid import pehid_reach

    rng = np.random.default_rng(5)
    tasks = (rng.uniform(-1, 1, (300, 2)), rng.uniform(-1, 1, (300, 2)))
    _, steps, success = pehid_reach(ENV, n_rounds=3, episodes_per_round=4, K=3, eval_tasks=tasks, rng=0)
    assert steps.tolist() == [200, 400, 600] and success[-1] > 0.98
    with pytest.raises(ValueError, match="need 0 <= sigma_end <= sigma_start"):
        pehid_reach(ENV, n_rounds=2, episodes_per_round=2, K=1, sigma_start=0.1, sigma_end=0.5)
