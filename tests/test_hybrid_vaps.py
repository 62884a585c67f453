import numpy as np
import pytest

from course_lib.hybrid import vaps as vp
from course_lib.pg import exact
from course_lib.testbeds import chain_mdp, corridor_mdp
from course_lib.policies import SoftmaxPolicy

MDP = corridor_mdp(4, step_cost=0.1)
MU0 = np.eye(4)[0]


def test_boltzmann_and_bellman_residual_of_the_true_q_is_zero():
    pi = vp.boltzmann(np.zeros((4, 2)), 1.0)
    np.testing.assert_allclose(pi, 0.5)
    # the exact Q of a fixed policy satisfies the SARSA Bellman equation; iterate it as a fixed point
    Q, tau = np.zeros((4, 2)), 0.7
    for _ in range(2000):
        Q = MDP.R + MDP.gamma * MDP.P @ (vp.boltzmann(Q, tau) * Q).sum(-1)
    np.testing.assert_allclose(vp.sarsa_bellman_residual(MDP, Q, tau), 0.0, atol=1e-10)


def test_beta_zero_update_vanishes_at_a_bellman_solution():
    Q, tau = np.zeros((4, 2)), 0.7
    for _ in range(2000):
        Q = MDP.R + MDP.gamma * MDP.P @ (vp.boltzmann(Q, tau) * Q).sum(-1)
    U = vp.vaps_episode_updates(MDP, MU0, Q, beta=0.0, tau=tau, n_episodes=50, rng=0)
    np.testing.assert_allclose(U, 0.0, atol=1e-9)


def test_error_gradient_matches_finite_differences():
    rng = np.random.default_rng(1)
    Q = rng.normal(size=(3, 4, 2))
    s, a, s2 = np.array([0, 1, 2]), np.array([1, 0, 1]), np.array([1, 2, 3])
    r, term = np.array([0.2, -0.1, 1.0]), np.array([False, False, True])
    _, d_eps, _ = vp.vaps_grad_terms(Q, 0.7, 0.9, s, a, r, s2, term, 0.3, 0.5, 0.81)
    h = 1e-6
    for idx in [(0, 0, 1), (0, 1, 0), (0, 1, 1), (1, 2, 0), (2, 2, 1), (2, 3, 0)]:
        e = np.zeros_like(Q)
        e[idx] = h
        up = vp.vaps_grad_terms(Q + e, 0.7, 0.9, s, a, r, s2, term, 0.3, 0.5, 0.81)[0]
        dn = vp.vaps_grad_terms(Q - e, 0.7, 0.9, s, a, r, s2, term, 0.3, 0.5, 0.81)[0]
        assert d_eps[idx] == pytest.approx((up - dn)[idx[0]] / (2 * h), abs=1e-6)


def test_beta_one_is_unbiased_for_the_return_gradient_without_baseline():
    Q = np.random.default_rng(2).normal(0, 0.3, (4, 2))
    Q[3] = 0
    tau = 0.5
    U = vp.vaps_episode_updates(MDP, MU0, Q, beta=1.0, tau=tau, n_episodes=8000, rng=3)
    g = exact.discounted_objective_gradient(MDP, SoftmaxPolicy(np.eye(4), 2), Q / tau, MU0) / tau
    z = (U.mean(0) - g)[:3] / (U.std(0, ddof=1)[:3] / np.sqrt(len(U)))
    assert np.all(np.abs(z) < 4.5)


def test_online_learning_reaches_the_goal_and_is_reproducible():
    a, ra = vp.vaps(MDP, MU0, alpha=0.05, beta=0.5, tau=0.3, n_steps=4000, n_runs=4, rng=4)
    b, rb = vp.vaps(MDP, MU0, alpha=0.05, beta=0.5, tau=0.3, n_steps=4000, n_runs=4, rng=4)
    np.testing.assert_array_equal(a, b)
    assert (vp.boltzmann(a, 0.3)[:, :3, 1] > 0.5).mean() > 0.8           # mostly "right" in the corridor


def test_bad_inputs():
    with pytest.raises(ValueError, match="episodic"):
        vp.vaps(chain_mdp(), np.full(4, 0.25), alpha=0.1, beta=0.5, n_steps=10)
    with pytest.raises(ValueError, match="non-terminal"):
        vp.vaps(MDP, np.eye(4)[3], alpha=0.1, beta=0.5, n_steps=10)
    with pytest.raises(ValueError, match="beta"):
        vp.vaps(MDP, MU0, alpha=0.1, beta=1.5, n_steps=10)
    with pytest.raises(ValueError, match="tau"):
        vp.vaps(MDP, MU0, alpha=0.1, beta=0.5, tau=0.0, n_steps=10)
    with pytest.raises(FloatingPointError, match="diverged"):
        vp.vaps(MDP, MU0, alpha=1e300, beta=0.0, n_steps=200, rng=0)


def test_vaps_objective_gradient_is_the_mean_update():
    from course_lib.gradcheck import numerical_gradient
    tau, rng = 0.7, np.random.default_rng(2)
    Q = rng.normal(0, 0.3, (4, 2))
    Q[3] = 0.0
    for beta, b in ((0.0, 0.0), (0.5, 0.2), (1.0, 0.2)):
        g = -numerical_gradient(lambda q: vp.vaps_objective(MDP, MU0, q, beta=beta, tau=tau, baseline=b), Q)[:3]
        U = vp.vaps_episode_updates(MDP, MU0, Q, beta=beta, tau=tau, baseline=b, n_episodes=6000, rng=rng)[:, :3]
        z = (U.mean(0) - g) / (U.std(0, ddof=1) / np.sqrt(len(U)))
        assert np.abs(z).max() < 4.5, (beta, z)


def test_vaps_objective_vanishes_at_a_bellman_solution_when_beta_is_zero():
    Q, tau = np.zeros((4, 2)), 0.7
    for _ in range(2000):
        Q = MDP.R + MDP.gamma * MDP.P @ (vp.boltzmann(Q, tau) * Q).sum(-1)
    assert abs(vp.vaps_objective(MDP, MU0, Q, beta=0.0, tau=tau)) < 1e-18
    assert vp.vaps_objective(MDP, MU0, Q + 0.1 * np.eye(4, 2), beta=0.0, tau=tau) > 1e-4
    # beta = 1, b = 0: minus the discounted return of the Boltzmann policy
    pi = vp.boltzmann(Q, tau)
    J = MU0 @ MDP.policy_evaluation(pi)
    np.testing.assert_allclose(vp.vaps_objective(MDP, MU0, Q, beta=1.0, tau=tau), -J, rtol=1e-10)


@pytest.mark.parametrize("mu0, msg", [(np.array([2.0, 0, 0, 0]), "mu0 must sum to 1"),
                                      (np.array([1.5, -0.5, 0, 0]), "mu0 must have non-negative"),
                                      (np.ones(3) / 3, "mu0 must have shape"),
                                      (np.array([np.nan, 0, 0, 0]), "mu0 must be finite")])
def test_start_distribution_is_validated_everywhere(mu0, msg):
    for f in (lambda: vp.vaps(MDP, mu0, alpha=0.1, beta=0.5, n_steps=10),
              lambda: vp.vaps_episode_updates(MDP, mu0, np.zeros((4, 2)), beta=0.5, n_episodes=3),
              lambda: vp.vaps_objective(MDP, mu0, np.zeros((4, 2)), beta=0.5)):
        with pytest.raises(ValueError, match=msg):
            f()


def test_initial_q_is_validated_separately_and_may_be_shared_by_the_runs():
    with pytest.raises(ValueError, match="Q0 must have shape"):
        vp.vaps(MDP, MU0, alpha=0.1, beta=0.5, n_steps=10, n_runs=2, Q0=np.zeros((3, 4, 2)))
    with pytest.raises(ValueError, match="Q0 must be finite"):
        vp.vaps(MDP, MU0, alpha=0.1, beta=0.5, n_steps=10, Q0=np.full((4, 2), np.nan))
    Q0 = np.random.default_rng(0).normal(size=(4, 2))
    a, _ = vp.vaps(MDP, MU0, alpha=0.05, beta=0.5, n_steps=50, n_runs=2, Q0=Q0, rng=1)
    b, _ = vp.vaps(MDP, MU0, alpha=0.05, beta=0.5, n_steps=50, n_runs=2, Q0=np.stack([Q0, Q0]), rng=1)
    np.testing.assert_array_equal(a, b)


def test_divergence_by_magnitude_is_caught_before_overflow():
    # alpha = 1e8 takes Q far beyond 1e12 within a few steps, long before it would overflow to inf
    with pytest.raises(FloatingPointError, match="vaps diverged at step .* exceed 1e\\+12.*alpha"):
        vp.vaps(MDP, MU0, alpha=1e8, beta=0.0, n_steps=200, rng=0)


def test_rng_may_be_none_an_int_or_a_generator():
    a, _ = vp.vaps(MDP, MU0, alpha=0.05, beta=0.5, n_steps=30, rng=3)
    b, _ = vp.vaps(MDP, MU0, alpha=0.05, beta=0.5, n_steps=30, rng=np.random.default_rng(3))
    np.testing.assert_array_equal(a, b)
    assert np.isfinite(vp.vaps(MDP, MU0, alpha=0.05, beta=0.5, n_steps=30, rng=None)[0]).all()


def test_grad_terms_and_boltzmann_validate_their_arguments():
    Q, s, a = np.zeros((2, 4, 2)), np.array([0, 1]), np.array([1, 0])
    args = dict(r=np.zeros(2), s2=np.array([1, 2]), terminal=np.array([False, True]), beta=0.5, b=0.0,
                discount=np.ones(2))
    with pytest.raises(ValueError, match="s must be integer index"):
        vp.vaps_grad_terms(Q, 1.0, 0.9, np.array([0, -1]), a, **args)
    with pytest.raises(ValueError, match="a must"):
        vp.vaps_grad_terms(Q, 1.0, 0.9, s, np.array([0, 2]), **args)
    with pytest.raises(TypeError, match="terminal must be a boolean"):
        vp.vaps_grad_terms(Q, 1.0, 0.9, s, a, **(args | {"terminal": np.array([0, 1])}))
    with pytest.raises(ValueError, match="tau must"):
        vp.boltzmann(np.zeros((4, 2)), 0.0)
    with pytest.raises(ValueError, match="Q must have shape"):
        vp.sarsa_bellman_residual(MDP, np.zeros((4, 3)), 1.0)
    with pytest.raises(TypeError, match="mdp must be a FiniteMDP"):
        vp.sarsa_bellman_residual("corridor", np.zeros((4, 2)), 1.0)


def test_baseline_is_bounded_and_named_and_an_index_error_names_q():
    for f in (lambda b: vp.vaps(MDP, MU0, alpha=0.1, beta=0.5, baseline=b, n_steps=5, rng=0),
              lambda b: vp.vaps_episode_updates(MDP, MU0, np.zeros((4, 2)), beta=0.5, baseline=b, n_episodes=2, rng=0),
              lambda b: vp.vaps_objective(MDP, MU0, np.zeros((4, 2)), beta=0.5, baseline=b)):
        for b in (1e300, -1e300, 1e13):                      # old: "vaps diverged ...; reduce the step size alpha"
            with pytest.raises(ValueError, match="baseline must have magnitude <= 1e\\+12"):
                f(b)
    # a large (allowed) baseline that makes VAPS diverge is named as a possible cause, besides alpha
    with pytest.raises(FloatingPointError, match="alpha or the magnitude of the baseline"):
        vp.vaps(MDP, MU0, alpha=100.0, beta=1.0, baseline=1e11, n_steps=5, rng=0)
    # beta = 1 (REINFORCE) is valid at both ends of [0, 1]
    assert np.isfinite(vp.vaps_objective(MDP, MU0, np.zeros((4, 2)), beta=1.0, tau=1.0))
    # a Q-table whose action axis is too short for a: the message names Q's shape, not only a
    args = dict(r=np.zeros(2), s2=np.array([1, 2]), terminal=np.array([False, True]), beta=0.5, b=0.0,
                discount=np.ones(2))
    with pytest.raises(ValueError, match=r"a must .* actions, last axis of Q, shape \(2, 4, 1\)"):
        vp.vaps_grad_terms(np.zeros((2, 4, 1)), 1.0, 0.9, np.array([0, 1]), np.array([1, 0]), **args)
    with pytest.raises(ValueError, match=r"s2 must .* states, axis 1 of Q"):
        vp.vaps_grad_terms(np.zeros((2, 2, 2)), 1.0, 0.9, np.array([0, 1]), np.array([1, 0]), **args)
    with pytest.raises(ValueError, match="b must have magnitude"):
        vp.vaps_grad_terms(np.zeros((2, 4, 2)), 1.0, 0.9, np.array([0, 1]), np.array([1, 0]), **(args | {"b": 1e300}))
