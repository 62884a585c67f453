"""Exact average reward, its gradient and Baxter & Bartlett's approximation."""
import numpy as np
import pytest

from course_lib.mdp import FiniteMDP
from course_lib.pg import exact
from course_lib.testbeds import chain_mdp, corridor_mdp, lab_problems
from course_lib.policies import SoftmaxPolicy
from course_lib.gradcheck import numerical_gradient as fd_grad


def two_state():
    # action 0 stays, action 1 switches; reward 1 in state 1 whatever the action
    P = [[[1, 0], [0, 1]], [[0, 1], [1, 0]]]
    return FiniteMDP(P, [[0, 0], [1, 1]], 0.9), SoftmaxPolicy(np.eye(2), 2)


def random_pomdp(seed=0):
    rng = np.random.default_rng(seed)
    P = rng.random((5, 3, 5)) ** 2
    P /= P.sum(axis=2, keepdims=True)
    mdp = FiniteMDP(P, rng.normal(size=(5, 3)), 0.8)
    pol = SoftmaxPolicy(rng.normal(size=(3, 2)), 3, obs_of=np.array([0, 1, 1, 2, 0]))
    return mdp, pol, rng.normal(size=pol.shape)


def test_two_state_by_hand():
    # eta = p0 / (p0 + p1) with p_s = pi(s, switch); at theta = 0, eta = 1/2 and
    # d eta / d theta[0, switch] = p1/(p0+p1)^2 * p0(1-p0) = 1/8, and so on.
    mdp, pol = two_state()
    assert exact.average_reward(mdp, pol, pol.zeros()) == pytest.approx(0.5)
    np.testing.assert_allclose(exact.average_reward_gradient(mdp, pol, pol.zeros()),
                               [[-0.125, 0.125], [0.125, -0.125]], atol=1e-12)


def test_average_reward_gradient_matches_finite_differences():
    mdp, pol, theta = random_pomdp()
    num = fd_grad(lambda th: exact.average_reward(mdp, pol, th), theta)
    np.testing.assert_allclose(exact.average_reward_gradient(mdp, pol, theta), num, atol=1e-8)


def test_differential_values_solve_the_average_reward_bellman_equation():
    mdp, pol, theta = random_pomdp(1)
    q, eta, d = exact.differential_q(mdp, pol, theta)
    pi = pol.state_matrix(theta)
    h = (pi * q).sum(axis=1)
    np.testing.assert_allclose(q, mdp.R - eta + mdp.P @ h, atol=1e-12)
    assert abs(d @ h) < 1e-12


def test_beta_gradient_tends_to_gradient():
    mdp, pol, theta = random_pomdp(2)
    g = exact.average_reward_gradient(mdp, pol, theta)
    errs = [np.abs(exact.beta_gradient(mdp, pol, theta, b) - g).max() for b in (0.9, 0.99, 0.999, 0.9999)]
    assert all(e2 < e1 for e1, e2 in zip(errs, errs[1:]))
    assert errs[-1] < 1e-4 * max(1.0, np.abs(g).max())
    # the error is O(1 - beta): shrinking 1 - beta tenfold shrinks it about tenfold
    assert 5 < errs[1] / errs[2] < 15


def test_gpomdp_expectation_tends_to_beta_gradient():
    mdp, pol, theta = random_pomdp(3)
    target = exact.beta_gradient(mdp, pol, theta, 0.8)
    gaps = [np.abs(exact.gpomdp_expectation(mdp, pol, theta, 0.8, T) - target).max() for T in (10, 100, 1000)]
    assert gaps[0] > gaps[1] > gaps[2] and gaps[2] < 0.02 * gaps[0]  # O(1/T)
    np.testing.assert_allclose(exact.gpomdp_expectation(mdp, pol, theta, 0.0, 1),
                               exact.beta_gradient(mdp, pol, theta, 0.0), atol=1e-14)


def test_discounted_objective_gradient_matches_finite_differences():
    mdp, pol, theta = random_pomdp(4)
    mu0 = np.full(5, 0.2)
    num = fd_grad(lambda th: exact.discounted_objective(mdp, pol, th, mu0), theta)
    np.testing.assert_allclose(exact.discounted_objective_gradient(mdp, pol, theta, mu0), num, atol=1e-8)


def test_optimal_average_reward_on_the_chain():
    mdp, full, aliased = lab_problems()
    eta_star, theta_star = exact.optimal_average_reward(mdp, full)
    # always advance: one cycle of 4 advances takes 4/0.9 steps on average and pays 2
    assert eta_star == pytest.approx(2.0 / (4 / 0.9), rel=1e-4)
    assert exact.average_reward(mdp, full, theta_star) == pytest.approx(eta_star)


@pytest.mark.parametrize("call, exc, msg", [
    (lambda m, p, t: exact.beta_gradient(m, p, t, 1.0), ValueError, r"beta must satisfy 0.0 <= beta < 1.0; got 1.0"),
    (lambda m, p, t: exact.beta_gradient(m, p, t, -0.5), ValueError, "beta must satisfy"),
    (lambda m, p, t: exact.gpomdp_expectation(m, p, t, 0.5, 0), ValueError, "T must be an integer >= 1"),
    (lambda m, p, t: exact.average_reward("mdp", p, t), TypeError, "mdp must be a FiniteMDP"),
    (lambda m, p, t: exact.average_reward(m, "pol", t), TypeError, "policy must be a SoftmaxPolicy"),
    (lambda m, p, t: exact.average_reward(chain_mdp(3), p, t), ValueError, r"policy must be for the MDP.s S=3, A=2; got a policy for S=5"),
])
def test_bad_input(call, exc, msg):
    mdp, pol, theta = random_pomdp()
    with pytest.raises(exc, match=msg):
        call(mdp, pol, theta)


def test_stationary_gradient_matches_finite_differences():
    mdp, pol, theta = random_pomdp(5)
    num = np.stack([fd_grad(lambda th: mdp.stationary_distribution(pol.state_matrix(th))[s], theta)
                    for s in range(mdp.n_states)])
    np.testing.assert_allclose(exact.stationary_gradient(mdp, pol, theta), num, atol=1e-8)
    # d sums to one, so its gradients sum to zero
    np.testing.assert_allclose(exact.stationary_gradient(mdp, pol, theta).sum(axis=0), 0, atol=1e-12)


@pytest.mark.parametrize("baseline", [None, 0.0, 0.7])
def test_cycle_estimator_mean_is_the_gradient_of_expected_cycle_reward_minus_b_length(baseline):
    # independent route: E[R] = eta / d(i*), E[T] = 1 / d(i*); differentiate E[R] - b E[T]
    # by finite differences at fixed b
    mdp, pol, theta = random_pomdp(6)
    b = exact.average_reward(mdp, pol, theta) if baseline is None else baseline

    def cycle_value(th):
        d_star = mdp.stationary_distribution(pol.state_matrix(th))[2]
        return (exact.average_reward(mdp, pol, th) - b) / d_star

    np.testing.assert_allclose(exact.cycle_estimator_mean(mdp, pol, theta, 2, baseline),
                               fd_grad(cycle_value, theta), atol=1e-7)


def test_cycle_estimator_mean_bad_input():
    mdp, pol, theta = random_pomdp()
    with pytest.raises(ValueError, match="reset_state must be an integer index"):
        exact.cycle_estimator_mean(mdp, pol, theta, 5)
    with pytest.raises(ValueError, match="baseline must be a finite real"):
        exact.cycle_estimator_mean(mdp, pol, theta, 0, float("nan"))


def test_chain_rest_reward():
    default = chain_mdp()
    np.testing.assert_array_equal(chain_mdp(rest_reward=[0.1, 0.1, 0.1, 0.1]).R, default.R)
    changed = chain_mdp(rest_reward=[0.1, 0.1, 3.0, 0.1])
    assert changed.R[2, 1] == 3.0 and changed.R[1, 1] == 0.1
    np.testing.assert_array_equal(changed.P, default.P)
    with pytest.raises(ValueError, match=r"rest_reward must have shape \(4,\); got shape \(2,\)"):
        chain_mdp(rest_reward=[1.0, 2.0])


@pytest.mark.parametrize("kw, msg", [
    (dict(n=2.5), "n must be an integer >= 2"),
    (dict(p=0), "p must satisfy 0 < p <= 1"),
    (dict(p=True), "p must be a finite real number"),
    (dict(big=np.nan), "big must be a finite real number"),
    (dict(small="0.5"), "small must be a finite real number"),
])
def test_chain_names_its_arguments(kw, msg):
    with pytest.raises(ValueError, match=msg):
        chain_mdp(**kw)


def test_corridor_names_its_arguments():
    with pytest.raises(ValueError, match="step_cost must be a finite real number; got nan"):
        corridor_mdp(step_cost=np.nan)
    with pytest.raises(ValueError, match="goal_reward must be a finite real number"):
        corridor_mdp(goal_reward=True)


@pytest.mark.parametrize("beta", [0.0, 0.5, 0.9, 0.99])
def test_bias_identity_of_baxter_and_bartlett(beta):
    # grad eta - grad_beta eta = (1 - beta) grad d^T J_beta (chapter 4, ch04-thm-bb-bias)
    mdp, pol, theta = random_pomdp(7)
    pi = pol.state_matrix(theta)
    J = np.linalg.solve(np.eye(mdp.n_states) - beta * mdp.transition_matrix(pi), mdp.reward_vector(pi))
    bias = (1 - beta) * np.einsum("skb,s->kb", exact.stationary_gradient(mdp, pol, theta), J)
    np.testing.assert_allclose(exact.average_reward_gradient(mdp, pol, theta)
                               - exact.beta_gradient(mdp, pol, theta, beta), bias, atol=1e-12)


def test_beta_gradient_is_the_scaled_discounted_gradient_from_d():
    # with mu0 = d held fixed, (1 - gamma) grad J_gamma = grad_gamma eta (chapter 4, ch04-ex-gamma-limit)
    mdp, pol, theta = random_pomdp(8)
    d = mdp.stationary_distribution(pol.state_matrix(theta))
    np.testing.assert_allclose((1 - mdp.gamma) * exact.discounted_objective_gradient(mdp, pol, theta, d),
                               exact.beta_gradient(mdp, pol, theta, mdp.gamma), atol=1e-12)


def test_discounted_gradient_tends_to_the_average_reward_gradient():
    # (1 - gamma) grad J_gamma -> grad eta from any start distribution, at rate O(1 - gamma)
    mdp, pol, theta = random_pomdp(9)
    mu0 = np.eye(mdp.n_states)[0]
    g = exact.average_reward_gradient(mdp, pol, theta)
    errs = [np.abs((1 - gm) * exact.discounted_objective_gradient(FiniteMDP(mdp.P, mdp.R, gm), pol, theta, mu0)
                   - g).max() for gm in (0.99, 0.999, 0.9999)]
    assert 5 < errs[0] / errs[1] < 15 and 5 < errs[1] / errs[2] < 15


def test_gpomdp_variance_one_step_by_hand():
    # T = 1: Delta_1 = r e with (s, a) ~ d pi, so Var = E[r^2 |e|^2] - |E[r e]|^2
    mdp, pol, theta = random_pomdp(10)
    pi = pol.state_matrix(theta)
    d = mdp.stationary_distribution(pi)
    e = pol.state_grad(theta) / pi[:, :, None, None]
    w = d[:, None] * pi
    mean = np.einsum("sa,sa,sakb->kb", w, mdp.R, e)
    second = np.einsum("sa,sa,sakb->", w, mdp.R ** 2, e ** 2)
    np.testing.assert_allclose(exact.gpomdp_variance(mdp, pol, theta, 0.7, 1), [second - (mean ** 2).sum()],
                               rtol=1e-12)


def test_gpomdp_variance_against_simulation():
    # the exact Var(Delta_t) of the recursion against GPOMDP's own sample paths, within 4 SE
    from course_lib.pg.gpomdp import gpomdp_estimate
    mdp, _, pol = lab_problems()
    theta = np.random.default_rng(3).normal(size=pol.shape)
    T, n = 60, 6000
    V = exact.gpomdp_variance(mdp, pol, theta, 0.8, T)
    est = gpomdp_estimate(mdp, pol, theta, beta=0.8, T=T, n_runs=n, rng=11).reshape(n, -1)
    sq = ((est - est.mean(axis=0)) ** 2).sum(axis=1)
    assert abs(sq.mean() * n / (n - 1) - V[-1]) < 4 * sq.std(ddof=1) / np.sqrt(n)


def test_gpomdp_variance_baseline_is_a_reward_shift():
    # a constant baseline b is GPOMDP on the MDP with rewards r - b
    mdp, pol, theta = random_pomdp(11)
    shifted = FiniteMDP(mdp.P, mdp.R - 0.3, mdp.gamma)
    np.testing.assert_allclose(exact.gpomdp_variance(mdp, pol, theta, 0.9, 40, baseline=0.3),
                               exact.gpomdp_variance(shifted, pol, theta, 0.9, 40), rtol=1e-12)


@pytest.mark.parametrize("kwargs, name", [(dict(beta=1.0, T=5), "beta"), (dict(beta=0.5, T=0), "T"),
                                          (dict(beta=0.5, T=5, baseline="b"), "baseline")])
def test_gpomdp_variance_rejects_bad_input(kwargs, name):
    mdp, pol, theta = random_pomdp(12)
    with pytest.raises(ValueError, match=name):
        exact.gpomdp_variance(mdp, pol, theta, **kwargs)


def test_discounted_objective_checks_mu0_as_its_gradient_does():
    """Old: discounted_objective accepted a mu0 of sum 2, negative or of the wrong length; the gradient refused it."""
    mdp, pol, theta = random_pomdp()
    mdp = FiniteMDP(mdp.P, mdp.R, 0.9)
    S = mdp.n_states
    for mu0 in (np.full(S, 2.0 / S), np.r_[1.5, -0.5, np.zeros(S - 2)], np.ones(S + 1) / (S + 1)):
        for f in (exact.discounted_objective, exact.discounted_objective_gradient):
            with pytest.raises(ValueError, match="mu0"):
                f(mdp, pol, theta, mu0)
