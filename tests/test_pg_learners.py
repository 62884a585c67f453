"""The four pure policy-gradient methods: estimators against exact expectations, learners, inputs."""
import numpy as np
import pytest

from course_lib.mdp import FiniteMDP
from course_lib.pg import exact
from course_lib.pg.gpomdp import gpomdp_estimate, olpomdp
from course_lib.pg.kimura import kimura, kimura_estimate
from course_lib.testbeds import lab_problems
from course_lib.pg.marbach import marbach, marbach_estimate, reward_gradient, transition_likelihood_ratio
from course_lib.pg.reinforce import reinforce, reinforce_estimate
from course_lib.gradcheck import numerical_gradient as fd_grad

MDP, FULL, ALIASED = lab_problems()
THETA = np.array([[0.4, -0.2], [0.1, 0.3], [-0.5, 0.2], [0.3, 0.0]])
THETA_ALIASED = THETA[:3]


def within_4se(samples, target):
    mean = samples.mean(axis=0)
    se = samples.std(axis=0, ddof=1) / np.sqrt(samples.shape[0])
    return np.all(np.abs(mean - target) <= 4 * se + 1e-12), np.abs(mean - target) / np.maximum(se, 1e-300)


def test_gpomdp_is_unbiased_for_its_exact_finite_path_expectation():
    for beta in (0.0, 0.8):
        est = gpomdp_estimate(MDP, ALIASED, THETA_ALIASED, beta=beta, T=200, n_runs=600, rng=1)
        ok, z = within_4se(est.reshape(600, -1), exact.gpomdp_expectation(MDP, ALIASED, THETA_ALIASED, beta, 200).ravel())
        assert ok, z


def test_kimura_expectation_does_not_depend_on_the_baseline():
    target = exact.gpomdp_expectation(MDP, FULL, THETA, 0.7, 150).ravel()
    for b in (0.0, 0.3):
        est = kimura_estimate(MDP, FULL, THETA, gamma=0.7, T=150, baseline=b, n_runs=600, rng=2)
        ok, z = within_4se(est.reshape(600, -1), target)
        assert ok, z


def test_reinforce_cycles_are_unbiased():
    eta = exact.average_reward(MDP, FULL, THETA)
    d0 = MDP.stationary_distribution(FULL.state_matrix(THETA))[0]
    terms, lengths = reinforce_estimate(MDP, FULL, THETA, reset_state=0, baseline=eta, n_steps=3000, n_runs=100, rng=3)
    ok, z = within_4se(terms.reshape(len(terms), -1), (exact.average_reward_gradient(MDP, FULL, THETA) / d0).ravel())
    assert ok, z
    assert abs(lengths.mean() - 1 / d0) < 4 * lengths.std(ddof=1) / np.sqrt(lengths.size)  # E[T] = 1/d(i*)


def test_williams_episodic_form_follows_the_expected_episode_return():
    # one baseline per episode: E[(R - b) sum e] = grad E[R] for every constant b, and
    # E[R] = eta E[T] = eta / d(i*) -- not E[T] grad eta, which the renewal form follows
    d0 = lambda th: MDP.stationary_distribution(FULL.state_matrix(th))[0]  # noqa: E731
    grad_ER = fd_grad(lambda th: exact.average_reward(MDP, FULL, th) / d0(th), THETA).ravel()
    renewal_target = (exact.average_reward_gradient(MDP, FULL, THETA) / d0(THETA)).ravel()
    for b in (0.0, 0.3):
        terms, _ = reinforce_estimate(MDP, FULL, THETA, reset_state=0, baseline=b, n_steps=3000, n_runs=50,
                                      form="williams", rng=8)
        terms = terms.reshape(len(terms), -1)
        ok, z = within_4se(terms, grad_ER)
        assert ok, z
        se = terms.std(axis=0, ddof=1) / np.sqrt(len(terms))
        assert np.max(np.abs(terms.mean(axis=0) - renewal_target) / se) > 10   # a different objective


def test_reinforce_learner_with_its_adaptive_baseline_follows_grad_eta():
    # theta barely moves (alpha tiny), so the parameter change per step estimates the learner's
    # expected step / alpha: sum over ~n_steps / E[T] cycles of E[T] grad eta = n_steps grad eta.
    alpha, n_steps, n_runs = 1e-7, 3000, 200
    res = reinforce(MDP, FULL, alpha=alpha, reset_state=0, n_steps=n_steps, n_runs=n_runs, theta0=THETA,
                    baseline_rate=0.01, n_evals=2, rng=5)
    drift = (res.theta - THETA).reshape(n_runs, -1) / (alpha * n_steps)
    mean, se = drift.mean(axis=0), drift.std(axis=0, ddof=1) / np.sqrt(n_runs)
    grad = exact.average_reward_gradient(MDP, FULL, THETA).ravel()
    # the adaptive r_bar (3.4) starts at 0 and moves with the episode's own rewards, a bias; the
    # same learner with r_bar held at eta (same alpha, n, runs, random numbers) follows grad eta
    # within its standard error, and the paired difference isolates the adaptive baseline's bias
    eta = exact.average_reward(MDP, FULL, THETA)
    fixed = reinforce(MDP, FULL, alpha=alpha, reset_state=0, n_steps=n_steps, n_runs=n_runs, theta0=THETA,
                      fixed_baseline=eta, n_evals=2, rng=5)
    assert np.allclose(fixed.extra["r_bar"], eta)
    drift_fixed = (fixed.theta - THETA).reshape(n_runs, -1) / (alpha * n_steps)
    f_mean, f_se = drift_fixed.mean(axis=0), drift_fixed.std(axis=0, ddof=1) / np.sqrt(n_runs)
    assert np.all(np.abs(f_mean - grad) < 4 * f_se), (f_mean - grad) / f_se
    diff = drift - drift_fixed
    bias, bias_se = diff.mean(axis=0), diff.std(axis=0, ddof=1) / np.sqrt(n_runs)
    # ... far from what the one-baseline-per-episode form would follow, grad E[R] / E[T]
    d0 = lambda th: MDP.stationary_distribution(FULL.state_matrix(th))[0]  # noqa: E731
    williams = fd_grad(lambda th: exact.average_reward(MDP, FULL, th) / d0(th), THETA).ravel() * d0(THETA)
    assert np.max(np.abs(mean - williams) - 4 * se) > 0.2 * np.linalg.norm(grad)
    # the adaptive baseline's bias is small against that gap
    assert np.abs(bias).max() + 4 * bias_se.max() < np.abs(williams - grad).max()
    # and the baseline itself settles at the average reward
    r_bar = res.extra["r_bar"]
    assert abs(r_bar.mean() - eta) < 4 * r_bar.std(ddof=1) / np.sqrt(n_runs)


def test_reinforce_fixed_baseline_is_validated():
    with pytest.raises(ValueError, match="fixed_baseline"):
        reinforce(MDP, FULL, alpha=0.1, reset_state=0, n_steps=10, fixed_baseline=float("nan"))


def test_marbach_cycles_are_unbiased():
    d0 = MDP.stationary_distribution(FULL.state_matrix(THETA))[0]
    terms, _ = marbach_estimate(MDP, FULL, THETA, reset_state=0, n_steps=3000, n_runs=100, rng=4)
    ok, z = within_4se(terms.reshape(len(terms), -1), (exact.average_reward_gradient(MDP, FULL, THETA) / d0).ravel())
    assert ok, z


def test_marbach_derivative_terms_match_finite_differences():
    s, s_next = np.array([3, 1]), np.array([0, 2])
    theta = np.stack([THETA, THETA])
    g, dg = reward_gradient(MDP, FULL, theta, s)
    for r in range(2):
        num = fd_grad(lambda th: (FULL.state_matrix(th)[s[r]] * MDP.R[s[r]]).sum(), THETA)
        np.testing.assert_allclose(dg[r], num, atol=1e-8)
        p = lambda th: (FULL.state_matrix(th)[s[r]] * MDP.P[s[r], :, s_next[r]]).sum()  # noqa: E731
        np.testing.assert_allclose(transition_likelihood_ratio(MDP, FULL, theta, s, s_next)[r],
                                   fd_grad(p, THETA) / p(THETA), atol=1e-7)


LEARNERS = [
    (olpomdp, dict(alpha=0.02, beta=0.95)),
    (kimura, dict(alpha=1.0, gamma=0.95)),
    (reinforce, dict(alpha=0.2, reset_state=0)),
    (marbach, dict(alpha=0.2, reset_state=0)),
]


@pytest.mark.parametrize("learner, kw", LEARNERS, ids=lambda x: getattr(x, "__name__", ""))
def test_learners_improve_and_are_reproducible(learner, kw):
    res = learner(MDP, FULL, n_steps=4000, n_runs=8, n_evals=5, rng=7, **kw)
    assert res.eta.shape == (8, len(res.steps)) and res.theta.shape == (8, 4, 2)
    eta0 = exact.average_reward(MDP, FULL, FULL.zeros())
    np.testing.assert_allclose(res.eta[:, 0], eta0)
    gain = res.eta[:, -1] - res.eta[:, 0]
    assert gain.mean() > 4 * gain.std(ddof=1) / np.sqrt(gain.size)   # improves, beyond noise
    again = learner(MDP, FULL, n_steps=4000, n_runs=8, n_evals=5, rng=7, **kw)
    np.testing.assert_array_equal(res.theta, again.theta)


def test_model_free_learners_run_on_the_pomdp():
    for learner, kw in LEARNERS[:3]:
        res = learner(MDP, ALIASED, n_steps=500, n_runs=3, n_evals=2, rng=0, **kw)
        assert res.theta.shape == (3, 3, 2)


def test_non_finite_parameters_are_reported():
    # A non-finite start point is the caller's, not the step size's: theta0 is refused up front, naming it.
    theta0 = np.zeros((3, 4, 2))
    theta0[1, 2, 0] = np.inf
    for learner, kw in LEARNERS:
        with pytest.raises(ValueError, match="theta0 must be finite"):
            learner(MDP, FULL, n_steps=10, n_runs=3, theta0=theta0, rng=0, **kw)


def test_divergence_by_magnitude_is_reported():
    # The softmax saturates, so theta stays finite even with huge rewards; it grows past the divergence
    # limit instead, which the learners report (naming the step size) at the step it happens.
    big = FiniteMDP(MDP.P, MDP.R * 1e14, MDP.gamma)
    for learner, kw in LEARNERS:
        name = {"olpomdp": "OLPOMDP", "kimura": "Kimura", "reinforce": "REINFORCE", "marbach": "Marbach"}[learner.__name__]
        kw = {**kw, "alpha": 1.0} if "alpha" in kw else kw
        with pytest.raises(FloatingPointError, match=rf"{name} diverged at step \d+: .* exceed 1e\+12 .*alpha"):
            learner(big, FULL, n_steps=200, n_runs=3, rng=0, **kw)


@pytest.mark.parametrize("call, msg", [
    (lambda: olpomdp(MDP, FULL, alpha=0.0, beta=0.5, n_steps=10), r"alpha must satisfy 0.0 < alpha; got 0.0"),
    (lambda: olpomdp(MDP, FULL, alpha=0.1, beta=1.0, n_steps=10), r"beta must satisfy 0.0 <= beta < 1.0; got 1.0"),
    (lambda: olpomdp(MDP, FULL, alpha=np.nan, beta=0.5, n_steps=10), "alpha must be a finite real number"),
    (lambda: olpomdp(MDP, FULL, alpha=0.1, beta=0.5, n_steps=0), "n_steps must be an integer >= 1"),
    (lambda: olpomdp(MDP, FULL, alpha=0.1, beta=0.5, n_steps=5, n_runs=2, theta0=np.zeros(3)), "theta0 must have shape"),
    (lambda: kimura(MDP, FULL, alpha=0.1, gamma=-0.1, n_steps=10), r"gamma must satisfy 0.0 <= gamma < 1.0"),
    (lambda: kimura(MDP, FULL, alpha=0.1, gamma=0.5, baseline="mean", n_steps=10), "baseline must be a number or 'adaptive'"),
    (lambda: kimura(MDP, FULL, alpha=0.1, gamma=0.5, baseline_rate=1.0, n_steps=10), "baseline_rate must satisfy"),
    (lambda: reinforce(MDP, FULL, alpha=0.1, reset_state=4, n_steps=10), r"reset_state must be an integer index in \[0, 4\)"),
    (lambda: reinforce(MDP, FULL, alpha=-1, reset_state=0, n_steps=10), "alpha must satisfy"),
    (lambda: reinforce_estimate(MDP, FULL, THETA, reset_state=0, baseline=0.0, n_steps=10, form="episodic"),
     "form must be one of"),
    (lambda: marbach(MDP, FULL, alpha=0.5, reset_state=0, lambda_rate=3.0, n_steps=10), "lambda_rate \\* alpha must be <= 1"),
    (lambda: marbach(MDP, FULL, alpha=0.5, reset_state=-1, n_steps=10), "reset_state must be an integer index"),
    (lambda: gpomdp_estimate(MDP, FULL, np.zeros(3), beta=0.5, T=10), "theta must have shape"),
])
def test_bad_hyperparameters(call, msg):
    with pytest.raises(ValueError, match=msg):
        call()


def test_kimura_without_baseline_is_olpomdp_with_a_rescaled_step():
    a = olpomdp(MDP, FULL, alpha=0.01, beta=0.9, n_steps=500, n_runs=4, rng=1)
    k = kimura(MDP, FULL, alpha=0.01 / (1 - 0.9), gamma=0.9, baseline=0.0, n_steps=500, n_runs=4, rng=1)
    np.testing.assert_allclose(a.theta, k.theta, atol=1e-12)


def test_reinforce_baseline0_is_validated_and_used():
    with pytest.raises(ValueError, match="baseline0"):
        reinforce(MDP, FULL, alpha=0.1, reset_state=0, n_steps=10, baseline0=float("inf"))
    with pytest.raises(ValueError, match="baseline0"):
        reinforce(MDP, FULL, alpha=0.1, reset_state=0, n_steps=10, baseline0=0.3, fixed_baseline=0.2)
    # one step with kappa = 0.5: r_bar_1 = 0.5 r_1 + 0.5 baseline0, so baseline0 shifts it by half
    a = reinforce(MDP, FULL, alpha=0.1, reset_state=0, n_steps=1, n_runs=3, baseline_rate=0.5, n_evals=2, rng=2)
    b = reinforce(MDP, FULL, alpha=0.1, reset_state=0, n_steps=1, n_runs=3, baseline_rate=0.5, baseline0=0.4,
                  n_evals=2, rng=2)
    assert np.allclose(b.extra["r_bar"] - a.extra["r_bar"], 0.2, rtol=0, atol=1e-15)


def test_learners_refuse_a_bad_start_distribution():
    """Old: the learners' simulator accepted mu0 with negative entries, the wrong length or a sum of 2."""
    for mu0 in (np.array([1.5, -0.5, 0, 0]), np.ones(3) / 3, np.full(4, 0.5)):
        with pytest.raises(ValueError, match="mu0"):
            olpomdp(MDP, FULL, alpha=0.1, beta=0.5, n_steps=5, mu0=mu0)
        with pytest.raises(ValueError, match="mu0"):
            gpomdp_estimate(MDP, FULL, THETA, beta=0.5, T=5, mu0=mu0)


def test_baselines_beyond_the_divergence_limit_are_named():
    with pytest.raises(ValueError, match="baseline0 must satisfy"):
        reinforce(MDP, FULL, alpha=0.1, reset_state=0, n_steps=5, baseline0=1e300)
    with pytest.raises(ValueError, match="baseline must satisfy"):
        kimura(MDP, FULL, alpha=0.1, gamma=0.9, n_steps=5, baseline=-1e300)
    with pytest.raises(ValueError, match="baseline must satisfy"):
        exact.gpomdp_variance(MDP, FULL, FULL.zeros(), beta=0.9, T=5, baseline=1e300)


def test_recorder_names_a_bad_theta():
    from course_lib.pg.results import Recorder
    rec = Recorder(MDP, FULL, 10, 2, "test")
    with pytest.raises(ValueError, match=r"theta must have shape \(any, 4, 2\)"):
        rec.record(0, np.zeros((4, 2)))
    with pytest.raises(TypeError, match="theta must be a real array"):
        rec.check(0, np.full((1, 4, 2), "a"))
    with pytest.raises(ValueError, match="theta must be finite"):
        rec.result(np.full((1, 4, 2), np.nan))
