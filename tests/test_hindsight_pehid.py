"""PEHID's first round: TEST against the policy that acted, or keep every pair (course_lib.hindsight.pehid)."""
import numpy as np
import pytest

from course_lib.envs import BARRIER_MAP, GridWorld, PointReach
from course_lib.hindsight import pchid_reach as cont
from course_lib.hindsight import pchid
from course_lib.hindsight.pehid import pehid_grid, standing_policy

GRID = GridWorld(BARRIER_MAP)


def first_round_masks(first_round, rng=0):
    seen = {}

    def callback(r, states, actions, masks):
        if r == 0:
            seen.update(states=states, actions=actions, masks=masks)

    pehid_grid(GRID, n_rounds=1, episodes_per_round=30, K=5, first_round=first_round, callback=callback,
               rng=rng, n_iter=5)
    return seen


def test_first_round_keep_takes_every_nontrivial_pair():
    seen = first_round_masks("keep")
    for k, mask in enumerate(seen["masks"], start=1):
        ps, pg, _ = pchid.hindsight_pairs(seen["states"], seen["actions"], k)
        np.testing.assert_array_equal(mask, ps != pg)


def test_first_round_test_drops_exactly_pairs_the_random_walk_can_shortcut():
    seen = first_round_masks("test")
    dist = pchid.shortest_path_lengths(GRID)
    dropped_short = 0
    for k, mask in enumerate(seen["masks"], start=1):
        ps, pg, _ = pchid.hindsight_pairs(seen["states"], seen["actions"], k)
        d = dist[ps, pg]
        assert not np.any(mask & (ps == pg))               # a pair with s = g never enters
        assert np.all(mask[d >= k])                         # k - 1 random steps cannot reach a goal >= k away
        dropped_short += np.sum(~mask & (d > 0) & (d < k))
        if k == 1:
            np.testing.assert_array_equal(mask, ps != pg)
    assert dropped_short > 0                                # ... but some closer goals are reached by chance


def test_pointreach_first_round_test_is_the_radius_check():
    env = PointReach()
    rng = np.random.default_rng(1)
    x, g = rng.uniform(-1, 1, (2000, 2)), rng.uniform(-1, 1, (2000, 2))
    g[:500] = x[:500] + rng.normal(0, env.radius, (500, 2))           # many pairs near the radius
    for k in range(1, 5):
        np.testing.assert_array_equal(cont.k_step_test(env, standing_policy, x, g, k),
                                      np.linalg.norm(x - g, axis=1) > env.radius)


def test_both_first_rounds_learn():
    S = GRID.n_cells
    s, g = np.meshgrid(np.arange(S), np.arange(S), indexing="ij")
    pairs = (s[s != g], g[s != g])
    for first_round in ("test", "keep"):
        _, _, success = pehid_grid(GRID, n_rounds=4, episodes_per_round=40, K=4, eval_pairs=pairs,
                                   first_round=first_round, rng=0, n_iter=100)
        assert success[-1] > 0.7 and success[-1] > success[0] - 0.02


def test_bad_first_round():
    with pytest.raises(ValueError, match="first_round"):
        pehid_grid(GRID, n_rounds=1, episodes_per_round=2, K=1, first_round="skip")


def test_bad_pehid_grid_arguments():
    S = GRID.n_cells
    kw = dict(n_rounds=1, episodes_per_round=2, K=1, length=3)
    for bad, exc, msg in ((dict(K=4), ValueError, r"K must be an integer in \[1, 3\]"),
                          (dict(episodes_per_round=0), ValueError, "episodes_per_round must be an integer >= 1"),
                          (dict(eps_start=1.5), ValueError, "eps_start must satisfy"),
                          (dict(eval_pairs=(np.array([-1]), np.array([0]))), ValueError, r"eval_pairs\[0\] must be"),
                          (dict(eval_pairs=(np.array([0]), np.array([S]))), ValueError, r"eval_pairs\[1\] must be"),
                          (dict(eval_pairs=np.zeros((2, 3), int)), TypeError, "eval_pairs must be a pair"),
                          (dict(callback="f"), TypeError, "callback must be callable"),
                          (dict(l2=-1.0), ValueError, "l2 must satisfy"),
                          (dict(n_iter=2.5), TypeError, "n_iter must be an integer")):
        with pytest.raises(exc, match=msg):
            pehid_grid(GRID, **(kw | bad))
    with pytest.raises(ValueError, match="needs deterministic dynamics"):
        pehid_grid(GridWorld(BARRIER_MAP, slip=0.1), **kw)


def test_standing_policy_checks_its_pairs():
    assert np.array_equal(standing_policy(np.ones((3, 2)), np.zeros((3, 2))), np.zeros((3, 2)))
    with pytest.raises(ValueError, match="x must be finite"):
        standing_policy(np.full((3, 2), np.nan), np.zeros((3, 2)))
