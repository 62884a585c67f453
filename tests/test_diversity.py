import numpy as np
import pytest
from scipy import integrate, stats

from course_lib import diversity as dv
from course_lib.testbeds import chain_mdp


def random_policies(rng, n, S=6, A=4):
    return rng.dirichlet(np.ones(A) * 0.5, size=(n, S))


def test_tv_known_values_and_range():
    assert dv.tv_distance([1, 0, 0], [0, 1, 0]) == 1.0
    assert dv.tv_distance([0.2, 0.8], [0.2, 0.8]) == 0.0
    p, q = random_policies(np.random.default_rng(0), 2)
    d = dv.tv_distance(p, q)
    assert d.shape == (6,) and np.all((0 <= d) & (d <= 1))
    # TV is the largest difference in probability over events: max_B p(B) - q(B) = sum of positive parts
    np.testing.assert_allclose(d, np.clip(p - q, 0, None).sum(axis=-1))


def test_policy_distance_is_a_metric():
    rng = np.random.default_rng(1)
    rho = rng.dirichlet(np.ones(6))
    for _ in range(200):
        a, b, c = random_policies(rng, 3)
        dab, dba = dv.policy_distance(a, b, rho), dv.policy_distance(b, a, rho)
        assert dab == dba and dv.policy_distance(a, a, rho) == 0.0
        assert dab <= dv.policy_distance(a, c, rho) + dv.policy_distance(c, b, rho) + 1e-12


def test_uniqueness_is_the_nearest_reference():
    rng = np.random.default_rng(2)
    pi, *refs = random_policies(rng, 4)
    assert dv.uniqueness(pi, refs) == min(dv.policy_distance(pi, r) for r in refs)
    assert dv.uniqueness(refs[1], refs) == 0.0


def test_gaussian_tv_closed_form_against_quadrature():
    for mu, s in ((0.0, 1.0), (0.7, 0.5), (3.0, 2.0)):
        exact = dv.gaussian_tv([0.0], [mu], [s])
        quad = 0.5 * integrate.quad(lambda x: abs(stats.norm.pdf(x, 0, s) - stats.norm.pdf(x, mu, s)), -30, 30,
                                    points=[mu / 2], limit=200)[0]
        assert exact == pytest.approx(quad, abs=1e-8)
    # in d dimensions it depends on the Mahalanobis distance only
    assert dv.gaussian_tv([0, 0], [3, 4], [1, 1]) == pytest.approx(float(dv.gaussian_tv([0], [5], [1])))


def test_gaussian_tv_mc_unbiased_within_4_se():
    rng = np.random.default_rng(3)
    est, se = dv.gaussian_tv_mc([0.0, 0.0], [0.5, 0.5], [0.4, -0.3], [0.5, 0.5], n_samples=20_000, rng=rng)
    exact = dv.gaussian_tv([0.0, 0.0], [0.4, -0.3], [0.5, 0.5])
    assert abs(est - exact) < 4 * se
    # unequal variances in 1-D against quadrature
    est, se = dv.gaussian_tv_mc([0.0], [1.0], [0.5], [2.0], n_samples=40_000, rng=rng)
    quad = 0.5 * integrate.quad(lambda x: abs(stats.norm.pdf(x, 0, 1) - stats.norm.pdf(x, 0.5, 2)), -40, 40, limit=200)[0]
    assert abs(est - quad) < 4 * se


def test_trajectory_estimate_is_unbiased_for_the_visitation_distance():
    mdp = chain_mdp()
    rng = np.random.default_rng(4)
    pi, ref = rng.dirichlet(np.ones(mdp.n_actions), size=(2, mdp.n_states))
    mu0 = np.eye(mdp.n_states)[0]
    T = 12
    rho = dv.visitation_distribution(mdp, pi, mu0, T)
    exact = dv.policy_distance(pi, ref, rho)
    states, _, _ = mdp.sample_trajectories(pi, mu0, T, n_runs=4000, rng=rng)
    est = dv.trajectory_distance(states[:, :T], pi, ref)
    assert abs(est.mean() - exact) < 4 * est.std(ddof=1) / np.sqrt(len(est))
    np.testing.assert_allclose(rho.sum(), 1.0)


def test_bad_inputs():
    with pytest.raises(ValueError, match="sum to 1"):
        dv.tv_distance([0.5, 0.6], [0.5, 0.5])
    with pytest.raises(ValueError, match="non-negative"):
        dv.tv_distance([1.5, -0.5], [0.5, 0.5])
    with pytest.raises(ValueError, match="same number of actions"):
        dv.tv_distance([1.0, 0.0], [1.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="empty"):
        dv.uniqueness(np.full((2, 2), 0.5), [])
    with pytest.raises(ValueError, match="rho must have shape"):
        dv.policy_distance(np.full((2, 2), 0.5), np.full((2, 2), 0.5), rho=[1.0])
    with pytest.raises(ValueError, match="rho must sum to 1"):
        dv.policy_distance(np.full((2, 2), 0.5), np.full((2, 2), 0.5), rho=[0.7, 0.7])
    with pytest.raises(ValueError, match="positive"):
        dv.gaussian_tv([0.0], [1.0], [0.0])
    with pytest.raises(ValueError, match="same length d"):
        dv.gaussian_tv([0.0, 0.0], [1.0, 1.0, 1.0], [1.0])
    with pytest.raises(ValueError, match="same length d"):       # a length-1 mean is not broadcast over d
        dv.gaussian_tv([0.0], [1.0, 1.0], [1.0])
    with pytest.raises(ValueError, match="std_q must be positive"):
        dv.gaussian_tv_mc([0.0], [1.0], [0.0], [-1.0])
    with pytest.raises(ValueError, match="std_p must broadcast"):
        dv.gaussian_tv_mc([0.0, 0.0], [1.0, 1.0, 1.0], [0.0, 0.0], [1.0])
    with pytest.raises(ValueError, match="n_samples"):
        dv.gaussian_tv_mc([0.0], [1.0], [0.0], [1.0], n_samples=1)
    with pytest.raises(ValueError, match="states must be integer index"):
        dv.trajectory_distance(np.array([[0, 9]]), np.full((2, 2), 0.5), np.full((2, 2), 0.5))
    with pytest.raises(ValueError, match="horizon"):
        dv.visitation_distribution(chain_mdp(), np.full((4, 2), 0.5), np.eye(4)[0], 0)


def test_one_reference_given_as_an_array_is_one_reference():
    # the old code iterated over the rows of a single (S, A) array and returned 0.50
    pi = np.array([[1.0, 0.0], [0.0, 1.0]])
    ref = np.array([[0.25, 0.75], [0.75, 0.25]])
    assert dv.uniqueness(pi, ref) == pytest.approx(0.75)
    assert dv.uniqueness(pi, [ref]) == pytest.approx(0.75)
    assert dv.uniqueness(pi, np.stack([ref, pi])) == 0.0             # a stack (n_refs, S, A): the nearest
    with pytest.raises(ValueError, match="references must be one policy"):
        dv.uniqueness(pi, ref[0])
    with pytest.raises(ValueError, match="references must be one policy"):
        dv.uniqueness(pi, np.full((2, 3), 1 / 3))


def test_more_bad_inputs():
    with pytest.raises(ValueError, match="states must be integer index"):
        dv.trajectory_distance(np.array([[0, -1]]), np.full((2, 2), 0.5), np.full((2, 2), 0.5))   # -1 is refused
    with pytest.raises(TypeError, match="states"):
        dv.trajectory_distance(np.array([[0.0, 1.0]]), np.full((2, 2), 0.5), np.full((2, 2), 0.5))
    with pytest.raises(ValueError, match="pi_i and pi_j must have the same shape"):
        dv.policy_distance(np.full((2, 2), 0.5), np.full((3, 2), 0.5))
    with pytest.raises(ValueError, match="mu0 must sum to 1"):
        dv.visitation_distribution(chain_mdp(), np.full((4, 2), 0.5), 2 * np.eye(4)[0], 3)
    with pytest.raises(TypeError, match="horizon"):
        dv.visitation_distribution(chain_mdp(), np.full((4, 2), 0.5), np.eye(4)[0], 2.5)
    with pytest.raises(ValueError, match="mu_p must be finite"):
        dv.gaussian_tv([np.nan], [0.0], [1.0])
    with pytest.raises(TypeError, match="n_samples"):
        dv.gaussian_tv_mc([0.0], [1.0], [0.0], [1.0], n_samples=2.5)
