import numpy as np
import pytest

from course_lib.hybrid import jaakkola as jk
from course_lib.pg import exact
from course_lib.testbeds import lab_problems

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
    with pytest.raises(ValueError, match="sum to 1"):
        jk.observation_q(MDP, ALIASED.obs_of, np.full((3, 2), 0.7))
    with pytest.raises(ValueError, match="exceed horizon"):
        jk.mc_observation_q(MDP, ALIASED.obs_of, np.full((3, 2), 0.5), n_steps=10, horizon=20)
    with pytest.raises(ValueError, match="eta"):
        jk.mc_observation_q(MDP, ALIASED.obs_of, np.full((3, 2), 0.5), n_steps=100, horizon=20, eta="true")
    with pytest.raises(ValueError, match="epsilon"):
        jk.jaakkola(MDP, ALIASED.obs_of, np.full((3, 2), 0.5), epsilon=0.0, n_iters=1)


def test_online_jaakkola_improves_and_is_reproducible():
    pi0 = np.full((3, 2), 0.5)
    a = jk.jaakkola_online(MDP, ALIASED.obs_of, pi0, epsilon=0.01, horizon=20, q_rate=0.1, n_steps=4000, n_runs=8,
                           rng=3, n_evals=5)
    b = jk.jaakkola_online(MDP, ALIASED.obs_of, pi0, epsilon=0.01, horizon=20, q_rate=0.1, n_steps=4000, n_runs=8,
                           rng=3, n_evals=5)
    np.testing.assert_array_equal(a[2], b[2])
    steps, eta, pi = a
    assert steps[0] == 0 and steps[-1] == 4000 and eta.shape == (8, len(steps))
    np.testing.assert_allclose(pi.sum(-1), 1.0)
    np.testing.assert_allclose(eta[:, -1], [jk.observation_q(MDP, ALIASED.obs_of, p)[2] for p in pi])
    gain = eta[:, -1] - eta[:, 0]
    assert gain.mean() > 4 * gain.std(ddof=1) / np.sqrt(8)


def test_online_jaakkola_bad_inputs():
    pi0 = np.full((3, 2), 0.5)
    with pytest.raises(ValueError, match="epsilon"):
        jk.jaakkola_online(MDP, ALIASED.obs_of, pi0, epsilon=0.0, horizon=5, q_rate=0.1, n_steps=10)
    with pytest.raises(ValueError, match="q_rate"):
        jk.jaakkola_online(MDP, ALIASED.obs_of, pi0, epsilon=0.1, horizon=5, q_rate=1.5, n_steps=10)
    with pytest.raises(ValueError, match="pi0 must"):
        jk.jaakkola_online(MDP, ALIASED.obs_of, np.full((2, 2), 0.5), epsilon=0.1, horizon=5, q_rate=0.1,
                           n_steps=10)


def test_truncated_q_starts_at_the_reward_and_tends_to_the_differential_q():
    pi = np.array([[0.3, 0.7], [0.6, 0.4], [0.5, 0.5]])
    Q, V, eta, d_obs = jk.observation_q(MDP, ALIASED.obs_of, pi)
    d = MDP.stationary_distribution(pi[ALIASED.obs_of])
    one = jk.truncated_observation_q(MDP, ALIASED.obs_of, pi, 1)             # H = 1: E[r(s, a) | m] - eta
    r_m = np.stack([np.bincount(ALIASED.obs_of, weights=d * MDP.R[:, a]) for a in range(2)], 1) / d_obs[:, None]
    np.testing.assert_allclose(one, r_m - eta, atol=1e-12)
    np.testing.assert_allclose(jk.truncated_observation_q(MDP, ALIASED.obs_of, pi, 300), Q, atol=1e-10)
    assert np.abs(jk.truncated_observation_q(MDP, ALIASED.obs_of, pi, 3) - Q).max() > 1e-3


def test_observation_map_tolerance_and_estimate_are_validated():
    pi = np.full((3, 2), 0.5)
    with pytest.raises(ValueError, match="obs_of must be integer index"):
        jk.observation_q(MDP, np.array([0, 1, -1, 2]), pi)            # -1 never means "the last observation"
    with pytest.raises(TypeError, match="obs_of must be integer"):
        jk.observation_q(MDP, np.array([0, 1, 1.5, 2]), pi)
    with pytest.raises(ValueError, match="tol must"):
        jk.jaakkola(MDP, ALIASED.obs_of, pi, epsilon=0.1, n_iters=1, tol=-1.0)
    with pytest.raises(TypeError, match="estimate must"):
        jk.jaakkola(MDP, ALIASED.obs_of, pi, epsilon=0.1, n_iters=1, estimate=3)
    with pytest.raises(ValueError, match="estimate must return"):
        jk.jaakkola(MDP, ALIASED.obs_of, pi, epsilon=0.1, n_iters=1, estimate=lambda p: np.zeros(3))
    with pytest.raises(TypeError, match="v must be a real array"):
        jk.project_simplex("0.5")


def test_a_scalar_observation_map_and_an_overflowing_step_are_refused():
    pi = np.full((3, 2), 0.5)
    with pytest.raises(ValueError, match="obs_of must have shape"):
        jk.observation_q(MDP, 2, pi)
    with pytest.raises(ValueError, match="epsilon must keep the step"):
        jk.jaakkola(MDP, ALIASED.obs_of, pi, epsilon=1e308, n_iters=3)


def test_epsilon_is_a_step_size_and_tol_is_checked():
    pi = np.full((3, 2), 0.5)
    # epsilon > 1 is a valid step of (3.17): the projection keeps every row a distribution
    pols, _ = jk.jaakkola(MDP, ALIASED.obs_of, pi, epsilon=1.5, n_iters=3)
    assert all(np.allclose(p.sum(1), 1) and (p >= 0).all() for p in pols)
    _, _, pi_on = jk.jaakkola_online(MDP, ALIASED.obs_of, pi, epsilon=1.5, horizon=3, q_rate=0.1, n_steps=20,
                                     n_evals=2, rng=0)
    assert np.allclose(pi_on.sum(-1), 1) and (pi_on >= 0).all()
    # a huge tol stops at pi0 (the number of policies returned depends on tol); bad tols are refused
    assert len(jk.jaakkola(MDP, ALIASED.obs_of, pi, epsilon=0.1, n_iters=3, tol=1e300)[0]) == 1
    for tol in (np.nan, np.inf, -1.0, "0.1", True, np.ones(2)):
        with pytest.raises(ValueError, match="tol must"):
            jk.jaakkola(MDP, ALIASED.obs_of, pi, epsilon=0.1, n_iters=1, tol=tol)
    for eps in (0.0, -0.5, np.nan, np.inf):
        with pytest.raises(ValueError, match="epsilon must"):
            jk.jaakkola(MDP, ALIASED.obs_of, pi, epsilon=eps, n_iters=1)
