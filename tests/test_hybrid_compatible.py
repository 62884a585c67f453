import numpy as np
import pytest

from course_lib.hybrid import compatible as cp
from course_lib.pg import exact
from course_lib.testbeds import lab_problems

MDP, FULL, ALIASED = lab_problems()
MU0 = np.full(4, 0.25)


@pytest.mark.parametrize("policy", [FULL, ALIASED], ids=["full", "aliased"])
def test_compatible_critic_gives_the_exact_gradient(policy):
    rng = np.random.default_rng(0)
    for _ in range(5):
        theta = rng.normal(size=policy.shape)
        w = cp.fit_compatible(MDP, policy, theta, MU0)
        f = cp.compatible_features(policy, theta) @ w
        np.testing.assert_allclose(cp.gradient_from_critic(MDP, policy, theta, MU0, f),
                                   exact.discounted_objective_gradient(MDP, policy, theta, MU0), atol=1e-12)


def test_critic_equal_to_q_gives_the_gradient_and_features_are_scores():
    theta = np.random.default_rng(1).normal(size=FULL.shape)
    q = MDP.q_from_v(MDP.policy_evaluation(FULL.state_matrix(theta)))
    np.testing.assert_allclose(cp.gradient_from_critic(MDP, FULL, theta, MU0, q),
                               exact.discounted_objective_gradient(MDP, FULL, theta, MU0), atol=1e-12)
    psi = cp.compatible_features(FULL, theta)
    for s in range(4):
        for a in range(2):
            np.testing.assert_allclose(psi[s, a], FULL.grad_log_prob(theta, s, a).ravel())


def test_fit_critic_is_weighted_least_squares():
    rng = np.random.default_rng(2)
    X, q, wts = rng.normal(size=(4, 2, 3)), rng.normal(size=(4, 2)), rng.uniform(0.1, 1, (4, 2))
    w = cp.fit_critic(X, q, wts)
    resid = q - X @ w
    np.testing.assert_allclose(np.einsum("sa,sa,sai->i", wts, resid, X), 0.0, atol=1e-12)   # normal equations


def test_sampled_policy_iteration_improves_and_is_reproducible():
    a = cp.compatible_policy_iteration(MDP, FULL, MU0, alpha=2.0, n_iters=10, rng=np.random.default_rng(3))
    b = cp.compatible_policy_iteration(MDP, FULL, MU0, alpha=2.0, n_iters=10, rng=np.random.default_rng(3))
    np.testing.assert_array_equal(a, b)
    J = [exact.discounted_objective(MDP, FULL, th, MU0) for th in a]
    assert J[-1] > J[0] + 1.0


def test_bad_inputs():
    with pytest.raises(ValueError, match="alpha"):
        cp.compatible_policy_iteration(MDP, FULL, MU0, alpha=0.0, n_iters=1)
    with pytest.raises(ValueError, match="n_iters"):
        cp.compatible_policy_iteration(MDP, FULL, MU0, alpha=1.0, n_iters=0)
    with pytest.raises(TypeError, match="FiniteMDP"):
        cp.fit_compatible("mdp", FULL, FULL.zeros(), MU0)


@pytest.mark.parametrize("policy", [FULL, ALIASED], ids=["full", "aliased"])
def test_fisher_times_compatible_w_is_the_gradient_and_w_is_minimum_norm(policy):
    """Chapter 5's corollary ch05-cor-natural: F w = grad J, and the fitted w is pinv(F) grad J."""
    rng = np.random.default_rng(4)
    for _ in range(5):
        theta = rng.normal(size=policy.shape)
        pi = policy.state_matrix(theta)
        d = cp._discounted_weights(MDP, pi, MU0)                                # un-normalised d^pi
        psi = cp.compatible_features(policy, theta)
        F = np.einsum("s,sa,sai,saj->ij", d, pi, psi, psi)
        grad = exact.discounted_objective_gradient(MDP, policy, theta, MU0).ravel()
        w = cp.fit_compatible(MDP, policy, theta, MU0)
        np.testing.assert_allclose(F @ w, grad, atol=1e-12)
        np.testing.assert_allclose(w, np.linalg.pinv(F) @ grad, atol=1e-12)


@pytest.mark.parametrize("policy", [FULL, ALIASED], ids=["full", "aliased"])
def test_critic_part_orthogonal_to_the_features_does_not_change_the_gradient(policy):
    """Chapter 5's lemma ch05-lem-projection, discounted form: only the projection on span(psi) counts."""
    rng = np.random.default_rng(5)
    for _ in range(5):
        theta = rng.normal(size=policy.shape)
        pi = policy.state_matrix(theta)
        weights = MDP.discounted_state_distribution(pi, MU0)[:, None] * pi
        psi = cp.compatible_features(policy, theta)
        g = rng.normal(size=(4, 2))
        q_perp = g - psi @ cp.fit_critic(psi, g, weights)
        f = psi @ cp.fit_compatible(MDP, policy, theta, MU0)
        np.testing.assert_allclose(cp.gradient_from_critic(MDP, policy, theta, MU0, f + 10 * q_perp),
                                   cp.gradient_from_critic(MDP, policy, theta, MU0, f), atol=1e-12)
        assert np.abs(10 * q_perp).max() > 0.1                                   # the added part is not small


def test_an_int_rng_is_converted_once_so_every_iteration_draws_new_numbers():
    # alpha = 1e-12 leaves the policy unchanged to 1e-12: with the random numbers of the first
    # iteration reused (the old bug: the generator rebuilt from the int every iteration) the
    # second step would repeat the first to ~1e-12; with fresh numbers the two batches differ.
    path = cp.compatible_policy_iteration(MDP, FULL, MU0, alpha=1e-12, n_iters=2, n_episodes=20, horizon=10, rng=7)
    steps = np.diff(path, axis=0) / 1e-12
    assert np.abs(steps[0] - steps[1]).max() > 1e-3 * np.abs(steps[0]).max()
    same = cp.compatible_policy_iteration(MDP, FULL, MU0, alpha=1e-12, n_iters=2, n_episodes=20, horizon=10,
                                          rng=np.random.default_rng(7))
    np.testing.assert_array_equal(path, same)


def test_inputs_are_validated():
    with pytest.raises(ValueError, match="mu0 must sum to 1"):
        cp.compatible_policy_iteration(MDP, FULL, np.full(4, 0.5), alpha=0.1, n_iters=1)
    with pytest.raises(ValueError, match="theta0"):
        cp.compatible_policy_iteration(MDP, FULL, MU0, alpha=0.1, n_iters=1, theta0=np.full(FULL.shape, np.inf))
    with pytest.raises(ValueError, match="mu0 must have shape"):
        cp.fit_compatible(MDP, FULL, FULL.zeros(), np.full(3, 1 / 3))
    with pytest.raises(ValueError, match="f must have shape"):
        cp.gradient_from_critic(MDP, FULL, FULL.zeros(), MU0, np.zeros((4, 3)))
    with pytest.raises(ValueError, match="weights must be non-negative"):
        cp.fit_critic(np.ones((4, 2, 3)), np.ones((4, 2)), -np.ones((4, 2)))
    with pytest.raises(ValueError, match="theta must have shape"):
        cp.compatible_features(FULL, np.zeros(3))
    with pytest.raises(FloatingPointError, match="compatible_policy_iteration diverged"):
        cp.compatible_policy_iteration(MDP, FULL, MU0, alpha=1e20, n_iters=3, n_episodes=5, horizon=5, rng=0)
