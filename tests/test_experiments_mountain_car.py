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
    assert random.mean() > forward.mean()                # (the thesis's 110 for random is not reproduced)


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


@pytest.mark.parametrize("kw, msg", [({"holds": (0,)}, r"holds\[0\] must be"),
                                     ({"holds": (1,), "n_actions": (4,)}, "n_actions must hold 2 or 3")])
def test_held_random_bad_input(kw, msg):
    with pytest.raises(ValueError, match=msg):
        mc.held_random_lengths(**kw)


@pytest.mark.parametrize("kw, exc, msg", [
    ({"epsilon": 2.0}, ValueError, "epsilon must satisfy 0 <= epsilon <= 1; got 2.0"),       # used to run
    ({"gamma": 1.5}, ValueError, "gamma must satisfy 0 <= gamma <= 1; got 1.5"),             # used to run
    ({"alpha": 0.0}, ValueError, "alpha must satisfy 0 < alpha"),
    ({"alpha": np.nan}, ValueError, "alpha must be a finite real number"),
    ({"n_runs": 2.5}, TypeError, "n_runs must be an integer >= 1; got 2.5"),
    ({"n_runs": 0}, ValueError, "n_runs must be an integer >= 1; got 0"),
    ({"n_eval": 0}, ValueError, "n_eval must be an integer >= 1"),
    ({"checkpoints": [0.5, 1.5]}, TypeError, "checkpoints must be a non-empty sequence of integers"),
    ({"checkpoints": []}, TypeError, "checkpoints must be a non-empty sequence of integers"),
    ({"checkpoints": [-1, 5]}, ValueError, "increasing non-negative"),
    ({"progress": 3}, TypeError, "progress must be None or have an update"),
    ({"rng": -1}, ValueError, "rng seed must be a non-negative integer"),
])
def test_q_learning_bad_input(kw, exc, msg):
    args = {"n_runs": 1, "checkpoints": [0, 10], "n_eval": 2, **kw}
    with pytest.raises(exc, match=msg):
        mc.q_learning(args.pop("n_runs"), args.pop("checkpoints"), **args)


def test_q_learning_divergence_is_caught_by_magnitude():
    # alpha = 1e6 used to return ordinary-looking episode lengths while Q reached -1e156
    with pytest.raises(FloatingPointError, match=r"Q-learning diverged at step \d+: parameters of runs \["):
        mc.q_learning(2, [0, 5000], alpha=1e6, n_eval=2, rng=0)


@pytest.mark.parametrize("kw, exc, msg", [
    ({"alpha": -1e-3}, ValueError, "alpha must satisfy 0 < alpha"),
    ({"beta": 1.0}, ValueError, "beta must satisfy 0 <= beta < 1"),
    ({"n_phases": -1}, ValueError, "n_phases must be an integer >= 0"),
    ({"n_runs": 2.5}, TypeError, "n_runs must be an integer"),
    ({"phase_steps": 0}, ValueError, "phase_steps must be an integer >= 1"),
    ({"n_hidden": 0}, ValueError, "n_hidden must be an integer >= 1"),
])
def test_npga_bad_input(kw, exc, msg):
    args = {"n_runs": 1, "n_phases": 1, "n_eval": 2, "phase_steps": 5, **kw}
    with pytest.raises(exc, match=msg):
        mc.npga(args.pop("n_runs"), args.pop("n_phases"), **args)


def test_npga_divergence_is_caught_by_magnitude():
    with pytest.raises(FloatingPointError, match="NPGA diverged at step 50"):
        mc.npga(2, 1, alpha=1e14, phase_steps=50, n_eval=2, rng=0)


def test_policy_lengths_and_helpers_bad_input():
    fwd = lambda p, v, alive: np.full(len(p), 1)
    with pytest.raises(TypeError, match="choose must be a function"):
        mc.policy_lengths(3, 10, 0)
    with pytest.raises(ValueError, match=r"thrusts must be \(-1, 0, 1\) or \(-1, 1\)"):
        mc.policy_lengths(fwd, 10, 0, thrusts=(-2.0, 2.0))
    with pytest.raises(TypeError, match="n_episodes must be an integer"):
        mc.policy_lengths(fwd, 2.5, 0)
    with pytest.raises(ValueError, match="actions must lie in"):
        mc.policy_lengths(lambda p, v, alive: np.full(len(p), -1), 10, 0)      # -1 is not "the last"
    with pytest.raises(ValueError, match=r"Q must have shape \(any, 27000, 3\)"):
        mc.greedy_lengths(np.zeros((2, 10, 3)), 5, 0)
    with pytest.raises(ValueError, match="n_repeats must be an integer"):
        mc.reference_lengths(10, 0)
    with pytest.raises(ValueError, match="p and v must have the same shape"):
        mc.discretise(np.zeros(3), np.zeros(2))
    with pytest.raises(ValueError, match="p must be finite"):
        mc.scaled_inputs(np.array([np.nan]), np.zeros(1))
    with pytest.raises(TypeError, match="holds must be a non-empty sequence"):
        mc.held_random_lengths(5)
    assert mc.policy_lengths(fwd, 4, 0, thrusts=[-1, 0, 1]).shape == (4,)     # any sequence of the thrusts


def test_every_public_function_has_resolvable_hints():
    import typing

    from course_lib.envs import mountain_car as env_mc
    from course_lib import npga
    for mod in (mc, env_mc, npga):
        for name in mod.__all__:
            obj = getattr(mod, name)
            if callable(obj):
                typing.get_type_hints(obj.__init__ if isinstance(obj, type) else obj)
                for attr in vars(obj).values() if isinstance(obj, type) else ():
                    if callable(attr):
                        typing.get_type_hints(attr)
