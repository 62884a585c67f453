import numpy as np
import pytest

from course_lib.hybrid import actor_critic as ac
from course_lib.pg.kimura import kimura
from course_lib.pg.lab import lab_problems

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
