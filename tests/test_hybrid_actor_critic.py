import numpy as np
import pytest

from course_lib.hybrid import actor_critic as ac
from course_lib.pg import exact
from course_lib.pg.kimura import kimura
from course_lib.testbeds import lab_problems

MDP, FULL, ALIASED = lab_problems()


def test_frozen_critic_is_kimuras_policy_gradient_step_for_step():
    alpha_p, gamma, b = 0.05, 0.8, 0.4
    res = ac.kimura_actor_critic(MDP, ALIASED, alpha_p=alpha_p, alpha_v=0.0, gamma=gamma, beta=gamma, V0=b,
                                 n_steps=1500, n_runs=6, rng=11)
    alpha, baseline = ac.kimura_equivalent(alpha_p, gamma, b)
    ref = kimura(MDP, ALIASED, alpha=alpha, gamma=gamma, baseline=baseline, n_steps=1500, n_runs=6, rng=11)
    np.testing.assert_allclose(res.theta, ref.theta, atol=1e-10)
    np.testing.assert_allclose(res.extra["V"], b)                            # the critic never moved


def test_td_critic_learns_values_of_a_fixed_policy():
    # with the actor frozen (tiny alpha_p) the TD(0) critic converges to the discounted values' differences
    res = ac.kimura_actor_critic(MDP, FULL, alpha_p=1e-12, alpha_v=0.02, gamma=0.9, beta=0.9, n_steps=30_000,
                                 n_runs=8, rng=1)
    v = MDP.policy_evaluation(FULL.state_matrix(FULL.zeros()))
    # TD(0) with state-dependent rewards r(s, a) after the step: compare centred values
    est = res.extra["V"].mean(0)
    np.testing.assert_allclose(est - est.mean(), v - v.mean(), atol=0.15)


@pytest.mark.parametrize("lam", [None, 0.6])
def test_konda_learns_and_is_reproducible(lam):
    a = ac.konda_actor_critic(MDP, FULL, critic_rate=0.01, actor_rate=0.01, n_steps=15_000, n_runs=8, lam=lam, rng=2)
    b = ac.konda_actor_critic(MDP, FULL, critic_rate=0.01, actor_rate=0.01, n_steps=15_000, n_runs=8, lam=lam, rng=2)
    np.testing.assert_array_equal(a.theta, b.theta)
    gain = a.eta[:, -1] - a.eta[:, 0]
    assert gain.mean() > 4 * gain.std(ddof=1) / np.sqrt(8)


def test_bad_inputs():
    with pytest.raises(ValueError, match="alpha_p"):
        ac.kimura_actor_critic(MDP, FULL, alpha_p=0.0, alpha_v=0.1, gamma=0.9, beta=0.9, n_steps=10)
    with pytest.raises(ValueError, match="gamma"):
        ac.kimura_actor_critic(MDP, FULL, alpha_p=0.1, alpha_v=0.1, gamma=1.0, beta=0.9, n_steps=10)
    with pytest.raises(ValueError, match="lam"):
        ac.konda_actor_critic(MDP, FULL, critic_rate=0.1, actor_rate=0.1, n_steps=10, lam=1.5)
    with pytest.raises(ValueError, match="recurrent_state"):
        ac.konda_actor_critic(MDP, FULL, critic_rate=0.1, actor_rate=0.1, n_steps=10, recurrent_state=9)
    with pytest.raises(FloatingPointError, match="diverged"):
        ac.kimura_actor_critic(MDP, FULL, alpha_p=1.0, alpha_v=1e300, gamma=0.9, beta=0.9, n_steps=50, rng=0)


def test_konda_follows_3_31_to_3_36_literally():
    # two steps by hand on the same random numbers: features at theta_k, TD error and actor with w_k
    from course_lib.rng import as_generator
    theta0 = np.random.default_rng(4).normal(size=FULL.shape)
    cr, ar, lam, C = 0.3, 0.2, 0.5, 0.05                                      # small C: Gamma(w) < 1 is used
    res = ac.konda_actor_critic(MDP, FULL, critic_rate=cr, actor_rate=ar, lam=lam, C=C, n_steps=3, n_runs=2,
                                theta0=theta0, rng=9, n_evals=2)
    g = as_generator(9)
    sim = MDP.simulator(2, None, rng=g)
    s, _ = sim.reset()
    theta = FULL.batch_theta(theta0, 2)
    w, eta, M = np.zeros((2, 8)), np.zeros(2), 8
    x = FULL.obs_of[s]
    u = FULL.sample(theta, x, g)
    Z = FULL.grad_log_prob(theta, x, u).reshape(2, M)
    for _ in range(3):
        s, c, *_ = sim.step(u)
        x1 = FULL.obs_of[s]
        u1 = FULL.sample(theta, x1, g)
        phi = FULL.grad_log_prob(theta, x, u).reshape(2, M)
        phi1 = FULL.grad_log_prob(theta, x1, u1).reshape(2, M)
        d = c - eta + np.einsum("ri,ri->r", w, phi1) - np.einsum("ri,ri->r", w, phi)          # (3.33)
        gam = np.array([min(1.0, C / np.linalg.norm(wr)) if np.linalg.norm(wr) > 0 else 1.0 for wr in w])
        theta = theta + ar * (gam * np.einsum("ri,ri->r", w, phi1))[:, None, None] * phi1.reshape(theta.shape)
        eta, w, Z = eta + cr * (c - eta), w + cr * d[:, None] * Z, lam * Z + phi1            # (3.31), (3.32), (3.35)
        x, u = x1, u1
    np.testing.assert_allclose(res.theta, theta, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(res.extra["w"], w, rtol=1e-12, atol=1e-14)
    assert np.abs(res.theta - theta0).max() > 1e-3                           # the actor did move


def test_kimura_expected_step_is_the_beta_gradient_for_any_critic():
    rng = np.random.default_rng(5)
    for policy in (FULL, ALIASED):
        theta = rng.normal(size=policy.shape)
        for V in (np.zeros(policy.n_obs), rng.normal(size=policy.n_obs) * 3):
            np.testing.assert_allclose(ac.kimura_expected_step(MDP, policy, theta, V, gamma=0.8, beta=0.8),
                                       exact.beta_gradient(MDP, policy, theta, 0.8), atol=1e-12)
        # gamma != beta: a non-constant critic enters the mean step (a constant one never does)
        g1 = ac.kimura_expected_step(MDP, policy, theta, np.zeros(policy.n_obs), gamma=0.5, beta=0.8)
        g2 = ac.kimura_expected_step(MDP, policy, theta, np.arange(policy.n_obs) * 2.0, gamma=0.5, beta=0.8)
        assert np.abs(g1 - g2).max() > 1e-3


def test_kimura_expected_step_matches_a_long_simulation():
    from course_lib.pg.simulation import fixed_policy_simulator
    rng = np.random.default_rng(3)
    theta, V, gamma, beta = rng.normal(size=ALIASED.shape) * 0.5, rng.normal(size=ALIASED.n_obs), 0.8, 0.6
    sim, th = fixed_policy_simulator(MDP, ALIASED, theta, 64, 7, "stationary")
    D, acc, n = np.zeros_like(th), np.zeros_like(th), 0
    s = sim.s
    for t in range(6000):
        obs = ALIASED.obs_of[s]
        a = ALIASED.sample(th, obs, sim.rng)
        D = ALIASED.grad_log_prob(th, obs, a) + beta * D                          # (3.27)-(3.28)
        s, r, *_ = sim.step(a)
        td = r + gamma * V[ALIASED.obs_of[s]] - V[obs]                           # (3.26)
        if t >= 100:
            acc, n = acc + td[:, None, None] * D, n + 1
    est = acc / n
    z = (est.mean(0) - ac.kimura_expected_step(MDP, ALIASED, theta, V, gamma=gamma, beta=beta)) / (
        est.std(0, ddof=1) / 8)
    assert np.abs(z).max() < 4.5


def test_konda_expected_step_td1_is_the_gradient_and_td_lambda_tends_to_it():
    rng = np.random.default_rng(6)
    for policy in (FULL, ALIASED):
        theta = rng.normal(size=policy.shape)
        grad = exact.average_reward_gradient(MDP, policy, theta)
        np.testing.assert_allclose(ac.konda_expected_step(MDP, policy, theta)[0], grad, atol=1e-12)
        errs = [np.abs(ac.konda_expected_step(MDP, policy, theta, lam=lam)[0] - grad).max() for lam in (0.5, 0.9, 0.99)]
        assert errs[0] > errs[1] > errs[2] and errs[0] > 1e-3 * np.abs(grad).max()


def test_konda_critic_settles_at_the_td_lambda_fixed_point():
    # actor frozen (tiny rate): the simulated critic's direction is the TD(0.5) formula's, not grad eta
    theta = np.random.default_rng(3).normal(size=FULL.shape) * 0.5
    res = ac.konda_actor_critic(MDP, FULL, critic_rate=0.01, actor_rate=1e-12, n_steps=15_000, n_runs=16, lam=0.5,
                                theta0=theta, rng=5, n_evals=2)
    P, D, psi, _ = ac._state_action_chain(MDP, FULL, theta)
    dirs = np.array([psi.T @ (D * (psi @ w)) for w in res.extra["w"]])
    mean, se = dirs.mean(0), dirs.std(0, ddof=1) / 4
    g = ac.konda_expected_step(MDP, FULL, theta, lam=0.5)[0].reshape(-1)
    grad = exact.average_reward_gradient(MDP, FULL, theta).reshape(-1)
    assert np.abs((mean - g) / se).max() < 4.5
    assert np.abs((mean - grad) / se).max() > 10


def test_expected_step_bad_inputs():
    with pytest.raises(ValueError, match="V must"):
        ac.kimura_expected_step(MDP, ALIASED, ALIASED.zeros(), np.zeros(4), gamma=0.9, beta=0.9)
    with pytest.raises(ValueError, match="theta must"):
        ac.konda_expected_step(MDP, FULL, np.zeros(3))
    with pytest.raises(ValueError, match="lam"):
        ac.konda_expected_step(MDP, FULL, FULL.zeros(), lam=1.0)


def test_konda_direction_is_the_mean_step_of_any_critic_with_the_same_projection():
    """Chapter 5's lemma ch05-lem-projection: Psi'D q depends on q only through its D-projection on span(psi)."""
    from course_lib.hybrid import compatible as cp
    from course_lib.testbeds import lab_problems
    mdp, full, aliased = lab_problems()
    rng = np.random.default_rng(11)
    for policy in (full, aliased):
        theta = rng.normal(size=policy.shape)
        direction, w1 = ac.konda_expected_step(mdp, policy, theta)
        pi = policy.state_matrix(theta)
        D = mdp.stationary_distribution(pi)[:, None] * pi
        psi = cp.compatible_features(policy, theta)
        g = rng.normal(size=pi.shape)
        q_perp = g - psi @ cp.fit_critic(psi, g, D)
        step = np.einsum("sa,sa,sai->i", D, psi @ w1 + 5 * q_perp, psi).reshape(policy.shape)
        np.testing.assert_allclose(step, direction, atol=1e-12)
        np.testing.assert_allclose(step, exact.average_reward_gradient(mdp, policy, theta), atol=1e-12)


def test_recurrent_state_must_be_a_state_index():
    # 2.5 used to be accepted: no state equals 2.5, so the TD(1) trace silently never restarted
    with pytest.raises(TypeError, match="recurrent_state must be an integer in \\[0, 3\\]"):
        ac.konda_actor_critic(MDP, FULL, critic_rate=0.1, actor_rate=0.1, n_steps=10, recurrent_state=2.5)
    with pytest.raises(ValueError, match="recurrent_state must be an integer in \\[0, 3\\]"):
        ac.konda_actor_critic(MDP, FULL, critic_rate=0.1, actor_rate=0.1, n_steps=10, recurrent_state=-1)
    r = ac.konda_actor_critic(MDP, FULL, critic_rate=0.1, actor_rate=0.1, n_steps=10, recurrent_state=np.int64(1))
    assert np.isfinite(r.theta).all()


@pytest.mark.parametrize("mu0, msg", [(np.array([2.0, 0, 0, 0]), "mu0 must sum to 1"),
                                      (np.array([1.5, -0.5, 0, 0]), "mu0 must have non-negative"),
                                      (np.ones(3) / 3, "mu0 must have shape")])
def test_start_distribution_is_validated(mu0, msg):
    with pytest.raises(ValueError, match=msg):
        ac.kimura_actor_critic(MDP, FULL, alpha_p=0.1, alpha_v=0.1, gamma=0.9, beta=0.9, n_steps=10, mu0=mu0)
    with pytest.raises(ValueError, match=msg):
        ac.konda_actor_critic(MDP, FULL, critic_rate=0.1, actor_rate=0.1, n_steps=10, mu0=mu0)


def test_initial_parameters_are_validated_separately_from_divergence():
    with pytest.raises(ValueError, match="theta0"):
        ac.kimura_actor_critic(MDP, FULL, alpha_p=0.1, alpha_v=0.1, gamma=0.9, beta=0.9, n_steps=10,
                               theta0=np.full(FULL.shape, np.nan))
    with pytest.raises(ValueError, match="V0 must have entries of magnitude"):
        ac.kimura_actor_critic(MDP, FULL, alpha_p=0.1, alpha_v=0.1, gamma=0.9, beta=0.9, n_steps=10, V0=1e300)
    with pytest.raises(ValueError, match="V0 must"):
        ac.kimura_actor_critic(MDP, FULL, alpha_p=0.1, alpha_v=0.1, gamma=0.9, beta=0.9, n_steps=10, V0=np.zeros(7))
    # a critic step size of 1e20 blows V past 1e12 while theta is still moderate: the message names alpha_v
    with pytest.raises(FloatingPointError, match="critic V.*alpha_v"):
        ac.kimura_actor_critic(MDP, FULL, alpha_p=1e-6, alpha_v=1e20, gamma=0.9, beta=0.9, n_steps=50, rng=0)


def test_rng_none_int_and_generator():
    kw = dict(alpha_p=0.1, alpha_v=0.1, gamma=0.9, beta=0.9, n_steps=20, n_runs=2)
    a = ac.kimura_actor_critic(MDP, FULL, rng=5, **kw)
    b = ac.kimura_actor_critic(MDP, FULL, rng=np.random.default_rng(5), **kw)
    np.testing.assert_array_equal(a.theta, b.theta)
    assert np.isfinite(ac.kimura_actor_critic(MDP, FULL, rng=None, **kw).theta).all()


def test_kimura_equivalent_validates():
    with pytest.raises(ValueError, match="gamma"):
        ac.kimura_equivalent(0.1, 1.0, 0.5)
    with pytest.raises(TypeError, match="b must"):
        ac.kimura_equivalent(0.1, 0.9, "0.5")
