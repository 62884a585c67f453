import numpy as np
import pytest

from course_lib.hybrid import pegasus as pg
from course_lib.robotics.helicopter import HoverModel


@pytest.mark.parametrize("model,theta", [(pg.NoisyCart(), np.array([2.0, 1.0])), (HoverModel(), np.full(8, 0.3))])
def test_value_is_deterministic_on_fixed_scenarios(model, theta):
    s = pg.draw_scenarios(model, 10, 30, rng=0)
    v = pg.pegasus_value(model, theta, s)
    pg.pegasus_value(model, theta + 1.0, s)
    assert pg.pegasus_value(model, theta, s) == v
    assert pg.pegasus_value(model, theta, pg.draw_scenarios(model, 10, 30, rng=0)) == v
    with pytest.raises(ValueError):
        s.noise[0, 0, 0] = 1.0                                              # scenarios are read-only


def test_value_is_unbiased_for_a_fixed_policy():
    cart, theta = pg.NoisyCart(), np.array([2.0, 1.0])
    vals = np.array([pg.pegasus_value(cart, theta, pg.draw_scenarios(cart, 20, 40, rng=i)) for i in range(200)])
    truth, se = pg.fresh_value(cart, theta, 40_000, 40, rng=999)
    assert abs(vals.mean() - truth) < 4 * np.hypot(vals.std(ddof=1) / np.sqrt(200), se)


def test_discounting_and_bad_inputs():
    cart = pg.NoisyCart()
    s = pg.draw_scenarios(cart, 5, 10, rng=1)
    r1 = cart.returns(np.array([1.0, 1.0]), s.starts, s.noise, 1.0)
    r0 = cart.returns(np.array([1.0, 1.0]), s.starts, s.noise, 0.0)
    assert np.all(r1 <= r0 + 1e-12)                                         # all rewards are <= 0
    with pytest.raises(ValueError, match="shape"):
        cart.returns(np.zeros(3), s.starts, s.noise)
    with pytest.raises(ValueError, match="n must"):
        pg.draw_scenarios(cart, 0, 10)


def test_search_is_draw_then_maximise_and_is_reproducible():
    from scipy.optimize import minimize
    cart = pg.NoisyCart()
    res = pg.pegasus_search(cart, 10, 30, [1.0, 0.5], bounds=[(0, 50), (0, 20)], rng=3)
    s = pg.draw_scenarios(cart, 10, 30, rng=3)                           # the same scenarios, drawn by hand
    np.testing.assert_array_equal(res.scenarios.noise, s.noise)
    ref = minimize(lambda th: -pg.pegasus_value(cart, th, s), x0=[1.0, 0.5], method="L-BFGS-B",
                   bounds=[(0, 50), (0, 20)])
    np.testing.assert_array_equal(res.theta, ref.x)
    assert res.value == pg.pegasus_value(cart, res.theta, s) and res.nfev == ref.nfev
    assert res.success == ref.success and res.message == str(ref.message)   # convergence is reported
    assert res.value > pg.pegasus_value(cart, [1.0, 0.5], s)               # the search improved V-hat
    again = pg.pegasus_search(cart, 10, 30, [1.0, 0.5], bounds=[(0, 50), (0, 20)], rng=3)
    np.testing.assert_array_equal(again.theta, res.theta)
    with pytest.raises(ValueError, match="n must"):
        pg.pegasus_search(cart, 0, 30, [1.0, 0.5])


def test_complex_step_through_the_cart():
    """Real part of a complex-theta return is the real return (bit for bit); the imaginary part is the
    derivative, against a central difference (a third witness) and against clipping's zero slope."""
    cart = pg.NoisyCart()
    s = pg.draw_scenarios(cart, 8, 25, rng=5)
    theta, h = np.array([2.0, 1.0]), 1e-20
    real = cart.returns(theta, s.starts, s.noise)
    for k in range(2):
        e = np.eye(2)[k]
        cx = cart.returns(theta + 1j * h * e, s.starts, s.noise)
        np.testing.assert_array_equal(cx.real, real)
        fd = (cart.returns(theta + 1e-6 * e, s.starts, s.noise) - cart.returns(theta - 1e-6 * e, s.starts, s.noise)) / 2e-6
        np.testing.assert_allclose(cx.imag / h, fd, rtol=1e-5, atol=1e-7)
    # every force clipped: the return does not depend on the gains, and neither does its derivative
    starts = np.full((3, 2), 1.0)
    big = np.array([500.0, 500.0])
    noise = np.zeros((3, 1, 1))
    assert np.all(cart.returns(big + 1j * h * np.eye(2)[0], starts, noise).imag == 0)
    # the clip as written equals np.clip on real input
    raw = np.linspace(-8, 8, 33)
    np.testing.assert_array_equal(np.where(np.abs(raw) <= 5.0, raw, np.sign(raw) * 5.0), np.clip(raw, -5, 5))


def test_model_arguments_are_validated():
    cart = pg.NoisyCart()
    np.testing.assert_array_equal(cart.sample_starts(3, 0), cart.sample_starts(3, np.random.default_rng(0)))
    assert cart.sample_starts(2, None).shape == (2, 2)                       # rng may be None or an int
    assert pg.NoisyCart(u_max=np.inf).u_max == np.inf                        # no clip
    with pytest.raises(ValueError, match="dt must"):
        pg.NoisyCart(dt=-0.1)
    with pytest.raises(ValueError, match="u_max must"):
        pg.NoisyCart(u_max=0.0)
    s = pg.draw_scenarios(cart, 3, 4, rng=0)
    with pytest.raises(ValueError, match="noise must have shape"):
        cart.returns(np.ones(2), s.starts, s.noise[:2])
    with pytest.raises(ValueError, match="gamma must"):
        pg.pegasus_value(cart, np.ones(2), s, gamma=1.5)
    with pytest.raises(TypeError, match="scenarios must be Scenarios"):
        pg.pegasus_value(cart, np.ones(2), (s.starts, s.noise))
    with pytest.raises(ValueError, match="starts and noise"):
        pg.Scenarios(np.zeros((2, 2)), np.zeros((3, 4, 1)))
    with pytest.raises(TypeError, match="model must provide"):
        pg.draw_scenarios("cart", 3, 4)
    with pytest.raises(ValueError, match="bounds must hold 2 pairs"):
        pg.pegasus_search(cart, 3, 4, [1.0, 0.5], bounds=[(0, 1)])
    with pytest.raises(ValueError, match="bounds\\[1\\] must satisfy low <= high"):
        pg.pegasus_search(cart, 3, 4, [1.0, 0.5], bounds=[(0, 1), (2, 1)])
    with pytest.raises(ValueError, match="n must"):
        pg.fresh_value(cart, np.ones(2), 1, 4)                               # a standard error needs n >= 2


def test_search_start_must_match_the_models_parameters():
    with pytest.raises(ValueError, match="x0 must have shape"):
        pg.pegasus_search(pg.NoisyCart(), 3, 4, [1.0])


def test_a_deterministic_cart_and_u_max_refusals():
    cart = pg.NoisyCart(sigma=0.0)                                           # sigma = 0: no noise at all
    s = pg.draw_scenarios(cart, 3, 5, rng=0)
    r = cart.returns(np.array([1.0, 1.0]), s.starts, s.noise)
    np.testing.assert_array_equal(r, cart.returns(np.array([1.0, 1.0]), s.starts, 7 * s.noise))
    for u_max in (0.0, -1.0, np.nan, -np.inf, "5", True, np.ones(2)):        # inf is "no clip"; these are not
        with pytest.raises(ValueError, match="u_max must"):
            pg.NoisyCart(u_max=u_max)
    with pytest.raises(ValueError, match="sigma must"):
        pg.NoisyCart(sigma=-0.1)
