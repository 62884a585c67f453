import numpy as np
import pytest

from course_lib.gradcheck import numerical_gradient
from course_lib.nn import MLP
from course_lib.npga import NAMES, SoftmaxNetwork


def test_backprop_of_the_softmax_error_is_the_score():
    rng = np.random.default_rng(0)
    net = SoftmaxNetwork(4, 3, 4, n_runs=5, init_scale=1.0, rng=rng)
    y, u = rng.normal(size=(5, 4)), rng.integers(4, size=5)
    h, _, p = net.forward(y)
    g = net.grad_log_prob(y, h, p, u)
    for k in NAMES:
        def f(v, k=k):
            old = net.params[k]
            net.params[k] = v
            out = net.log_prob(y, u).sum()                   # runs are independent: the sum separates them
            net.params[k] = old
            return out
        np.testing.assert_allclose(g[k], numerical_gradient(f, net.params[k].copy()), rtol=1e-6, atol=1e-9)


def test_one_run_matches_the_course_mlp():
    rng = np.random.default_rng(1)
    net = SoftmaxNetwork(2, 10, 2, n_runs=1, rng=rng)
    mlp = MLP(2, 10, 2)
    mlp.params = {k: v[0].copy() for k, v in net.params.items()}
    y = rng.normal(size=(1, 2))
    h, o, _ = net.forward(y)
    np.testing.assert_allclose(o, mlp(y))
    g = net.grad_log_prob(y, h, net.forward(y)[2], np.array([1]))
    _, hm = mlp.forward(y)
    gm = mlp.backward(y, hm, np.eye(2)[[1]] - net.forward(y)[2])          # dL/do = e of (5.4)
    for k in NAMES:
        np.testing.assert_allclose(g[k][0], gm[k])


def test_olpomdp_step_is_trace_then_update():
    rng = np.random.default_rng(2)
    net = SoftmaxNetwork(3, 2, 2, n_runs=3, rng=rng)
    before = {k: v.copy() for k, v in net.params.items()}
    z = {k: rng.normal(size=v.shape) for k, v in net.params.items()}
    grad = {k: rng.normal(size=v.shape) for k, v in net.params.items()}
    r = np.array([1.0, -1.0, 0.0])
    new_z = net.olpomdp_step(z, grad, r, alpha=0.1, beta=0.9)
    for k in NAMES:
        np.testing.assert_allclose(new_z[k], 0.9 * z[k] + grad[k])                           # (5.2)
        shape = (-1,) + (1,) * (z[k].ndim - 1)
        np.testing.assert_allclose(net.params[k], before[k] + 0.1 * r.reshape(shape) * new_z[k])  # (5.7)
    np.testing.assert_array_equal(net.params["W1"][2], before["W1"][2])                     # zero reward, no step


def test_sampling_frequencies_and_bad_inputs():
    net = SoftmaxNetwork(1, 2, 3, n_runs=20000, rng=0)
    net.params["b2"][:] = np.log([0.2, 0.3, 0.5])
    _, _, p = net.forward(np.zeros((20000, 1)))
    u = net.sample(p, np.random.default_rng(1))
    freq = np.bincount(u, minlength=3) / len(u)
    assert np.all(np.abs(freq - [0.2, 0.3, 0.5]) < 4 * np.sqrt(0.25 / len(u)))
    with pytest.raises(ValueError, match="n_out >= 2"):
        SoftmaxNetwork(2, 3, 1)
    with pytest.raises(ValueError, match="shape"):
        net.forward(np.zeros((3, 1)))
    net.params["W2"][0, 0, 0] = np.nan
    with pytest.raises(FloatingPointError, match="runs \\[0\\]"):
        net.check_finite(7)


def test_offset_one_makes_no_update_outside_the_target():
    """With rewards -1 outside the target and offset c = 1, the step alpha (r + c) z is exactly zero:
    a run that never enters the target keeps its initial weights bit for bit (chapter 8, ch08-ex-offset)."""
    from course_lib.experiments import uris
    from course_lib.rng import spawn_seeds
    seed, R = 123, 6
    returns, net = uris.npga_uris(R, 3, alpha=1e-3, beta=0.999, offset=1.0, rng=seed)
    init = SoftmaxNetwork(4, 3, 4, n_runs=R, init_scale=0.1, rng=np.random.default_rng(spawn_seeds(seed, 3)[0])).params
    never = (returns == -500).all(1)
    assert never.any()
    for k in NAMES:
        assert np.array_equal(net.params[k][never], init[k][never])
    # without the offset the same runs do move: the identity above is the offset's doing
    _, net0 = uris.npga_uris(R, 3, alpha=1e-3, beta=0.999, offset=0.0, rng=seed)
    assert any(not np.array_equal(net0.params[k][never], init[k][never]) for k in NAMES)


def test_backprop_score_against_complex_step():
    """The lemma of chapter 8 (ch08-lem-score): back-propagation equals the complex-step derivative of
    ln Pr_u to round-off, for every weight of every run (the forward pass accepts complex weights)."""
    rng = np.random.default_rng(3)
    net = SoftmaxNetwork(4, 3, 4, n_runs=3, init_scale=1.0, rng=rng)
    y, u = rng.normal(size=(3, 4)), rng.integers(4, size=3)
    h, _, p = net.forward(y)
    g = net.grad_log_prob(y, h, p, u)
    real = {k: v.copy() for k, v in net.params.items()}
    for k in NAMES:
        for idx in np.ndindex(real[k].shape[1:]):
            net.params = {n: v.astype(complex) for n, v in real.items()}
            net.params[k][(slice(None),) + idx] += 1e-20j                  # the same weight of every run
            d = net.log_prob(y, u).imag / 1e-20
            np.testing.assert_allclose(d, g[k][(slice(None),) + idx], rtol=0, atol=1e-10)
    net.params = real


def test_log_prob_refuses_minus_one_and_bad_shapes():
    net = SoftmaxNetwork(2, 3, 2, n_runs=2, rng=0)
    y = np.zeros((2, 2))
    with pytest.raises(ValueError, match=r"u must be integer index\(es\) in \[0, 2\)"):
        net.log_prob(y, np.array([-1, 0]))                      # used to mean "the last action"
    with pytest.raises(ValueError, match=r"u must have shape \(2,\)"):
        net.log_prob(y, np.array([0, 1, 0]))
    with pytest.raises(TypeError, match="u must be integer"):
        net.log_prob(y, np.array([0.5, 1.0]))
    with pytest.raises(ValueError, match="y must be finite"):
        net.forward(np.array([[np.nan, 0.0], [0.0, 0.0]]))
    h, _, p = net.forward(y)
    with pytest.raises(ValueError, match=r"u must be integer index\(es\) in \[0, 2\)"):
        net.grad_log_prob(y, h, p, np.array([0, 2]))
    with pytest.raises(ValueError, match=r"probs must have shape \(2, 2\)"):
        net.sample(np.full((3, 2), 0.5), 0)
    assert net.sample(p, 0).shape == (2,)                       # rng may be an int, as everywhere


@pytest.mark.parametrize("kw, exc, msg", [
    ({"n_in": 2.5}, TypeError, "n_in must be an integer >= 1; got 2.5"),
    ({"n_hidden": 0}, ValueError, "n_hidden must be an integer >= 1; got 0"),
    ({"n_runs": True}, TypeError, "n_runs must be an integer"),
    ({"init_scale": -1.0}, ValueError, "init_scale must satisfy 0 <= init_scale"),
    ({"rng": 1.5}, TypeError, "rng must be None"),
])
def test_bad_construction(kw, exc, msg):
    args = {"n_in": 2, "n_hidden": 3, "n_out": 2, **kw}
    with pytest.raises(exc, match=msg):
        SoftmaxNetwork(args.pop("n_in"), args.pop("n_hidden"), args.pop("n_out"), **args)


def test_olpomdp_step_bad_input():
    net = SoftmaxNetwork(2, 3, 2, n_runs=2, rng=0)
    z = net.zeros_like()
    with pytest.raises(ValueError, match="alpha must satisfy 0 <= alpha"):
        net.olpomdp_step(z, z, np.ones(2), alpha=-1.0, beta=0.9)
    with pytest.raises(ValueError, match="beta must satisfy 0 <= beta < 1"):
        net.olpomdp_step(z, z, np.ones(2), alpha=0.1, beta=1.5)
    with pytest.raises(ValueError, match=r"reward must have shape \(2,\)"):
        net.olpomdp_step(z, z, np.ones(3), alpha=0.1, beta=0.9)
    with pytest.raises(ValueError, match="reward must be finite"):
        net.olpomdp_step(z, z, np.array([1.0, np.nan]), alpha=0.1, beta=0.9)
    with pytest.raises(ValueError, match=r"grad\['W1'\] must be an array of shape"):
        net.olpomdp_step(z, {**z, "W1": np.zeros(3)}, 1.0, alpha=0.1, beta=0.9)
    with pytest.raises(ValueError, match="z must be a dict with keys"):
        net.olpomdp_step([1], z, 1.0, alpha=0.1, beta=0.9)
    net.olpomdp_step(z, z, 1.0, alpha=0.0, beta=0.0)            # a scalar reward, a frozen step: fine


def test_check_finite_catches_magnitude():
    net = SoftmaxNetwork(2, 3, 2, n_runs=3, rng=0)
    net.check_finite(0)
    net.params["b1"][1, 0] = 1e299                                # finite, but a blown-up run
    with pytest.raises(FloatingPointError, match=r"NPGA diverged at step 5: parameters of runs \[1\]"):
        net.check_finite(5)


def test_the_old_draw_alias_is_gone_and_act_is_forward_sample_score():
    from course_lib import npga
    from course_lib.sampling import categorical_from_uniforms
    assert not hasattr(npga, "sample_from_uniforms")              # one draw: sampling.categorical_from_uniforms
    net = SoftmaxNetwork(3, 4, 3, n_runs=5, rng=2)
    y = np.random.default_rng(3).standard_normal((5, 3))
    h, _, p = net.forward(y)
    u0 = net.sample(p, np.random.default_rng(7))
    g0 = net.grad_log_prob(y, h, p, u0)
    u1, g1 = net.act(y, np.random.default_rng(7))
    np.testing.assert_array_equal(u0, u1)
    for k in g0:
        np.testing.assert_array_equal(g0[k], g1[k])
    w = np.random.default_rng(8).random(5)
    np.testing.assert_array_equal(net.act(y, uniforms=w, score=False)[0], categorical_from_uniforms(p, w))
    with pytest.raises(ValueError, match="uniforms"):
        net.act(y, uniforms=np.full(5, 1.0))


def test_probabilities_must_be_distributions():
    net = SoftmaxNetwork(2, 3, 3, n_runs=2, rng=0)
    y = np.array([[0.1, 0.2], [0.3, -0.1]])
    h, _, p = net.forward(y)
    for bad in (2 * p, p - np.array([1.0, 0.0, -1.0]), np.where(p > 0, np.nan, p)):
        with pytest.raises(ValueError, match="probs"):
            net.sample(bad, 0)                                    # was: a draw from garbage
        with pytest.raises(ValueError, match="probs"):
            net.grad_log_prob(y, h, bad, np.array([0, 1]))       # was: a garbage score
    with pytest.raises(ValueError, match="h"):
        net.grad_log_prob(y, np.full_like(h, np.inf), p, np.array([0, 1]))
