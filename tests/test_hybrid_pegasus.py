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
