import numpy as np
import pytest

from course_lib import ppo
from course_lib.envs import GymVectorBatch, PointRoutesBatch
from course_lib.gradcheck import numerical_gradient as numerical_grad
from course_lib.nn import MLP, Adam



def test_mlp_backward_matches_finite_differences():
    rng = np.random.default_rng(0)
    net = MLP(3, 5, 2, rng=rng)
    x, target = rng.standard_normal((7, 3)), rng.standard_normal((7, 2))

    def loss(vector):
        net.set_flat(vector)
        return 0.5 * ((net(x) - target) ** 2).sum()

    theta = net.flat()
    fd = numerical_grad(loss, theta)
    net.set_flat(theta)
    y, h = net.forward(x)
    g = net.backward(x, h, y - target)
    np.testing.assert_allclose(np.concatenate([g[k].ravel() for k in MLP.names]), fd, rtol=1e-6, atol=1e-8)


def test_surrogate_gradient_matches_finite_differences_clipped_and_not():
    rng = np.random.default_rng(1)
    pol = ppo.GaussianPolicy(2, 2, 6, rng=rng)
    pol.net.params["W2"] = rng.standard_normal(pol.net.params["W2"].shape)     # make the outputs non-trivial
    obs, act, adv = rng.standard_normal((50, 2)), rng.standard_normal((50, 2)), rng.standard_normal(50)
    logp_old = pol.log_prob(obs, act) + rng.normal(0, 0.3, 50)                 # ratios on both sides of the clip
    ratio = np.exp(pol.log_prob(obs, act) - logp_old)
    assert np.any(ratio > 1.2) and np.any(ratio < 0.8) and np.any(np.abs(ratio - 1) < 0.2)
    names = MLP.names + ("log_std",)

    def value(vector):
        pol.net.set_flat(vector[:-2])
        pol.log_std = vector[-2:]
        return ppo.surrogate_grads(pol, obs, act, logp_old, adv, 0.2)[0]

    theta = np.concatenate([pol.net.flat(), pol.log_std])
    fd = numerical_grad(value, theta)
    value(theta)
    _, g = ppo.surrogate_grads(pol, obs, act, logp_old, adv, 0.2)
    np.testing.assert_allclose(np.concatenate([g[k].ravel() for k in names]), fd, rtol=1e-5, atol=1e-8)


def test_value_gradient_matches_finite_differences():
    rng = np.random.default_rng(2)
    critic = MLP(2, 4, 1, rng=rng)
    obs, ret = rng.standard_normal((20, 2)), rng.standard_normal(20)

    def loss(vector):
        critic.set_flat(vector)
        return ppo.value_grads(critic, obs, ret)[0]

    theta = critic.flat()
    fd = numerical_grad(loss, theta)
    critic.set_flat(theta)
    g = ppo.value_grads(critic, obs, ret)[1]
    np.testing.assert_allclose(np.concatenate([g[k].ravel() for k in MLP.names]), fd, rtol=1e-6, atol=1e-9)


def test_gae_with_lambda_one_is_the_discounted_return_minus_value():
    rng = np.random.default_rng(3)
    T, N, gamma = 6, 3, 0.9
    r, v = rng.standard_normal((T, N)), rng.standard_normal((T, N))
    ended = np.zeros((T, N), dtype=bool)
    ended[3, 1] = True                                     # run 1 ends at step 3
    alive = np.ones((T, N), dtype=bool)
    alive[4:, 1] = False
    last = rng.standard_normal(N)
    adv, ret = ppo.gae(r, v, last, alive, ended, gamma, 1.0)
    g0 = sum(gamma ** t * r[t, 0] for t in range(T)) + gamma ** T * last[0]
    assert adv[0, 0] == pytest.approx(g0 - v[0, 0])
    g1 = sum(gamma ** t * r[t, 1] for t in range(4))
    assert adv[0, 1] == pytest.approx(g1 - v[0, 1])
    assert np.all(adv[4:, 1] == 0)
    adv0, _ = ppo.gae(r, v, last, alive, ended, gamma, 0.0)     # lambda = 0: the one-step TD error
    assert adv0[2, 2] == pytest.approx(r[2, 2] + gamma * v[3, 2] - v[2, 2])


def test_adam_minimises_a_quadratic():
    p = {"x": np.array([3.0, -2.0])}
    opt = Adam(lr=0.1)
    for _ in range(500):
        opt.step(p, {"x": 2 * p["x"]})
    assert np.abs(p["x"]).max() < 1e-2


def test_ppo_learns_point_routes_and_is_reproducible():
    a = ppo.train_ppo(40, rng=5)
    b = ppo.train_ppo(40, rng=5)
    np.testing.assert_array_equal(a.returns, b.returns)
    assert a.returns[-5:].mean() > 2.9 and a.returns[0] < 1.0        # the maximum is about 3.1 (2.06 progress + 1)


def test_ipd_episodes_end_where_the_constraint_fails():
    ref = ppo.train_ppo(30, rng=6).policy
    ro = ppo.collect(ref, PointRoutesBatch(8), 30, np.random.default_rng(0), references=[ref], r0=0.5)
    assert np.all(ro.ended[0]) and not ro.alive[1:].any()             # the reference itself is never unique


def test_bad_inputs():
    with pytest.raises(ValueError, match="method"):
        ppo.train_ppo(1, method="trpo")
    with pytest.raises(ValueError, match="reference"):
        ppo.train_ppo(1, method="ipd")
    with pytest.raises(ValueError, match="n_iters"):
        ppo.train_ppo(0)
    with pytest.raises(ValueError, match=r"shape \(N, 3\)"):
        MLP(3, 4, 1)(np.zeros((2, 2)))
    with pytest.raises(ValueError, match="n_in must be an integer >= 1"):
        MLP(0, 4, 1)
    with pytest.raises(ValueError, match="lr"):
        Adam(lr=0.0)


class NaNRewards(PointRoutesBatch):
    def step(self, a):
        x, r, terminated, truncated, info = super().step(a)
        return x, r * np.nan, terminated, truncated, info


def test_divergence_is_reported():
    with pytest.raises(FloatingPointError, match="diverged at iteration 0"):
        ppo.train_ppo(3, batch_env=NaNRewards(8), rng=0)


def test_gym_vector_batch_runs_the_same_ppo():
    # the full-scale path (MuJoCo) goes through GymVectorBatch; Pendulum-v1 needs no extra package
    env = GymVectorBatch("Pendulum-v1", 2)
    res = ppo.train_ppo(2, batch_env=env, max_steps=20, minibatch=20, epochs=1, rng=0)
    assert res.policy.net.n_in == 3 and res.returns.shape == (2,)
    ro = ppo.collect(res.policy, env, 5, np.random.default_rng(0))
    assert ro.obs.shape == (5, 2, 3) and ro.act.shape == (5, 2, 1)


def test_config_builds_and_validates_the_settings():
    a = ppo.train_ppo(2, rng=3, n_envs=8, epochs=2)
    b = ppo.train_ppo(ppo.PPOConfig(n_iters=2, n_envs=8, epochs=2), rng=3)
    np.testing.assert_array_equal(a.returns, b.returns)
    assert a.config == b.config and a.config.n_envs == 8
    with pytest.raises(ValueError, match="gamma must satisfy 0 <= gamma <= 1"):
        ppo.PPOConfig(gamma=1.5)
    with pytest.raises(ValueError, match="clip"):
        ppo.PPOConfig(clip=1.0)
    with pytest.raises(TypeError, match="learning_rate"):
        ppo.train_ppo(2, learning_rate=1e-3)
    with pytest.raises(TypeError, match="batch_env"):
        ppo.train_ppo(2, batch_env=object())


def test_adam_refuses_beta_of_one_and_bad_gradients():
    with pytest.raises(ValueError, match="beta2"):
        Adam(beta2=1.0)                                   # the bias correction 1 - beta2^t would be 0: NaN
    with pytest.raises(ValueError, match="beta1"):
        Adam(beta1=-0.1)
    opt = Adam(0.1)
    with pytest.raises(ValueError, match=r"grads\['x'\] must have shape"):
        opt.step({"x": np.zeros(2)}, {"x": np.zeros(3)})
    with pytest.raises(ValueError, match="keys"):
        opt.step({"x": np.zeros(2)}, {"y": np.zeros(2)})


def test_divergence_by_magnitude_names_the_step_size():
    with pytest.raises(FloatingPointError, match="reduce lr"):
        ppo.train_ppo(2, lr=1e13, n_envs=8, rng=0)


def test_policy_rollout_and_gae_bad_inputs():
    pol = ppo.GaussianPolicy(2, 2, 4, rng=0)
    with pytest.raises(ValueError, match=r"act must have shape \(3, 2\)"):
        pol.log_prob(np.zeros((3, 2)), np.zeros((3, 1)))
    with pytest.raises(ValueError, match="obs must be finite"):
        pol.mean(np.array([[np.nan, 0.0]]))
    with pytest.raises(TypeError, match="batch_env"):
        ppo.collect(pol, "PointRoutes", 5)
    with pytest.raises(ValueError, match="r0"):
        ppo.collect(pol, PointRoutesBatch(2), 5, 0, r0=0.5)          # IPD without references
    with pytest.raises(ValueError, match="observations"):
        ppo.collect(ppo.GaussianPolicy(3, 2, 4), PointRoutesBatch(2), 5, 0)
    with pytest.raises(ValueError, match="references must hold at least one"):
        ppo.intrinsic_reward(pol, [], np.zeros((2, 2)))
    with pytest.raises(ValueError, match=r"reward and values must have the same shape"):
        ppo.gae(np.zeros((2, 3)), np.zeros((3, 2)), np.zeros(3), np.ones((2, 3), bool), np.zeros((2, 3), bool))
    with pytest.raises(TypeError, match="alive must be a boolean array"):
        ppo.gae(np.zeros((2, 3)), np.zeros((2, 3)), np.zeros(3), np.ones((2, 3)), np.zeros((2, 3), bool))
    with pytest.raises(ValueError, match="vector must have shape"):
        pol.net.set_flat(np.zeros(3))



def test_arguments_are_named_and_log_std_is_bounded():
    with pytest.raises(ValueError, match="n_obs"):
        ppo.GaussianPolicy(0, 2, 4)
    with pytest.raises(ValueError, match="out_scale"):
        MLP(2, 3, 1, out_scale=0.0)                              # was accepted: an all-zero output layer
    with pytest.raises(ValueError, match="log_std"):
        ppo.PPOConfig(log_std=1e300)                             # was: "act must be finite" inside collect
    with pytest.raises(ValueError, match="min_log_std"):
        ppo.PPOConfig(min_log_std=1e300)                         # was: "diverged ...; reduce lr"
    pol = ppo.GaussianPolicy(2, 2, 4, rng=0)
    with pytest.raises(ValueError, match="mu must have shape"):
        ppo.intrinsic_reward_of_means(np.zeros((2, 1)), [pol], np.zeros((2, 2)))
    with pytest.raises(ValueError, match="n_act"):
        ppo.policy.check_references([pol], 2, 0)


def test_check_false_gives_the_same_floats():
    net = MLP(2, 5, 3, rng=0)
    x = np.random.default_rng(1).standard_normal((4, 2))
    y, h = net.forward(x)
    y2, h2 = net.forward(x, check=False)
    np.testing.assert_array_equal(y, y2)
    dy = np.ones((4, 3))
    g1, g2 = net.backward(x, h, dy), net.backward(x, h, dy, check=False)
    assert all(np.array_equal(g1[k], g2[k]) for k in g1)
