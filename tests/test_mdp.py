"""FiniteMDP against answers worked out by hand, identities, and every validation error."""
import numpy as np
import pytest

from course_lib.mdp import FiniteMDP


def two_state(gamma=0.9):
    # action 0 stays, action 1 switches; reward 1 for being in state 1
    P = [[[1, 0], [0, 1]], [[0, 1], [1, 0]]]
    R = [[0, 0], [1, 1]]
    return FiniteMDP(P, R, gamma)


def random_mdp(S=6, A=3, gamma=0.8, seed=0):
    rng = np.random.default_rng(seed)
    P = rng.random((S, A, S)) ** 3
    P /= P.sum(axis=2, keepdims=True)
    return FiniteMDP(P, rng.normal(size=(S, A)), gamma)


def random_policy(mdp, seed=1):
    pi = np.random.default_rng(seed).random((mdp.n_states, mdp.n_actions))
    return pi / pi.sum(axis=1, keepdims=True)


# ------------------------------------------------------------ textbook answers
def test_two_state_by_hand():
    # Optimal: in state 0 switch (get to the rewarding state), in state 1 stay.
    # V*(1) = 1/(1-g) = 10, V*(0) = 0 + g V*(1) = 9.
    mdp = two_state()
    for sol in (mdp.value_iteration(tol=1e-12), mdp.policy_iteration()):
        np.testing.assert_allclose(sol.v, [9.0, 10.0], atol=1e-10)
        np.testing.assert_array_equal(sol.policy, [[0, 1], [1, 0]])
    np.testing.assert_allclose(mdp.value_iteration().q, [[8.1, 9.0], [10.0, 9.1]], atol=1e-9)


def test_uniform_policy_by_hand():
    # Under the uniform policy P_pi = [[.5,.5],[.5,.5]], r_pi = [0, 1]:
    # V = r + g/2 (V0 + V1);  V0 + V1 = 1/(1-g)  =>  V0 = g/(2(1-g)), V1 = 1 + V0
    g = 0.9
    v = two_state(g).policy_evaluation(np.full((2, 2), 0.5))
    np.testing.assert_allclose(v, [g / (2 * (1 - g)), 1 + g / (2 * (1 - g))])


def test_gamma_zero_is_greedy_in_immediate_reward():
    mdp = random_mdp(gamma=0.0)
    sol = mdp.value_iteration()
    np.testing.assert_allclose(sol.v, mdp.R.max(axis=1))


def test_reward_sas_is_reduced():
    mdp = random_mdp()
    Rsas = np.random.default_rng(5).normal(size=mdp.P.shape)
    m2 = FiniteMDP(mdp.P, Rsas, mdp.gamma)
    np.testing.assert_allclose(m2.R, (mdp.P * Rsas).sum(axis=2))


# ------------------------------------------------------------------ identities
def test_solvers_agree_and_satisfy_bellman_optimality():
    mdp = random_mdp()
    vi, pi_ = mdp.value_iteration(tol=1e-12), mdp.policy_iteration()
    np.testing.assert_allclose(vi.v, pi_.v, atol=1e-10)
    np.testing.assert_allclose(mdp.bellman_optimality(pi_.v), pi_.v, atol=1e-10)  # (2.11)
    np.testing.assert_allclose(mdp.bellman_optimality_q(pi_.q), pi_.q, atol=1e-10)  # (2.12)
    np.testing.assert_allclose(mdp.policy_evaluation(pi_.policy), pi_.v, atol=1e-10)  # greedy policy (2.13) is optimal


def test_value_iteration_tolerance_is_honoured():
    mdp = random_mdp(gamma=0.95)
    exact = mdp.policy_iteration().v
    for tol in (1e-2, 1e-5, 1e-9):
        assert np.max(np.abs(mdp.value_iteration(tol=tol).v - exact)) <= tol


def test_value_iteration_contracts():
    mdp = random_mdp(gamma=0.9)
    exact = mdp.policy_iteration().v
    v = np.zeros(mdp.n_states)
    err0 = np.max(np.abs(v - exact))
    for k in range(1, 30):
        v = mdp.bellman_optimality(v)
        assert np.max(np.abs(v - exact)) <= mdp.gamma ** k * err0 + 1e-12


def test_policy_evaluation_is_fixed_point_of_expectation_operator():
    mdp = random_mdp()
    pi = random_policy(mdp)
    v = mdp.policy_evaluation(pi)
    np.testing.assert_allclose(mdp.bellman_expectation(v, pi), v, atol=1e-12)
    q = mdp.q_from_v(v)
    np.testing.assert_allclose((pi * q).sum(axis=1), v, atol=1e-12)


def test_greedy_policy_ties_go_to_lowest_action():
    mdp = two_state()
    np.testing.assert_array_equal(mdp.greedy_policy([[1.0, 1.0], [0.0, 2.0]]), [[1, 0], [0, 1]])


def test_stationary_distribution():
    mdp = random_mdp()
    pi = random_policy(mdp)
    d = mdp.stationary_distribution(pi)
    np.testing.assert_allclose(d @ mdp.transition_matrix(pi), d, atol=1e-12)
    assert abs(d.sum() - 1) < 1e-12 and (d >= 0).all()


def test_stationary_distribution_by_hand():
    # uniform policy on the two-state chain: symmetric, so d = (1/2, 1/2)
    np.testing.assert_allclose(two_state().stationary_distribution(np.full((2, 2), 0.5)), [0.5, 0.5])


def test_stationary_distribution_not_unique():
    mdp = two_state()
    with pytest.raises(ValueError, match="not unique: the chain has 2 closed recurrent classes"):
        mdp.stationary_distribution([[1, 0], [1, 0]])  # "stay" everywhere


def test_discounted_state_distribution_identity():
    mdp = random_mdp()
    pi = random_policy(mdp)
    mu0 = np.full(mdp.n_states, 1 / mdp.n_states)
    d = mdp.discounted_state_distribution(pi, mu0)
    assert abs(d.sum() - 1) < 1e-12
    np.testing.assert_allclose(mu0 @ mdp.policy_evaluation(pi), d @ mdp.reward_vector(pi) / (1 - mdp.gamma))


def test_sample_trajectories_reproducible_and_consistent():
    mdp = random_mdp()
    pi = random_policy(mdp)
    mu0 = np.eye(mdp.n_states)[0]
    a = mdp.sample_trajectories(pi, mu0, 20, n_runs=5, rng=3)
    b = mdp.sample_trajectories(pi, mu0, 20, n_runs=5, rng=3)
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x, y)
    states, actions, rewards = a
    assert states.shape == (5, 21) and actions.shape == rewards.shape == (5, 20)
    assert (states[:, 0] == 0).all()
    # no transition of probability zero is ever sampled
    assert (mdp.P[states[:, :-1], actions, states[:, 1:]] > 0).all()


def test_monte_carlo_return_is_unbiased():
    """Mean discounted return of simulated paths matches V^pi within 4 standard errors."""
    mdp = random_mdp(gamma=0.7)
    pi = random_policy(mdp)
    mu0 = np.eye(mdp.n_states)[2]
    T = 80  # gamma^80 ~ 4e-13: truncation bias negligible
    _, _, r = mdp.sample_trajectories(pi, mu0, T, n_runs=4000, rng=11)
    G = r @ mdp.gamma ** np.arange(T)
    se = G.std(ddof=1) / np.sqrt(len(G))
    assert abs(G.mean() - mdp.policy_evaluation(pi)[2]) < 4 * se


# ------------------------------------------------------------------ bad inputs
GOOD_P = np.array([[[1.0, 0.0], [0.0, 1.0]], [[0.0, 1.0], [1.0, 0.0]]])
GOOD_R = np.zeros((2, 2))


@pytest.mark.parametrize("P, R, gamma, exc, msg", [
    (GOOD_P[0], GOOD_R, 0.9, ValueError, r"P must have shape \(S, A, S\).*got shape \(2, 2\)"),
    (np.ones((2, 2, 3)) / 3, GOOD_R, 0.9, ValueError, r"P must have shape \(S, A, S\)"),
    (GOOD_P * [1, 1], np.zeros((2, 3)), 0.9, ValueError, r"R must have shape \(S, A\) = \(2, 2\)"),
    (np.where(GOOD_P == 1, 1.2, -0.2), GOOD_R, 0.9, ValueError, r"P must have non-negative entries; P\[0, 0, 1\] = -0.2"),
    (GOOD_P * 0.93, GOOD_R, 0.9, ValueError, r"P must sum to 1 along its last axis; P\[0, 0\] sums to 0.93"),
    (np.array([[[1, 0], [0, 1]], [[0, 1], [0.5, 0.4]]]), GOOD_R, 0.9, ValueError, r"P\[1, 1\] .*sums to 0.9"),
    (np.where(GOOD_P == 1, np.nan, 0), GOOD_R, 0.9, ValueError, r"P must be finite; got 4 NaN/inf entries"),
    (GOOD_P, [[0, np.inf], [0, 0]], 0.9, ValueError, r"R must be finite; got 1 NaN/inf entries"),
    (GOOD_P, [[0, np.nan], [0, 0]], 0.9, ValueError, r"R must be finite"),
    (GOOD_P, GOOD_R, 1.0, ValueError, r"gamma must satisfy 0 <= gamma < 1; got 1.0"),
    (GOOD_P, GOOD_R, -0.1, ValueError, r"gamma must satisfy 0 <= gamma < 1; got -0.1"),
    (GOOD_P, GOOD_R, float("nan"), ValueError, r"gamma must be a finite real number; got nan"),
    (GOOD_P, GOOD_R, "0.9", TypeError, r"gamma must be a finite real number"),
    (GOOD_P, GOOD_R, None, TypeError, r"gamma must be a finite real number"),
    ("abc", GOOD_R, 0.9, TypeError, r"P must be a real array"),
    (np.zeros((0, 1, 0)), np.zeros((0, 1)), 0.9, ValueError, r"S, A >= 1"),
])
def test_constructor_validation(P, R, gamma, exc, msg):
    with pytest.raises(exc, match=msg):
        FiniteMDP(P, R, gamma)


@pytest.mark.parametrize("pi, msg", [
    ([[0.5, 0.5]], r"pi must have shape \(S, A\) = \(2, 2\); got shape \(1, 2\)"),
    ([[0.5, 0.6], [1, 0]], r"pi must sum to 1 along its last axis; pi\[0\] sums to 1.1"),
    ([[1.5, -0.5], [1, 0]], r"pi must have non-negative entries; pi\[0, 1\] = -0.5"),
    ([[np.nan, 1], [1, 0]], r"pi must be finite"),
])
def test_bad_policy(pi, msg):
    with pytest.raises(ValueError, match=msg):
        two_state().policy_evaluation(pi)


def test_bad_value_and_distribution_inputs():
    mdp = two_state()
    with pytest.raises(ValueError, match=r"v must have shape \(S,\) = \(2,\); got shape \(3,\)"):
        mdp.q_from_v([1, 2, 3])
    with pytest.raises(ValueError, match=r"mu0 must sum to 1 along its last axis; mu0 sums to 0.6"):
        mdp.discounted_state_distribution(np.full((2, 2), 0.5), [0.3, 0.3])
    with pytest.raises(ValueError, match=r"q must have shape \(S, A\)"):
        mdp.greedy_policy([1.0, 2.0])
    with pytest.raises(ValueError, match=r"tol must satisfy 0 < tol; got 0"):
        mdp.value_iteration(tol=0)
    with pytest.raises(ValueError, match="n_steps must be an integer >= 1"):
        mdp.sample_trajectories(np.full((2, 2), 0.5), [1, 0], 0)
    with pytest.raises(ValueError, match="need 2 state names and 2 action names"):
        FiniteMDP(GOOD_P, GOOD_R, 0.5, state_names=["a"])


def test_arrays_are_read_only():
    mdp = two_state()
    with pytest.raises(ValueError):
        mdp.P[0, 0, 0] = 0.5


def test_linear_programming_agrees():
    mdp = random_mdp(gamma=0.9)
    lp, pi_ = mdp.linear_programming(), mdp.policy_iteration()
    np.testing.assert_allclose(lp.v, pi_.v, atol=1e-8)
    np.testing.assert_allclose(two_state().linear_programming().v, [9, 10], atol=1e-8)


def test_simulator_reward_and_draw_order():
    """mdp.simulator: reward R[s, a] bit for bit, and the draw order starts, then (actions, transitions) per step."""
    from course_lib.envs.batched import BatchEnv
    from course_lib.sampling import inverse_cdf

    g0 = np.random.default_rng(5)
    P, R = g0.dirichlet(np.ones(4), size=(4, 3)), g0.normal(size=(4, 3))
    mdp, pi = FiniteMDP(P, R, 0.9), g0.dirichlet(np.ones(3), size=4)
    g = np.random.default_rng(1)
    sim = mdp.simulator(6, rng=g)
    assert isinstance(sim, BatchEnv) and np.array_equal(sim.mu0, np.full(4, 0.25))
    s, _ = sim.reset()
    ref = np.random.default_rng(1)
    s_ref = inverse_cdf(np.repeat(np.cumsum(sim.mu0)[None], 6, 0), ref.random(6))
    for _ in range(30):
        a = inverse_cdf(np.cumsum(pi[s], axis=1), g.random(6))
        a_ref = inverse_cdf(np.cumsum(pi[s_ref], axis=1), ref.random(6))
        s2, r, term, trunc, _ = sim.step(a)
        assert np.array_equal(r, mdp.R[s, a]) and not term.any() and not trunc.any()
        s_ref = inverse_cdf(np.cumsum(P, axis=2)[s_ref, a_ref], ref.random(6))
        assert np.array_equal(s2, s_ref)
        s = s2
    with pytest.raises(ValueError, match=r"mu0\b"):
        mdp.simulator(2, [0.5, 0.5, 0.5, 0.5])
    with pytest.raises(ValueError, match=r"mu0\b"):
        mdp.simulator(2, [1.5, -0.5, 0, 0])
    with pytest.raises(ValueError, match=r"mu0\b"):
        mdp.simulator(2, [1, 0])


def test_greedy_policy_refuses_a_negative_tolerance():
    """Old: tol=-1 was accepted (no action within -1 of the max: every row picked action 0). Now: ValueError."""
    with pytest.raises(ValueError, match=r"tol must satisfy 0 <= tol; got -1"):
        two_state().greedy_policy(np.eye(2), tol=-1)


def test_policy_iteration_and_check_distribution_name_their_argument():
    mdp = two_state()
    with pytest.raises(ValueError, match=r"pi0 must have shape \(S, A\)"):
        mdp.policy_iteration(pi0=[[1.0, 0.0]])
    with pytest.raises(ValueError, match="pi0 must have non-negative entries"):
        mdp.policy_iteration(pi0=[[1.5, -0.5], [1, 0]])
    with pytest.raises(ValueError, match="mu must sum to 1"):
        mdp.check_distribution([0.5, 0.6], "mu")
