"""NPGA on URIS: the compiled episode equals the NumPy reference; the grid is seeded per setting; bad inputs."""
import numpy as np
import pytest

from course_lib.envs.uris import EPISODE_STEPS, URISBatch
from course_lib.experiments import uris
from course_lib.npga import SoftmaxNetwork


def _setup(seed, R=6, variant="fixed"):
    return uris.near_target_setup(seed, R, variant=variant)          # some runs start near their target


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
        out[name] = (total, net.params, z, batch.pose, batch.vel, batch.previous, batch.t)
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
    for name, policy in (("network", net.params), ("forward", lambda obs, b: np.zeros(b.num_envs, dtype=int))):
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


def test_setting_seed_is_the_grid_s_seed_and_initial_network_its_start():
    s = uris.setting_seed(11, 1e-4, 0.99, alphas=(1e-4,), betas=(0.9, 0.99))
    assert s.spawn_key == np.random.SeedSequence(11).spawn(2)[1].spawn_key
    paper = uris.setting_seed(20261208, 1e-4, 0.999)
    assert paper.spawn_key == np.random.SeedSequence(20261208).spawn(9)[2 * 3 + 2].spawn_key
    _, net = uris.npga_uris(3, 1, alpha=0.0, beta=0.9, rng=uris.setting_seed(3, 1e-6, 0.97))
    start = uris.initial_network(3, uris.setting_seed(3, 1e-6, 0.97))
    for k in net.params:
        np.testing.assert_array_equal(net.params[k], start.params[k])
    for kw, match in (({"alpha": 2e-4}, "alpha"), ({"beta": 0.5}, "beta"), ({"seed": -1}, "seed"),
                      ({"seed": 1.5}, "seed"), ({"alphas": ()}, "alphas"), ({"betas": (0.9, 0.9)}, "betas")):
        args = {"seed": 0, "alpha": 1e-4, "beta": 0.99, **kw}
        with pytest.raises(ValueError, match=match):
            uris.setting_seed(args.pop("seed"), args.pop("alpha"), args.pop("beta"), **args)
    # a Generator is accepted (the rng rule): the start of npga_uris given a Generator in the same state
    _, net = uris.npga_uris(2, 1, alpha=0.0, beta=0.9, rng=np.random.default_rng(4))
    start = uris.initial_network(2, np.random.default_rng(4))
    for k in net.params:
        np.testing.assert_array_equal(net.params[k], start.params[k])
    with pytest.raises(TypeError, match="rng"):
        uris.initial_network(2, 1.5)


@pytest.mark.parametrize("kw, match", [
    ({"n_episodes": 10}, "n_episodes"), ({"alphas": (1e-4, -1.0)}, "alphas"), ({"betas": (1.0,)}, "betas"),
    ({"betas": "0.9"}, "betas"), ({"kernel": "gpu"}, "kernel"), ({"n_jobs": 0}, "n_jobs"),
    ({"n_jobs": 1.5}, "n_jobs"), ({"progress": 3}, "progress"),
])
def test_grid_validates(kw, match):
    args = {"n_runs": 1, "n_episodes": 50, "n_jobs": 1, **kw}
    with pytest.raises((ValueError, TypeError), match=match):
        uris.grid(args.pop("n_runs"), args.pop("n_episodes"), **args)


def test_episode_arguments_are_validated():
    net, z, batch, u = _setup(0)
    for bad_u, match in ((u + 1.0, "uniforms"), (np.full_like(u, np.nan), "uniforms")):
        for episode in (uris.episode_numpy,):
            with pytest.raises(ValueError, match=match):
                episode(net, z, batch, bad_u, alpha=0.0, beta=0.5)
    with pytest.raises(ValueError, match="n_runs"):
        uris.episode_numpy(SoftmaxNetwork(4, 3, 4, n_runs=2), z, batch, u, alpha=0.0, beta=0.5)
    with pytest.raises(ValueError, match="beta"):
        uris.episode_numpy(net, z, batch, u, alpha=0.0, beta=1.0)
    with pytest.raises(ValueError, match="z"):
        uris.episode_numpy(net, {}, batch, u, alpha=0.0, beta=0.5)
    with pytest.raises(RuntimeError, match="reset"):
        uris.episode_numpy(net, z, URISBatch(6), u, alpha=0.0, beta=0.5)
    short = URISBatch(6, max_steps=10)
    short.reset()
    with pytest.raises(ValueError, match="steps left"):
        uris.episode_numpy(net, z, short, u, alpha=0.0, beta=0.5)


def test_run_controller_and_policy_statistics_validate():
    _, net = uris.npga_uris(2, 1, alpha=0.0, beta=0.9, rng=2)
    batch = URISBatch(2, rng=0)
    with pytest.raises(RuntimeError, match="reset"):
        uris.run_controller(net.params, batch, 5)
    batch.reset()
    with pytest.raises(ValueError, match="steps left"):
        uris.run_controller(net.params, batch, EPISODE_STEPS + 1)
    with pytest.raises(ValueError, match="W1"):
        uris.run_controller({**net.params, "W1": net.params["W1"][:1]}, batch, 5)
    with pytest.raises(TypeError, match="batch"):
        uris.run_controller(net.params, object(), 5)
    with pytest.raises(ValueError, match="retarget_every"):
        uris.run_controller(net.params, batch, 5, retarget_every=0)
    stats = uris.policy_statistics(net.params, batch, rng=1, n_steps=20)
    assert set(stats) == {"entropy", "speed", "closest"} and all(v.shape == (2,) for v in stats.values())
    assert (stats["entropy"] > 0).all() and (stats["entropy"] <= np.log(4) + 1e-12).all()
    with pytest.raises(ValueError, match="params"):
        uris.policy_statistics({**net.params, "b2": np.full((2, 4), np.inf)}, batch)


def test_turn_drive_brake_turns_drives_and_brakes():
    obs = np.array([[10.0, 1.0, 0, 0], [10.0, -1.0, 0, 0], [10.0, 0.0, 0, 0], [1.0, 0.0, 0, 0], [1.0, 0.0, 0, 0]])
    vel = np.array([[0.0, 0], [0, 0], [1.0, 0], [1.0, 0], [0.0, 0]])
    np.testing.assert_array_equal(uris.turn_drive_brake(obs, vel), [2, 3, 0, 1, 0])
    with pytest.raises(ValueError, match="vel"):
        uris.turn_drive_brake(obs, vel[:2])
    with pytest.raises(ValueError, match="k"):
        uris.turn_drive_brake(obs, vel, k=-1.0)


def test_bin_returns_and_npga_uris_validate():
    with pytest.raises(ValueError, match="returns"):
        uris.bin_returns(np.zeros((2, 10), dtype=int), 50)
    with pytest.raises(ValueError, match="returns"):
        uris.bin_returns(np.zeros(100), 50)
    with pytest.raises(ValueError, match="size"):
        uris.bin_returns(np.zeros((2, 100), dtype=int), 0)
    with pytest.raises(FloatingPointError, match="init_scale"):
        uris.npga_uris(2, 1, alpha=1e-4, beta=0.9, init_scale=1e300, rng=0)
    with pytest.raises(TypeError, match="progress"):
        uris.npga_uris(2, 1, alpha=1e-4, beta=0.9, progress=object())


def test_public_functions_have_resolvable_type_hints():
    import typing

    from course_lib.experiments._uris_kernel import episode_numba

    for name in uris.__all__:
        f = getattr(uris, name)
        if callable(f):
            typing.get_type_hints(f)
    typing.get_type_hints(episode_numba)
