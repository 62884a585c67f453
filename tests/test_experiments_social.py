"""course_lib.experiments.social: the uniqueness-versus-performance experiment of chapter 12."""
import numpy as np
import pytest

from course_lib import diversity as dv
from course_lib import ppo
from course_lib.envs import PointRoutesBatch
from course_lib.experiments.social import evaluate, main, trajectory_uniqueness, uniqueness_experiment


def test_experiment_command_reports_a_missing_environment(capsys):
    assert main(["--env", "NoSuchEnv-v0"]) == 2
    assert "cannot make 'NoSuchEnv-v0'" in capsys.readouterr().err


def test_experiment_is_reproducible():
    methods = (("PPO", "ppo", {}), ("IPD", "ipd", {"r0": 0.5}))
    a = uniqueness_experiment(n_seeds=2, n_iters=3, methods=methods, rng=1)
    b = uniqueness_experiment(n_seeds=2, n_iters=3, methods=methods, rng=1)
    np.testing.assert_array_equal(a["performance"], b["performance"])
    np.testing.assert_array_equal(a["uniqueness"], b["uniqueness"])
    # (the old assert here, relative_uniqueness[0].mean() == 1, held by construction: it was removed)


def test_evaluated_uniqueness_is_gaussian_tv_on_the_policys_own_episodes():
    # the rollout's fast inline distance against the checked closed form in course_lib.diversity,
    # recomputed step by step on the same episodes (same generator state)
    ref = ppo.train_ppo(3, rng=2).policy
    pol = ppo.train_ppo(3, rng=3).policy
    ret, u = evaluate(pol, [ref], PointRoutesBatch(16), 30, np.random.default_rng(9))
    ro = ppo.collect(pol, PointRoutesBatch(16), 30, np.random.default_rng(9))
    obs = ro.obs.reshape(-1, 2)
    tv = dv.gaussian_tv(np.clip(pol.mean(obs), -1, 1), np.clip(ref.mean(obs), -1, 1), [0.3, 0.3])
    tv = tv.reshape(ro.alive.shape)
    per_episode = [tv[ro.alive[:, i], i].mean() for i in range(16)]
    assert u == pytest.approx(np.mean(per_episode), rel=1e-12)
    assert ret == pytest.approx(ro.episode_returns().mean(), rel=1e-12)


def test_bad_inputs():
    with pytest.raises(ValueError, match="estimator"):
        evaluate(ppo.GaussianPolicy(), [ppo.GaussianPolicy()], PointRoutesBatch(2), 5, 0, estimator="mean")
    with pytest.raises(ValueError, match="references"):
        evaluate(ppo.GaussianPolicy(), [], PointRoutesBatch(2), 5, 0)
    with pytest.raises(ValueError, match="n_seeds"):
        uniqueness_experiment(n_seeds=0)
    with pytest.raises(ValueError, match="methods"):
        uniqueness_experiment(methods=(("TRPO", "trpo", {}),))
    with pytest.raises(ValueError, match="ppo_kw"):
        uniqueness_experiment(ppo_kw={"learning_rate": 1e-3})


def test_trajectory_uniqueness_is_theorem_43s_estimator_not_the_pooled_ratio():
    rng = np.random.default_rng(4)
    # fixed-length episodes: the per-trajectory mean and the pooled mean coincide
    r = rng.uniform(size=(7, 50))
    np.testing.assert_allclose(trajectory_uniqueness(r, np.ones((7, 50), bool)).mean(), r.mean())
    # lengths 1 (distance 1) or 2 (distances 0, 0) with probability 1/2 each:
    # E[per-trajectory mean] = 1/2, while the pooled ratio tends to (1/2) / (3/2) = 1/3
    n = 20_000
    short = rng.random(n) < 0.5
    r = np.vstack([np.where(short, 1.0, 0.0), np.zeros(n)])
    alive = np.vstack([np.ones(n, bool), ~short])
    u = trajectory_uniqueness(r, alive)
    assert abs(u.mean() - 0.5) < 4 * u.std(ddof=1) / np.sqrt(n)
    pooled = r[alive].mean()
    assert abs(pooled - 1 / 3) < 0.02 and abs(pooled - 0.5) > 0.1
    with pytest.raises(ValueError, match="at least one step"):
        trajectory_uniqueness(np.zeros((2, 1)), np.zeros((2, 1), bool))
    with pytest.raises(ValueError, match=r"\(T, N\)"):
        trajectory_uniqueness(np.zeros(3), np.ones(3, bool))
