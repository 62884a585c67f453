"""PCHID on grid worlds: BFS ground truth, TEST, hindsight data, the two HID models; goal Q-learning +- HER."""
import numpy as np
import pytest

from course_lib.envs import BARRIER_MAP, GridWorld
from course_lib.hindsight.her import goal_q_learning
from course_lib.hindsight.pchid import (DisplacementHID, TabularHID, hindsight_pairs, k_step_test, random_walks,
                                        rollout, shortest_path_lengths, success_rate, train_pchid)

CORRIDOR = """
#######
#.....#
#######
"""
ENV = GridWorld(BARRIER_MAP)
DIST = shortest_path_lengths(ENV)


def test_bfs_by_hand():
    env = GridWorld(CORRIDOR, goal_conditioned=True, goal_anywhere=True)
    d = shortest_path_lengths(env)
    np.testing.assert_array_equal(d, np.abs(np.arange(5)[:, None] - np.arange(5)[None, :]))
    # the barrier: from the start (4, 4) to the cell above the wall (1, 4) is a 9-step detour, not 3
    assert DIST[ENV.index[(4, 4)], ENV.index[(1, 4)]] == 9


def test_hindsight_pairs_shapes_and_content():
    states = np.array([[0, 1, 2, 3]])
    actions = np.array([[1, 1, 1]])
    s, g, a = hindsight_pairs(states, actions, 2)
    np.testing.assert_array_equal(s, [0, 1]) and np.testing.assert_array_equal(g, [2, 3])
    assert a.tolist() == [1, 1]


def oracle(s, g):
    """The optimal policy from BFS: a move that lowers the distance to g."""
    return np.argmin(DIST[ENV.next_cell[s], np.asarray(g)[:, None]], axis=1)


def test_test_is_exact_with_optimal_subpolicies():
    S = ENV.n_cells
    s, g = (x.ravel() for x in np.meshgrid(np.arange(S), np.arange(S), indexing="ij"))
    for k in range(1, 8):
        np.testing.assert_array_equal(k_step_test(ENV, oracle, s, g, k), DIST[s, g] >= k)


def test_learned_test_errs_one_sidedly_and_less_with_more_data():
    # TEST can only wrongly *accept* (a shorter pair the learned policy cannot yet solve), never reject
    errors = []
    for n in (30, 1000):
        states, actions = random_walks(ENV, n, 20, rng=0)
        hid, acc = train_pchid(ENV, states, actions, 4)
        wrong = 0
        for k in range(1, 5):
            s, g, a = hindsight_pairs(states, actions, k)
            test = k_step_test(ENV, hid.policy, s, g, k)
            assert np.all(test[DIST[s, g] >= k])              # every truly k-step pair is accepted
            assert np.all(DIST[acc[k][0], acc[k][1]] <= k)    # hindsight pairs are at most k steps apart
            wrong += np.sum(DIST[acc[k][0], acc[k][1]] < k)
        errors.append(wrong / sum(len(acc[k][0]) for k in acc))
    assert errors[1] < errors[0]


def test_tabular_subpolicies_solve_their_own_data():
    # with dense data, pi_k solves each k-step pair it accepted within k steps (Corollary 2.5 on its domain)
    states, actions = random_walks(ENV, 2000, 20, rng=1)
    hid, acc = train_pchid(ENV, states, actions, 3)
    for k, (s, g, a) in acc.items():
        exact = DIST[s, g] == k
        assert exact.mean() > 0.99
        np.testing.assert_array_equal(rollout(ENV, hid.policy, s[exact], g[exact], 10), k)


def _answers_on_earlier_pairs(model):
    """After each k, the fraction of distinct pairs accepted at smaller k whose action changed."""
    states, actions = random_walks(ENV, 400, 30, rng=20261216)
    _, acc = train_pchid(ENV, states, actions, 5, model=model)
    seen, before, changed = [], {}, {}

    def callback(k, hid):
        if k > 1:
            changed[k] = np.mean(hid.policy(before["s"], before["g"]) != before["a"])
        seen.append(acc[k][0] * ENV.n_cells + acc[k][1])
        pair = np.unique(np.concatenate(seen))
        before.update(s=pair // ENV.n_cells, g=pair % ENV.n_cells)
        before["a"] = hid.policy(before["s"], before["g"])
    train_pchid(ENV, states, actions, 5, model=model, callback=callback)
    return changed


def test_tabular_pchid_is_a_policy_continuation():
    # Definition 1: extending to k-step pairs leaves the answer on every earlier pair unchanged
    assert all(c == 0.0 for c in _answers_on_earlier_pairs("tabular").values())


def test_displacement_pchid_is_not_a_continuation_by_construction():
    # refitting on all pairs pooled can change the answer on pairs learnt at smaller k (chapter 10)
    assert max(_answers_on_earlier_pairs("displacement").values()) > 0.0


def test_displacement_model_extrapolates_in_the_open():
    open_env = GridWorld("#######\n#.....#\n#.....#\n#.....#\n#######", goal_conditioned=True, goal_anywhere=True)
    states, actions = random_walks(open_env, 100, 20, rng=2)
    hid, _ = train_pchid(open_env, states, actions, 1, model="displacement")
    S = open_env.n_cells
    s, g = np.meshgrid(np.arange(S), np.arange(S), indexing="ij")
    mask = s != g
    assert success_rate(open_env, hid.policy, (s[mask], g[mask])) > 0.95
    tab, _ = train_pchid(open_env, states, actions, 1)
    assert success_rate(open_env, tab.policy, (s[mask], g[mask])) < 0.5      # a table cannot extrapolate


def test_unknown_pairs_fail_rather_than_move():
    hid = TabularHID(ENV.n_cells, 1)
    assert hid.policy(np.array([0]), np.array([5])).tolist() == [-1]
    assert np.isinf(rollout(ENV, hid.policy, [0], [5], 20)[0])


def test_seeded_and_batched_random_walks():
    a = random_walks(ENV, 5, 10, rng=3)
    b = random_walks(ENV, 5, 10, rng=3)
    np.testing.assert_array_equal(a[0], b[0])
    assert np.all(ENV.next_cell[a[0][:, :-1], a[1]] == a[0][:, 1:])


def test_her_beats_plain_q_learning_on_the_barrier_map():
    S = ENV.n_cells
    s, g = np.meshgrid(np.arange(S), np.arange(S), indexing="ij")
    mask = s != g
    rates = {}
    for her in (False, True):
        Q = goal_q_learning(ENV, 1500, her=her, epsilon=0.5, rng=4)
        rates[her] = success_rate(ENV, lambda x, y: Q[x, y].argmax(axis=1), (s[mask], g[mask]))
    assert rates[True] > rates[False] + 0.05


@pytest.mark.parametrize("call, exc, msg", [
    (lambda: shortest_path_lengths(GridWorld(BARRIER_MAP, slip=0.1)), ValueError, "needs deterministic dynamics"),
    (lambda: shortest_path_lengths("grid"), TypeError, "env must be a GridWorld"),
    (lambda: random_walks(ENV, 0, 5), ValueError, "n_episodes must be an integer >= 1"),
    (lambda: hindsight_pairs(np.zeros((2, 4), int), np.zeros((2, 3), int), 4), ValueError, r"k must be in \[1, 3\]"),
    (lambda: k_step_test(ENV, None, [0], [1], 0), ValueError, "k must be an integer >= 1"),
    (lambda: train_pchid(ENV, *random_walks(ENV, 2, 3, rng=0), 2, model="mlp"), ValueError, "model must be one of 'tabular', 'displacement'"),
    (lambda: goal_q_learning(ENV, 10, her=True, epsilon=1.5), ValueError, r"epsilon must satisfy 0.0 <= epsilon <= 1.0"),
    (lambda: goal_q_learning(ENV, 10, her=True, alpha=0.0), ValueError, r"alpha must satisfy 0.0 < alpha <= 1.0; got 0.0"),
])
def test_bad_input(call, exc, msg):
    with pytest.raises(exc, match=msg):
        call()


def test_pehid_grid_learns_and_is_reproducible():
    from course_lib.hindsight.pehid import linear_schedule, pehid_grid

    np.testing.assert_allclose(linear_schedule(1.0, 0.1, 4), [1.0, 0.7, 0.4, 0.1])
    S = ENV.n_cells
    s, g = np.meshgrid(np.arange(S), np.arange(S), indexing="ij")
    mask = s != g
    _, steps, success = pehid_grid(ENV, n_rounds=4, episodes_per_round=40, K=4, eval_pairs=(s[mask], g[mask]), rng=0, n_iter=100)
    assert steps.tolist() == [1200, 2400, 3600, 4800]
    assert success[-1] > 0.7 and success[-1] >= success[0]
    _, _, again = pehid_grid(ENV, n_rounds=4, episodes_per_round=40, K=4, eval_pairs=(s[mask], g[mask]), rng=0, n_iter=100)
    np.testing.assert_array_equal(success, again)


def test_pehid_bad_input():
    from course_lib.hindsight.pehid import linear_schedule, pehid_grid

    with pytest.raises(ValueError, match=r"eps_end must satisfy 0 <= eps_end <= eps_start = 0.1; got 0.5"):
        pehid_grid(ENV, n_rounds=2, episodes_per_round=2, K=1, eps_start=0.1, eps_end=0.5)
    with pytest.raises(ValueError, match="n_rounds must be an integer >= 1"):
        pehid_grid(ENV, n_rounds=0, episodes_per_round=2, K=1)
    with pytest.raises(ValueError, match="n must be an integer >= 1"):
        linear_schedule(1, 0, 0)


WALKS = random_walks(ENV, 3, 6, rng=0)
S_ = ENV.n_cells


@pytest.mark.parametrize("call, exc, msg", [
    # -1 used to mean the last cell / action silently
    (lambda: TabularHID(S_, 2).fit(1, [-1], [0], [0]), ValueError, r"s must be integer index\(es\) in \[0, 30\)"),
    (lambda: TabularHID(S_, 2).fit(1, [0], [1], [-1]), ValueError, r"a must be integer index\(es\) in \[0, 4\)"),
    (lambda: TabularHID(S_, 2).fit(0, [0], [1], [0]), ValueError, r"k must be an integer in \[1, 2\]"),  # table 0 unread
    (lambda: TabularHID(S_, 2).fit(3, [0], [1], [0]), ValueError, r"k must be an integer in \[1, 2\]"),
    (lambda: TabularHID(S_, 2).fit(1, [0, 1], [1], [0]), ValueError, "g must have the shape of s"),
    (lambda: TabularHID(S_, 2).policy([0], [S_]), ValueError, "g must be integer index"),
    (lambda: TabularHID(2.5, 2), TypeError, "n_cells must be an integer"),
    (lambda: TabularHID(S_, 0), ValueError, "K must be an integer >= 1"),
    (lambda: DisplacementHID(ENV).fit([0], [1], [4]), ValueError, r"a must be integer index\(es\) in \[0, 4\)"),
    (lambda: DisplacementHID(ENV).fit([0, 1], [1, 2], [0]), ValueError, "a must have the shape of s"),
    (lambda: DisplacementHID(ENV).logits([0.5], [1]), TypeError, "s must be integer index"),
    (lambda: DisplacementHID(ENV, lr=0.0), ValueError, "lr must satisfy 0.0 < lr"),
    (lambda: DisplacementHID("grid"), TypeError, "env must be a GridWorld"),
    (lambda: rollout(ENV, "pi", [0], [1], 5), TypeError, "policy must be a callable"),
    (lambda: rollout(ENV, lambda s, g: np.full(len(s), 7), [0], [1], 5), ValueError, "policy must return integer"),
    (lambda: rollout(ENV, lambda s, g: s * 0, [0], [1], 2.5), TypeError, "max_steps must be an integer"),
    (lambda: success_rate(ENV, lambda s, g: s * 0, (np.array([], int), np.array([], int))), ValueError,
     r"pairs\[0\] must hold at least 1 pair"),                                        # used to return NaN
    (lambda: success_rate(ENV, lambda s, g: s * 0, [0, 1, 2]), TypeError, "pairs must be a pair"),
    (lambda: hindsight_pairs(WALKS[0], WALKS[1][:, :3], 1), ValueError, "states and actions must have shapes"),
    (lambda: hindsight_pairs(WALKS[0] * 0 - 1, WALKS[1], 1), ValueError, "states must be integer index"),
    (lambda: hindsight_pairs(*WALKS, 1.0), TypeError, "k must be an integer"),
    (lambda: train_pchid(ENV, *WALKS, 7), ValueError, r"K must be an integer in \[1, 6\]"),
    (lambda: train_pchid(ENV, WALKS[0][:, ::-1], WALKS[1], 2), ValueError, "states must follow env's moves"),
    (lambda: train_pchid(ENV, *WALKS, 2, n_iter=5), ValueError, "model='tabular' takes none"),
    (lambda: train_pchid(ENV, *WALKS, 2, callback=1), TypeError, "callback must be callable"),
    (lambda: goal_q_learning(ENV, 10, her="yes"), TypeError, "her must be True or False"),
    (lambda: goal_q_learning(ENV, 2.5, her=True), TypeError, "n_episodes must be an integer"),
    (lambda: goal_q_learning(ENV, 10, her=True, gamma=float("nan")), ValueError, "gamma must be a finite real"),
    (lambda: goal_q_learning(ENV, 10, her=True, n_relabel=-1), ValueError, "n_relabel must be an integer >= 0"),
    (lambda: goal_q_learning(GridWorld(BARRIER_MAP, slip=0.2), 10, her=True), ValueError, "env.slip must be 0"),
    (lambda: goal_q_learning("grid", 10, her=True), TypeError, "env must be a GridWorld"),
])
def test_bad_arguments_are_named(call, exc, msg):
    with pytest.raises(exc, match=msg):
        call()


def test_displacement_fit_with_bincount_equals_add_at():
    # the gradient sums moved from np.add.at to np.bincount: same numbers, bit for bit
    from course_lib.sampling import softmax
    s, g, a = hindsight_pairs(*random_walks(ENV, 40, 10, rng=5), 1)
    hid = DisplacementHID(ENV, n_iter=3).fit(s, g, a)
    ref = DisplacementHID(ENV, n_iter=3)
    pair, where = np.unique(s * ENV.n_cells + g, return_inverse=True)
    Y = np.zeros((len(pair), 4))
    np.add.at(Y, (where, a), 1.0)
    ps, pg = pair // ENV.n_cells, pair % ENV.n_cells
    psi, pattern = ref._features(ps, pg)
    n_pair = Y.sum(axis=1, keepdims=True)
    count = np.bincount(ps * 9 + pattern, weights=n_pair[:, 0], minlength=ref.V.shape[0] * 9).reshape(ref.V.shape[:2])
    per_entry = len(a) / np.maximum(count, 1.0)[:, :, None]
    for _ in range(3):
        z = psi @ ref.W + ref.V[ps, pattern]
        p = np.exp(z - z.max(axis=1, keepdims=True))
        p /= p.sum(axis=1, keepdims=True)
        assert np.array_equal(p, softmax(z))
        err = (n_pair * p - Y) / len(a)
        gV = np.zeros_like(ref.V)
        np.add.at(gV, (ps, pattern), err)
        ref.W -= ref.lr * (psi.T @ err + ref.l2 * ref.W)
        ref.V -= ref.lr * (per_entry * gV + ref.l2 * ref.V)
    assert np.array_equal(hid.W, ref.W) and np.array_equal(hid.V, ref.V)


def test_zero_budgets_are_documented_edge_cases():
    env = GridWorld(CORRIDOR, goal_conditioned=True, goal_anywhere=True)
    policy = lambda s, g: np.ones(np.shape(s), dtype=int)   # noqa: E731
    s, g = np.array([0, 1, 2]), np.array([0, 3, 2])
    np.testing.assert_array_equal(rollout(env, policy, s, g, 0), [0.0, np.inf, 0.0])   # only s == g is solved
    assert success_rate(env, policy, (s, g), max_steps=0) == pytest.approx(2 / 3)
    model = DisplacementHID(env, n_iter=0)                 # fit is a no-op: the model stays untrained
    model.fit(s, g, np.array([1, 1, 1]))
    assert not model.W.any() and not model.V.any()
    # n_relabel = 0 with HER replays the episode's own goal only: the same table as without HER
    q0 = goal_q_learning(env, 5, her=True, n_relabel=0, length=6, rng=3)
    np.testing.assert_array_equal(q0, goal_q_learning(env, 5, her=False, length=6, rng=3))
