"""PCHID on PointReach (course_lib.hindsight.pchid_reach) and PEHID on PointReach."""
import numpy as np
import pytest

from course_lib.envs import PointReach
from course_lib.hindsight import pchid_reach as cont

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
    (lambda: cont.random_episodes(ENV, 0, 5), "n_episodes must be an integer >= 1"),
    (lambda: cont.k_step_test(ENV, None, np.zeros((1, 2)), np.ones((1, 2)), 0), "k must be an integer >= 1"),
    (lambda: cont.train_pchid(ENV, *cont.random_episodes(ENV, 2, 5, rng=0), 0), "K must be an integer in"),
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
    with pytest.raises(ValueError, match=r"sigma_end must satisfy 0 <= sigma_end <= sigma_start = 0.1; got 0.5"):
        pehid_reach(ENV, n_rounds=2, episodes_per_round=2, K=1, sigma_start=0.1, sigma_end=0.5)


def test_old_rollout_let_an_unclipped_policy_outrun_max_speed():
    # a policy commanding 10 (g - x) leaves the action box; PointReach clips the command to it
    x, g = np.zeros((1, 2)), np.array([[0.5, 0.0]])
    eager = lambda x, g: 10 * (g - x)                                     # noqa: E731
    old_x = np.clip(x + ENV.max_speed * eager(x, g), -1, 1)             # the code before the physics moved
    assert np.linalg.norm(old_x - x) > ENV.max_speed                    # ... moved 0.5 in one step
    assert cont.rollout_steps(ENV, eager, x, g, 50).tolist() == [5.0] == cont.min_steps(ENV, x, g).tolist()
    rng = np.random.default_rng(3)
    xs, gs = rng.uniform(-1, 1, (300, 2)), rng.uniform(-1, 1, (300, 2))
    assert np.all(cont.rollout_steps(ENV, eager, xs, gs, 60) >= cont.min_steps(ENV, xs, gs))


def test_learners_step_through_the_environment_physics():
    from course_lib.envs.point_reach import point_reach_step
    pos, act = cont.random_episodes(ENV, 4, 10, rng=0)
    np.testing.assert_array_equal(pos[:, 1:], point_reach_step(pos[:, :-1], act, ENV.max_speed))


POS, ACT = cont.random_episodes(ENV, 2, 5, rng=0)
Z = np.zeros((3, 2))


@pytest.mark.parametrize("call, exc, msg", [
    (lambda: cont.random_episodes("env", 2, 5), TypeError, "env must be a PointReach"),
    (lambda: cont.random_episodes(ENV, 2.5, 5), TypeError, "n_episodes must be an integer"),
    (lambda: cont.random_episodes(ENV, 2, 0), ValueError, "length must be an integer >= 1"),
    (lambda: cont.min_steps(ENV, Z, np.zeros((2, 2))), ValueError, "g must have as many rows as x"),
    (lambda: cont.min_steps(ENV, Z, Z + 1e6), ValueError, r"g must lie in the arena"),       # used to hang
    (lambda: cont.min_steps(ENV, Z, Z + np.nan), ValueError, "g must be finite"),            # used to say 0 steps
    (lambda: cont.min_steps(ENV, np.zeros(2), np.zeros(2)), ValueError, r"x must have shape \(any, 2\)"),
    (lambda: cont.rollout_steps(ENV, "policy", Z, Z, 5), TypeError, "policy must be a callable"),
    (lambda: cont.rollout_steps(ENV, lambda x, g: np.zeros(3), Z, Z + 0.5, 5), ValueError,
     r"policy must return finite actions of shape \(3, 2\)"),
    (lambda: cont.rollout_steps(ENV, cont.LinearHID().policy, Z, Z, -1), ValueError, "max_steps must be"),
    (lambda: cont.rollout_steps(ENV, cont.LinearHID().policy, Z, Z, 2.0), TypeError, "max_steps must be"),
    (lambda: cont.k_step_test(ENV, cont.LinearHID().policy, Z, Z, 1.5), TypeError, "k must be an integer"),
    (lambda: cont.train_pchid(ENV, POS, ACT, 6), ValueError, r"K must be an integer in \[1, 5\]"),
    (lambda: cont.train_pchid(ENV, POS, ACT[:, :4], 2), ValueError, "actions must have shape"),
    (lambda: cont.train_pchid(ENV, POS * 3, ACT, 2), ValueError, r"positions must lie in \[-1, 1\]\^2"),
    (lambda: cont.train_pchid(ENV, POS, ACT * 3, 2), ValueError, r"actions must lie in \[-1, 1\]\^2"),
    (lambda: cont.train_pchid(ENV, POS, ACT, 2, callback=3), TypeError, "callback must be callable"),
    (lambda: cont.LinearHID().fit(Z[:0], Z[:0], Z[:0]), ValueError, "x must hold at least 1 pair"),
    (lambda: cont.LinearHID().fit(Z, Z, np.zeros((2, 2))), ValueError, r"u must have shape \(3, 2\)"),
    (lambda: cont.LinearHID().policy(Z, np.zeros((3, 3))), ValueError, r"g must have shape \(any, 2\)"),
])
def test_bad_arguments_are_named(call, exc, msg):
    with pytest.raises(exc, match=msg):
        call()


def test_bad_pehid_reach_arguments():
    from course_lib.hindsight.pehid import pehid_reach
    kw = dict(n_rounds=1, episodes_per_round=2, K=1, length=3)
    for bad, exc, msg in ((dict(K=4), ValueError, r"K must be an integer in \[1, 3\]"),
                          (dict(n_rounds=1.5), TypeError, "n_rounds must be an integer"),
                          (dict(sigma_start=-1.0), ValueError, "sigma_start must satisfy"),
                          (dict(eval_tasks=(Z[:0], Z[:0])), ValueError, "must hold at least 1 pair"),
                          (dict(eval_tasks=Z), TypeError, "eval_tasks must be a pair")):
        with pytest.raises(exc, match=msg):
            pehid_reach(ENV, **(kw | bad))
    with pytest.raises(TypeError, match="env must be a PointReach"):
        pehid_reach("env", **kw)


def test_zero_step_budget_solves_only_tasks_already_within_radius():
    x = np.array([[0.0, 0.0], [0.0, 0.0]])
    g = np.array([[0.01, 0.0], [0.5, 0.0]])
    policy = lambda x, g: np.clip(10 * (g - x), -1, 1)   # noqa: E731
    np.testing.assert_array_equal(cont.rollout_steps(ENV, policy, x, g, 0), [0.0, np.inf])
