"""Exact trajectory enumeration: probabilities, marginals, rewards, scores, and refusals."""
import numpy as np
import pytest

from course_lib.testbeds import corridor_mdp, lab_problems
from course_lib.pg.trajectories import MAX_TRAJECTORIES, enumerate_trajectories
from course_lib.policies import SoftmaxPolicy

MDP, FULL, ALIASED = lab_problems()
THETA = np.array([[0.4, -0.2], [0.1, 0.3], [-0.5, 0.2], [0.3, 0.0]])
MU0 = np.array([0.4, 0.3, 0.2, 0.1])


@pytest.mark.parametrize("policy, theta", [(FULL, THETA), (ALIASED, THETA[:3])])
def test_state_marginals_are_mu0_times_powers_of_P_pi(policy, theta):
    H = 4
    tr = enumerate_trajectories(MDP, policy, theta, MU0, H)
    assert abs(tr.prob.sum() - 1) < 1e-12 and (tr.prob > 0).all()
    P_pi = MDP.transition_matrix(policy.state_matrix(theta))
    marginal = MU0.copy()
    for t in range(H + 1):
        by_enumeration = np.bincount(tr.states[:, t], weights=tr.prob, minlength=MDP.n_states)
        np.testing.assert_allclose(by_enumeration, marginal, atol=1e-13)
        marginal = marginal @ P_pi


def test_expected_reward_per_step_and_scores():
    H = 3
    tr = enumerate_trajectories(MDP, FULL, THETA, MU0, H)
    pi = FULL.state_matrix(THETA)
    P_pi, r_pi = MDP.transition_matrix(pi), MDP.reward_vector(pi)
    marginal = MU0.copy()
    for t in range(H):
        assert abs(tr.expect(tr.rewards[:, t]) - marginal @ r_pi) < 1e-13
        marginal = marginal @ P_pi
    n = 7
    for t in range(H):
        s, a = tr.states[n, t], tr.actions[n, t]
        np.testing.assert_allclose(tr.scores[n, t], FULL.grad_log_prob(THETA, s, a), atol=1e-15)
    # the product form of p(tau)
    s, a = tr.states[n], tr.actions[n]
    p = MU0[s[0]] * np.prod([pi[s[t], a[t]] * MDP.P[s[t], a[t], s[t + 1]] for t in range(H)])
    assert abs(tr.prob[n] - p) < 1e-15


def test_zero_probability_branches_are_pruned():
    # from state 0 of the chain: advance -> {1, 0}, rest -> 0: three branches per step
    tr = enumerate_trajectories(MDP, FULL, FULL.zeros(), [1, 0, 0, 0], 3)
    assert len(tr) == 3 ** 3 and tr.horizon == 3
    # a deterministic corridor under a uniform policy: two branches per step
    corridor = corridor_mdp(4)
    tr = enumerate_trajectories(corridor, SoftmaxPolicy(np.eye(4), 2), np.zeros((4, 2)), np.eye(4)[0], 5)
    assert len(tr) == 2 ** 5


def test_refuses_sizes_that_would_explode_naming_the_limit():
    with pytest.raises(ValueError, match="max_trajectories = 50"):
        enumerate_trajectories(MDP, FULL, THETA, MU0, 4, max_trajectories=50)
    with pytest.raises(ValueError, match=f"max_trajectories = {MAX_TRAJECTORIES}"):
        enumerate_trajectories(MDP, FULL, THETA, MU0, 12)


def test_bad_input():
    with pytest.raises(TypeError, match="mdp"):
        enumerate_trajectories("mdp", FULL, THETA, MU0, 2)
    with pytest.raises(TypeError, match="policy"):
        enumerate_trajectories(MDP, None, THETA, MU0, 2)
    with pytest.raises(ValueError, match="policy is for"):
        enumerate_trajectories(MDP, SoftmaxPolicy(np.eye(3), 2), THETA[:3], MU0, 2)
    with pytest.raises(ValueError, match="theta"):
        enumerate_trajectories(MDP, FULL, THETA[:3], MU0, 2)
    with pytest.raises(ValueError, match="theta"):
        enumerate_trajectories(MDP, FULL, THETA + 1e-3j, MU0, 2)
    with pytest.raises(ValueError, match="mu0"):
        enumerate_trajectories(MDP, FULL, THETA, [0.5, 0.5, 0.5, 0.0], 2)
    with pytest.raises(ValueError, match="mu0"):
        enumerate_trajectories(MDP, FULL, THETA, [1.0, 0.0], 2)
    for h in (0, 2.0, True):
        with pytest.raises(ValueError, match="horizon"):
            enumerate_trajectories(MDP, FULL, THETA, MU0, h)
    tr = enumerate_trajectories(MDP, FULL, THETA, MU0, 1)
    with pytest.raises(ValueError, match="one entry per trajectory"):
        tr.expect(np.ones(len(tr) + 1))
