import numpy as np
import pytest

from course_lib.gradcheck import numerical_gradient
from course_lib.policies import SoftmaxPolicy


def test_grad_log_prob_matches_finite_differences():
    rng = np.random.default_rng(0)
    pol = SoftmaxPolicy(rng.normal(size=(5, 3)), 4)
    theta = rng.normal(size=pol.shape)
    for obs in range(5):
        for a in range(4):
            num = numerical_gradient(lambda th: pol.log_prob(th, obs, a), theta)
            np.testing.assert_allclose(pol.grad_log_prob(theta, obs, a), num, atol=1e-8)


def test_state_grad_matches_finite_differences():
    rng = np.random.default_rng(1)
    pol = SoftmaxPolicy(rng.normal(size=(3, 2)), 3, obs_of=np.array([0, 1, 1, 2, 0]))
    theta = rng.normal(size=pol.shape)
    G = pol.state_grad(theta)
    for s in range(5):
        for a in range(3):
            np.testing.assert_allclose(G[s, a], numerical_gradient(lambda th: pol.state_matrix(th)[s, a], theta), atol=1e-8)


def test_probs_are_stable_for_huge_logits():
    pol = SoftmaxPolicy(np.eye(2), 2)
    theta = np.array([[1000.0, 0.0], [0.0, -1000.0]])
    p = pol.probs(theta, np.array([0, 1]))
    assert np.isfinite(p).all() and np.allclose(p, [[1, 0], [1, 0]])
    assert np.isfinite(pol.log_prob(theta, 0, 1)) and pol.log_prob(theta, 0, 1) == pytest.approx(-1000.0)


def test_eligibility_has_zero_mean():
    # E_a[grad log mu_a] = 0: the fact behind every baseline
    rng = np.random.default_rng(2)
    pol = SoftmaxPolicy(rng.normal(size=(2, 3)), 3)
    theta = rng.normal(size=pol.shape)
    p = pol.probs(theta, 1)
    mean = sum(p[a] * pol.grad_log_prob(theta, 1, a) for a in range(3))
    np.testing.assert_allclose(mean, 0.0, atol=1e-14)


def test_aliased_states_share_action_probabilities():
    pol = SoftmaxPolicy(np.eye(2), 2, obs_of=np.array([0, 1, 1]))
    pi = pol.state_matrix(np.array([[0.3, -0.2], [1.0, 0.0]]))
    np.testing.assert_array_equal(pi[1], pi[2])


def test_batched_sampling_frequencies_and_seed():
    pol = SoftmaxPolicy(np.eye(1), 3)
    theta = np.tile(np.array([[0.0, 1.0, 2.0]]), (20000, 1, 1))
    a = pol.sample(theta, np.zeros(20000, dtype=int), rng=0)
    p = pol.probs(theta[0], 0)
    freq = np.bincount(a, minlength=3) / a.size
    assert np.all(np.abs(freq - p) < 4 * np.sqrt(p * (1 - p) / a.size))
    np.testing.assert_array_equal(a, pol.sample(theta, np.zeros(20000, dtype=int), rng=0))


@pytest.mark.parametrize("args, msg", [
    ((np.ones(3), 2), r"features must have shape \(n_obs, K\)"),
    ((np.eye(2), 1), "n_actions must be an integer >= 2"),
    ((np.eye(2), 2, np.array([0, 2])), r"obs_of must be integer index\(es\) in \[0, 2\)"),
    ((np.eye(2), 2, np.array([0.0, 1.0])), r"obs_of must be integer index\(es\)"),
    ((np.array([[np.inf]]), 2), "features must be finite"),
])
def test_bad_construction(args, msg):
    with pytest.raises(ValueError, match=msg):
        SoftmaxPolicy(*args)


def test_bad_theta():
    with pytest.raises(ValueError, match=r"theta must have shape \(K, A\) = \(2, 2\)"):
        SoftmaxPolicy(np.eye(2), 2).probs(np.zeros((3, 2)), 0)


def test_complex_theta_gives_exact_derivatives_by_the_complex_step():
    """A complex theta flows through every exact method, so the complex step of pi reproduces
    state_grad to machine precision; sampling refuses it."""
    from course_lib.gradcheck import complex_step_gradient

    rng = np.random.default_rng(3)
    pol = SoftmaxPolicy(rng.normal(size=(3, 2)), n_actions=3, obs_of=np.array([0, 1, 2, 1]))
    theta = rng.normal(size=pol.shape) * 3
    J = complex_step_gradient(pol.state_matrix, theta)              # (S, A, K, A)
    assert np.max(np.abs(J - pol.state_grad(theta))) < 1e-14
    lp = complex_step_gradient(lambda th: pol.log_prob(th, 1, 2), theta)
    assert np.max(np.abs(lp - pol.grad_log_prob(theta, 1, 2))) < 1e-14
    with pytest.raises(TypeError, match="theta must be real"):
        pol.sample(theta + 0j, 0, rng=0)


def test_negative_indices_are_refused():
    """Old: obs or a = -1 silently meant the last one. Now: ValueError naming the argument."""
    pol = SoftmaxPolicy(np.eye(3), n_actions=2)
    theta = np.zeros((3, 2))
    for call, name in [(lambda: pol.log_prob(theta, -1, 0), "obs"), (lambda: pol.log_prob(theta, 0, -1), "a"),
                       (lambda: pol.grad_log_prob(theta, 0, -1), "a"), (lambda: pol.logits(theta, -1), "obs"),
                       (lambda: pol.probs(theta, np.array([0, 3])), "obs")]:
        with pytest.raises(ValueError, match=rf"{name} must be (an )?integer index"):
            call()
    with pytest.raises(ValueError, match="theta must be finite"):
        pol.probs(np.full((3, 2), np.nan), 0)
    with pytest.raises(ValueError, match=r"a must have the shape of obs"):
        pol.log_prob(theta, np.array([0, 1]), 0)
    with pytest.raises(ValueError, match="theta0 must be finite"):
        pol.batch_theta(np.full((3, 2), np.inf), 2)


def test_act_is_sample_then_grad_log_prob():
    pol = SoftmaxPolicy(np.eye(3), 2)
    theta = np.random.default_rng(0).normal(size=(5, 3, 2))
    obs = np.array([0, 1, 2, 1, 0])
    a, score = pol.act(theta, obs, np.random.default_rng(7))
    a2 = pol.sample(theta, obs, np.random.default_rng(7))
    np.testing.assert_array_equal(a, a2)
    np.testing.assert_array_equal(score, pol.grad_log_prob(theta, obs, a2))
