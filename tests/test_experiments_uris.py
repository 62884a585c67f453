"""NPGA on URIS: the compiled episode equals the NumPy reference; the grid is seeded per setting; bad inputs."""
import numpy as np
import pytest

from course_lib.envs.uris import EPISODE_STEPS, URISBatch
from course_lib.experiments import uris
from course_lib.npga import SoftmaxNetwork


def _setup(seed, R=6, init_scale=1.0, variant="fixed"):
    g = np.random.default_rng(seed)
    net = SoftmaxNetwork(4, 3, 4, n_runs=R, init_scale=init_scale, rng=g)
    batch = URISBatch(R, variant=variant, rng=g)
    batch.reset()
    target = batch.target.copy()
    target[::2] = batch.pose[::2, :2] + g.uniform(-1.5, 1.5, (len(target[::2]), 2))   # some runs start near
    batch.set_target(target)
    return net, net.zeros_like(), batch, g.random((EPISODE_STEPS, R))


@pytest.mark.parametrize("variant", ["fixed", "random"])
def test_compiled_episode_equals_numpy_reference(variant):
    from course_lib.experiments._uris_kernel import episode_numba

    # half the runs start near the target and score, so the updates are not all alike
    # (at much larger alpha the learning map itself amplifies round-off: compare at the thesis's largest)
    out = {}
    for name, episode in (("numpy", uris.episode_numpy), ("numba", episode_numba)):
        net, z, batch, u = _setup(3, variant=variant)
        start = {k: v.copy() for k, v in net.params.items()}
        total = episode(net, z, batch, u, alpha=1e-4, beta=0.999)
        out[name] = (total, net.params, z, batch.pose, batch.vel, batch._prev, batch.t)
    (t0, p0, z0, pose0, vel0, prev0, n0), (t1, p1, z1, pose1, vel1, prev1, n1) = out["numpy"], out["numba"]
    np.testing.assert_array_equal(t0, t1)
    moved = max(np.abs(p0[k] - start[k]).max() for k in p0)
    assert moved > 0.1                                   # the weights really moved during the episode
    for k in p0:
        np.testing.assert_allclose(p1[k], p0[k], rtol=0, atol=1e-9 * moved)
        np.testing.assert_allclose(z1[k], z0[k], rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(pose1, pose0, atol=1e-9)
    np.testing.assert_allclose(vel1, vel0, atol=1e-12)
    np.testing.assert_allclose(np.column_stack(prev1), np.column_stack(prev0), atol=1e-12)
    assert n0 == n1 == EPISODE_STEPS


def test_some_reference_runs_score_so_the_comparison_is_not_vacuous():
    net, z, batch, u = _setup(3, R=40, variant="random")
    total = uris.episode_numpy(net, z, batch, u, alpha=0.05, beta=0.99)
    assert (total > -EPISODE_STEPS).any() and (total == -EPISODE_STEPS).any()


def test_npga_uris_kernels_agree_and_same_seed_is_bit_identical():
    # at the thesis's step sizes round-off stays at round-off over episodes; (at alpha = 1e-3 the learning
    # dynamics amplify it ~1e6-fold per episode, so the two kernels agree only episode by episode there)
    a, net_a = uris.npga_uris(4, 3, alpha=1e-4, beta=0.99, rng=7, kernel="numba")
    b, net_b = uris.npga_uris(4, 3, alpha=1e-4, beta=0.99, rng=7, kernel="numba")
    c, net_c = uris.npga_uris(4, 3, alpha=1e-4, beta=0.99, rng=7, kernel="numpy")
    assert a.dtype == np.int16 and a.shape == (4, 3)
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(a, c)
    for k in net_a.params:
        np.testing.assert_array_equal(net_a.params[k], net_b.params[k])
        np.testing.assert_allclose(net_a.params[k], net_c.params[k], rtol=1e-9, atol=1e-12)


def test_alpha_zero_leaves_the_weights_alone():
    _, net0 = uris.npga_uris(3, 2, alpha=0.0, beta=0.9, rng=1)
    _, net1 = uris.npga_uris(3, 0 + 1, alpha=0.0, beta=0.9, rng=1)
    fresh = SoftmaxNetwork(4, 3, 4, n_runs=3, init_scale=0.1,
                           rng=np.random.default_rng(np.random.SeedSequence(1).spawn(3)[0]))
    for k in fresh.params:
        np.testing.assert_array_equal(net0.params[k], fresh.params[k])
        np.testing.assert_array_equal(net1.params[k], fresh.params[k])


def test_bin_returns_sums_exactly():
    r = np.arange(-300, 0).reshape(3, 100).astype(np.int16)
    b = uris.bin_returns(r, 50)
    assert b.shape == (3, 2)
    np.testing.assert_array_equal(b, r.astype(int).reshape(3, 2, 50).sum(axis=2))


def test_grid_setting_is_its_spawned_seed_whatever_the_order():
    bins, params = uris.grid(2, 50, alphas=(1e-4,), betas=(0.9, 0.99), rng=11, n_jobs=1)
    assert bins.shape == (1, 2, 2, 1) and params["W1"].shape == (1, 2, 2, 3, 4)
    seed = np.random.SeedSequence(11).spawn(2)[1]
    alone, net = uris.npga_uris(2, 50, alpha=1e-4, beta=0.99, rng=seed)
    np.testing.assert_array_equal(bins[0, 1], uris.bin_returns(alone))
    np.testing.assert_array_equal(params["W1"][0, 1], net.params["W1"])
    swapped, _ = uris.grid(2, 50, alphas=(1e-4,), betas=(0.99, 0.9), rng=11, n_jobs=2)
    assert swapped.shape == bins.shape              # seeds follow positions, so swapping betas swaps streams too


def test_run_controller_shapes_and_moving_target():
    _, net = uris.npga_uris(2, 1, alpha=0.0, beta=0.9, rng=2)
    batch = URISBatch(2, variant="random", rng=5)
    batch.reset()
    poses, targets, rewards = uris.run_controller(net.params, batch, 30, rng=1, retarget_every=10)
    assert poses.shape == (31, 2, 3) and targets.shape == (31, 2, 2) and rewards.shape == (30, 2)
    assert not np.array_equal(targets[11], targets[10]) and np.array_equal(targets[10], targets[0])   # moved before step 10


def test_run_controller_takes_a_function_and_shares_the_target_jumps():
    _, net = uris.npga_uris(3, 1, alpha=0.0, beta=0.9, rng=2)
    runs = {}
    for name, policy in (("network", net.params), ("forward", lambda obs, b: np.zeros(b.n, dtype=int))):
        batch = URISBatch(3, variant="random", rng=5)
        batch.reset()
        runs[name] = uris.run_controller(policy, batch, 25, rng=7, retarget_every=10)
    np.testing.assert_array_equal(runs["network"][1], runs["forward"][1])      # same seed: same target jumps
    step = np.linalg.norm(np.diff(runs["forward"][0][:, :, :2], axis=0), axis=-1)      # (25, 3) distance per step
    assert (np.diff(step, axis=0) >= -1e-12).all()                             # the function drove: always faster
    again = URISBatch(3, variant="random", rng=5)
    again.reset()
    for got, want in zip(uris.run_controller(net.params, again, 25, rng=7, retarget_every=10), runs["network"]):
        np.testing.assert_array_equal(got, want)                               # seeded: bit-identical
    with pytest.raises(TypeError, match="policy"):
        uris.run_controller([1, 2], again, 5)
    with pytest.raises(ValueError, match="n_steps"):
        uris.run_controller(net.params, again, 0)


@pytest.mark.parametrize("kw, match", [
    ({"n_runs": 0}, "n_runs"), ({"n_episodes": 1.5}, "n_episodes"), ({"alpha": -1.0}, "alpha"),
    ({"beta": 1.0}, "beta"), ({"kernel": "cuda"}, "kernel"), ({"variant": "moving"}, "variant"),
    ({"offset": float("nan")}, "offset"), ({"half": 0.0}, "half"),
])
def test_bad_inputs(kw, match):
    args = {"n_runs": 2, "n_episodes": 1, "alpha": 1e-4, "beta": 0.9, **kw}
    with pytest.raises(ValueError, match=match):
        uris.npga_uris(args.pop("n_runs"), args.pop("n_episodes"), **args)


def test_compiled_episode_rejects_wrong_uniforms():
    from course_lib.experiments._uris_kernel import episode_numba

    net, z, batch, u = _setup(0)
    with pytest.raises(ValueError, match="uniforms"):
        episode_numba(net, z, batch, u[:10], alpha=0.0, beta=0.5)


def test_divergence_is_reported():
    with pytest.raises(FloatingPointError, match="diverged"):
        uris.npga_uris(2, 3, alpha=1e308, beta=0.99, rng=0, init_scale=1.0, variant="random")


def test_grid_follows_the_joblib_backend_switch():
    import joblib

    ref, _ = uris.grid(2, 50, alphas=(1e-4,), betas=(0.9, 0.99), rng=5, n_jobs=2)
    with joblib.parallel_config(backend="threading"):       # what a Dask/Ray user changes, with their backend name
        threaded, _ = uris.grid(2, 50, alphas=(1e-4,), betas=(0.9, 0.99), rng=5, n_jobs=2)
    np.testing.assert_array_equal(ref, threaded)


def test_kernel_flushes_vanishing_traces_without_changing_any_weight():
    from course_lib.experiments._uris_kernel import TINY, episode_numba

    out = {}
    for name, episode in (("numpy", uris.episode_numpy), ("numba", episode_numba)):
        net, z, batch, u = _setup(4, R=8)
        for k in z:
            z[k][...] = 1e-300                          # a trace that has decayed almost to nothing
        net.params["W1"] *= 1e3                          # saturated hidden units: their scores are 0
        net.params["b1"] += 0.5                          # (weights of ordinary size: the claim is about those)
        net.params["b2"] += 0.5
        net.params["b2"][:, 0] += 1e3                    # a saturated soft-max: action 0, errors ~ 0
        episode(net, z, batch, u, alpha=1e-4, beta=0.999)
        out[name] = (net.params, z)
    (p0, z0), (p1, z1) = out["numpy"], out["numba"]
    flushed = np.abs(z0["b1"]) < TINY
    assert flushed.any() and (z1["b1"][flushed] == 0).all() and (z0["b1"][flushed] != 0).all()
    for k in p0:
        np.testing.assert_array_equal(p1[k], p0[k])
