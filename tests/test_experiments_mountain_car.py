import numpy as np
import pytest

from course_lib.envs.mountain_car import P_MAX, P_MIN, V_MAX
from course_lib.experiments import mountain_car as mc


def test_grid_has_180_by_150_cells_covering_the_state_space():
    p = np.array([P_MIN, P_MAX, P_MIN, P_MAX, 0.0])
    v = np.array([-V_MAX, -V_MAX, V_MAX, V_MAX, 0.0])
    idx = mc.discretise(p, v)
    assert idx.min() == 0 and idx.max() == 180 * 150 - 1
    pc = P_MIN + (np.arange(180) + 0.5) * (P_MAX - P_MIN) / 180          # cell centres
    vc = -V_MAX + (np.arange(150) + 0.5) * 2 * V_MAX / 150
    pp, vv = np.meshgrid(pc, vc, indexing="ij")
    np.testing.assert_array_equal(mc.discretise(pp.ravel(), vv.ravel()), np.arange(180 * 150))   # a bijection


def test_reference_levels_measured_by_the_same_code():
    ref = mc.reference_lengths(500, 20, rng=1)
    forward, random = ref["forward"], ref["random"]
    # the thesis reports 86 for always-forward; this model gives the same within sampling error
    assert abs(forward.mean() - 86) < 4 * forward.std(ddof=1) / np.sqrt(len(forward)) + 1.5
    assert random.mean() > forward.mean()                       # (the thesis's 110 for random is not reproduced)


def test_energy_pumping_policy_is_near_the_reported_optimum():
    lengths = mc.policy_lengths(lambda p, v, alive: np.where(v >= 0, 1, 0), 5000, np.random.default_rng(2),
                                thrusts=(-1.0, 1.0))
    assert 45 < lengths.mean() < 60                              # cf. Q-learning's 50 and NPGA's 52.5


def test_q_learning_prefix_is_bit_identical_and_learning_starts():
    short = mc.q_learning(3, [0, 2000], n_eval=20, rng=3)
    longer = mc.q_learning(3, [0, 2000, 4000], n_eval=20, rng=3)
    np.testing.assert_array_equal(short, longer[:, :2])
    with pytest.raises(ValueError, match="increasing"):
        mc.q_learning(1, [10, 5])


def test_npga_is_reproducible():
    # (whether it learns reliably with the defaults is open: see the issue on chapter 6's experiments)
    a, net_a = mc.npga(4, 3, rng=4, n_eval=20)
    b, net_b = mc.npga(4, 3, rng=4, n_eval=20)
    np.testing.assert_array_equal(net_a.params["W1"], net_b.params["W1"])
    np.testing.assert_array_equal(a, b)
    assert a.shape == (4, 4) and np.all((1 <= a) & (a <= 200))


def test_held_random_family_matches_its_two_limits():
    out = mc.held_random_lengths((1, 200), (3, 2), 6000, rng=5)
    # hold 1, three actions: the stated random policy, as reference_lengths measures it independently
    ref = mc.reference_lengths(500, 12, rng=6)["random"]
    one = out[3, 1]
    se = np.hypot(one.std(ddof=1) / np.sqrt(len(one)), ref.std(ddof=1) / np.sqrt(len(ref)))
    assert abs(one.mean() - ref.mean()) < 4 * se
    # hold 200, two actions: half the episodes always forward, half always reverse
    g = np.random.default_rng(7)
    const = [mc.policy_lengths(lambda p, v, alive, a=a: np.full(len(p), a), 6000, g, thrusts=(-1.0, 1.0))
             for a in (0, 1)]
    mix = 0.5 * (const[0].mean() + const[1].mean())
    held = out[2, 200]
    se = np.sqrt(held.var(ddof=1) / len(held) + (const[0].var(ddof=1) + const[1].var(ddof=1)) / (4 * 6000))
    assert abs(held.mean() - mix) < 4 * se


@pytest.mark.parametrize("kw, msg", [({"holds": (0,)}, "hold must be"), ({"holds": (1,), "n_actions": (4,)},
                                                                           "n_actions must hold 2 or 3")])
def test_held_random_bad_input(kw, msg):
    with pytest.raises(ValueError, match=msg):
        mc.held_random_lengths(**kw)
