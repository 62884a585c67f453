import numpy as np
import pytest

from course_lib.hybrid import jaakkola as jk
from course_lib.pg import exact
from course_lib.pg.lab import lab_problems

MDP, FULL, ALIASED = lab_problems()


def test_project_simplex_properties():
    rng = np.random.default_rng(0)
    v = rng.normal(size=(100, 4)) * 2
    p = jk.project_simplex(v)
    assert np.all(p >= 0) and np.allclose(p.sum(1), 1)
    q = rng.dirichlet(np.ones(4), 100)
    np.testing.assert_allclose(jk.project_simplex(q), q, atol=1e-12)       # already on the simplex
    # optimality: no simplex point closer (check against random candidates)
    cand = rng.dirichlet(np.ones(4), 500)
    for i in range(10):
        assert np.linalg.norm(p[i] - v[i]) <= np.linalg.norm(cand - v[i], axis=1).min() + 1e-12


def test_observation_q_agrees_with_the_exact_gradient():
    # d eta / d pi(a|m) = d(m) Q(m, a): compare with the softmax gradient through the chain rule
    theta = np.random.default_rng(1).normal(size=ALIASED.shape)
    pi_obs = ALIASED.probs(theta, np.arange(3))
    Q, V, eta, d_obs = jk.observation_q(MDP, ALIASED.obs_of, pi_obs)
    assert eta == pytest.approx(exact.average_reward(MDP, ALIASED, theta))
    g_pi = d_obs[:, None] * Q                                              # (n_obs, A)
    J = pi_obs[:, :, None] * (np.eye(2)[None] - pi_obs[:, None, :])        # d pi(a|m) / d logit(m, b)
    np.testing.assert_allclose(np.einsum("ma,mab->mb", g_pi, J), exact.average_reward_gradient(MDP, ALIASED, theta),
                               atol=1e-12)


def test_exact_iteration_ascends_to_a_local_maximum():
    pols, etas = jk.jaakkola(MDP, ALIASED.obs_of, np.full((3, 2), 0.5), epsilon=0.1, n_iters=500)
    assert np.all(np.diff(etas) >= -1e-12)
    assert etas[-1] == pytest.approx(exact.optimal_average_reward(MDP, ALIASED)[0], abs=1e-9)


def test_monte_carlo_q_is_close_to_exact_and_reproducible():
    pi = np.full((3, 2), 0.5)
    a = jk.mc_observation_q(MDP, ALIASED.obs_of, pi, n_steps=4000, horizon=40, n_runs=64, rng=2)
    b = jk.mc_observation_q(MDP, ALIASED.obs_of, pi, n_steps=4000, horizon=40, n_runs=64, rng=2)
    np.testing.assert_array_equal(a[0], b[0])
    Q = jk.observation_q(MDP, ALIASED.obs_of, pi)[0]
    adv_mc, adv = a[0] - a[0].mean(1, keepdims=True), Q - Q.mean(1, keepdims=True)
    np.testing.assert_allclose(adv_mc, adv, atol=0.1)                       # advantages, which is what (3.17) uses


def test_bad_inputs():
    with pytest.raises(ValueError, match="shape"):
        jk.observation_q(MDP, ALIASED.obs_of, np.full((4, 2), 0.5))
    with pytest.raises(ValueError, match="probability"):
        jk.observation_q(MDP, ALIASED.obs_of, np.full((3, 2), 0.7))
    with pytest.raises(ValueError, match="exceed horizon"):
        jk.mc_observation_q(MDP, ALIASED.obs_of, np.full((3, 2), 0.5), n_steps=10, horizon=20)
    with pytest.raises(ValueError, match="epsilon"):
        jk.jaakkola(MDP, ALIASED.obs_of, np.full((3, 2), 0.5), epsilon=0.0, n_iters=1)
