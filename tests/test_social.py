import numpy as np
import pytest
from scipy.optimize import minimize

from course_lib import social as so


def random_pairs(rng, n=500, dim=5):
    return rng.standard_normal((n, dim)), rng.standard_normal((n, dim))


def test_corrected_bisector_satisfies_18_for_every_angle():
    for u, v in zip(*random_pairs(np.random.default_rng(0))):
        p = so.tnb_direction(u, v)
        assert u @ p > 0 and v @ p > 0


def test_printed_bisector_breaks_18_exactly_when_obtuse():
    for u, v in zip(*random_pairs(np.random.default_rng(1))):
        p = so.tnb_direction(u, v, as_printed=True)
        cos = u @ v / np.linalg.norm(u) / np.linalg.norm(v)
        if cos <= 0:
            np.testing.assert_allclose(v @ p, 2 * np.linalg.norm(u) * np.linalg.norm(v) * cos, atol=1e-10)
            assert v @ p <= 0 and u @ p > 0
        else:
            np.testing.assert_allclose(p, so.tnb_direction(u, v))


def test_lp_direction_is_feasible_and_beats_the_scaled_bisector():
    for u, v in zip(*random_pairs(np.random.default_rng(2), n=100)):
        eta, p = so.feasible_direction_lp(u, v)
        assert eta > 0 and np.all(np.abs(p) <= 1 + 1e-9)
        assert u @ p >= eta - 1e-9 and v @ p >= eta - 1e-9
        b = so.tnb_direction(u, v)
        b = b / np.abs(b).max()                           # a feasible point of the LP
        assert eta >= min(u @ b, v @ b) - 1e-9
    eta, p = so.feasible_direction_lp([1.0, 0.0], [-1.0, 0.0])    # exactly opposite: no strict direction
    assert eta == pytest.approx(0.0, abs=1e-12)
    eta, p = so.feasible_direction_lp([1.0, 2.0], [-1.0, 0.0], active=False)   # inactive: the task alone
    assert eta == pytest.approx(3.0)


def test_wsr_penalty_and_barrier_formulas():
    u, v = np.array([1.0, 0.0]), np.array([0.0, 2.0])
    np.testing.assert_allclose(so.wsr_direction(u, v, 0.25), [1.0, 6.0])
    np.testing.assert_allclose(so.penalty_direction(u, v, 0.1, 0.25), u)          # feasible: no penalty
    np.testing.assert_allclose(so.penalty_direction(u, v, -0.1, 0.25), [1.0, 6.0])
    np.testing.assert_allclose(so.barrier_direction(u, v, 0.5, 0.1), [1.0, 0.4])


def test_toy_gradients_match_finite_differences():
    toy = so.BanditToy()
    rng = np.random.default_rng(3)
    for theta in rng.uniform(-2, 3, (20, 2)):
        for fun, grad in ((toy.f, toy.grad_f), (toy.g, toy.grad_g)):
            h = 1e-6
            fd = [(fun(theta + h * e) - fun(theta - h * e)) / (2 * h) for e in np.eye(2)]
            np.testing.assert_allclose(grad(theta), fd, atol=1e-6)


def test_ipd_path_stays_feasible_and_finds_the_constrained_optimum():
    toy = so.BanditToy()
    best = max((minimize(lambda t: -toy.f(t), x0, constraints=[dict(type="ineq", fun=toy.g)], method="SLSQP")
                for x0 in [(0, 0), (2, 3), (-1, 4)]), key=lambda r: -r.fun)
    path = so.ascend(toy, "ipd", [0.0, 0.0], n_steps=800, lr=0.5, alpha=0.05, decay=0.995)
    assert np.all(toy.g(path) > 0)
    assert toy.f(path[-1]) == pytest.approx(-best.fun, abs=2e-3)


def test_bad_inputs():
    with pytest.raises(ValueError, match="same length"):
        so.tnb_direction([1.0, 0.0], [1.0])
    with pytest.raises(ValueError, match="non-zero"):
        so.tnb_direction([0.0, 0.0], [1.0, 0.0])
    with pytest.raises(ValueError, match="alpha"):
        so.wsr_direction([1.0], [1.0], 0.0)
    with pytest.raises(ValueError, match="feasible region"):
        so.barrier_direction([1.0], [1.0], -0.1, 0.1)
    with pytest.raises(ValueError, match="method"):
        so.ascend(so.BanditToy(), "newton", [0.0, 0.0])
    with pytest.raises(ValueError, match="strictly inside"):
        so.interior_step(so.BanditToy(), [5.0, -3.0], 1.0, 0.1)
    with pytest.raises(ValueError, match="r0"):
        so.BanditToy(r0=1.5)


def test_ascend_uses_active_tol():
    toy = so.BanditToy()
    task = so.ascend(toy, "task", [0.0, 0.0], n_steps=300)
    for method in ("tnb", "lp"):
        # never active: the constraint is ignored and the path is plain task ascent
        np.testing.assert_array_equal(so.ascend(toy, method, [0.0, 0.0], n_steps=300, active_tol=-np.inf), task)
        np.testing.assert_array_equal(so.ascend(toy, method, [0.0, 0.0], n_steps=300, active_tol=0.02),
                                      so.ascend(toy, method, [0.0, 0.0], n_steps=300))
        # the method switches to the constraint below active_tol, so it settles near g = active_tol
        for tol in (0.1, 0.2):
            path = so.ascend(toy, method, [0.0, 0.0], n_steps=600, active_tol=tol)
            assert abs(toy.g(path[-100:]).mean() - tol) < 0.05, (method, tol)
    with pytest.raises(ValueError, match="active_tol"):
        so.ascend(toy, "tnb", [0.0, 0.0], active_tol="0.1")


def test_more_bad_inputs_and_divergence():
    toy = so.BanditToy()
    with pytest.raises(ValueError, match="theta0"):
        so.ascend(toy, "task", [0.0, np.nan])
    with pytest.raises(ValueError, match="theta0 must have shape"):
        so.ascend(toy, "task", [0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="lr"):
        so.ascend(toy, "task", [0.0, 0.0], lr=0.0)
    with pytest.raises(ValueError, match="decay"):
        so.ascend(toy, "ipd", [0.0, 0.0], decay=1.5)
    with pytest.raises(TypeError, match="n_steps"):
        so.ascend(toy, "task", [0.0, 0.0], n_steps=2.5)
    with pytest.raises(ValueError, match="reference_logits"):
        so.BanditToy(reference_logits=(4.0, 0.0))
    with pytest.raises(TypeError, match="as_printed"):
        so.tnb_direction([1.0, 0.0], [0.0, 1.0], as_printed="yes")
    with pytest.raises(ValueError, match="grad_f must be finite"):
        so.wsr_direction([np.inf], [1.0], 0.5)
    with pytest.raises(ValueError, match="alpha"):
        so.barrier_direction([1.0], [1.0], 0.5, 0.0)
    # a step size far too large: the barrier term blows theta past the divergence limit, and ascend says so
    with pytest.raises(FloatingPointError, match="reduce the step size lr"):
        so.ascend(toy, "barrier", [0.0, 0.0], lr=1e14, alpha=0.5)


def test_policy_uses_the_shared_softmax():
    from course_lib.sampling import softmax
    theta = np.array([[0.3, -1.2], [700.0, 0.0]])
    np.testing.assert_array_equal(so.BanditToy().policy(theta), softmax(np.column_stack([theta, np.zeros(2)])))


def test_interior_step_needs_one_try_and_trajectory_uniqueness_refuses_negative_distances():
    from course_lib.experiments.social import trajectory_uniqueness
    toy = so.BanditToy()
    with pytest.raises(ValueError, match="max_halvings"):
        so.interior_step(toy, np.array([-1.0, 2.0]), 0.5, 0.5, max_halvings=0)   # was: returned theta unchanged
    with pytest.raises(ValueError, match="g_value"):
        so.barrier_direction([1.0, 0.0], [0.0, 1.0], -0.5, 0.5)
    with pytest.raises(ValueError, match="r_int"):
        trajectory_uniqueness(np.array([[-0.5, 0.5]]), np.ones((1, 2), dtype=bool))   # was: returned [0, 0.5]
