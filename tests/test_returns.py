import numpy as np
import pytest

from course_lib.returns import discounted_return, returns_to_go


def test_by_hand():
    assert discounted_return([1, 1, 1], 0.5) == pytest.approx(1.75)
    assert discounted_return([-1, -1, 1]) == -1  # eq. (2.5)
    np.testing.assert_allclose(returns_to_go([1, 0, 2], 0.5), [1.5, 1.0, 2.0])


def test_recursion_matches_direct_sum_batched():
    r = np.random.default_rng(0).normal(size=(5, 40))
    G = returns_to_go(r, 0.9)
    np.testing.assert_allclose(G[:, 0], discounted_return(r, 0.9))
    np.testing.assert_allclose(G[:, :-1], r[:, :-1] + 0.9 * G[:, 1:])


def test_geometric_bound():
    r = np.random.default_rng(1).uniform(-1, 1, size=(100, 500))
    assert np.all(np.abs(discounted_return(r, 0.95)) <= 1 / (1 - 0.95))


@pytest.mark.parametrize("rewards, gamma, msg", [
    ([], 0.9, "time axis of length >= 1"),
    (5.0, 0.9, "time axis of length >= 1"),
    ([1, 2], 1.5, r"gamma must satisfy 0 <= gamma <= 1; got 1.5"),
    ([1, 2], "0.9", r"gamma must be a finite real number"),
    ([1, np.nan], 0.9, r"rewards must be finite"),
    (["a", "b"], 0.9, r"rewards must be a real array"),
])
def test_bad_input(rewards, gamma, msg):
    with pytest.raises(ValueError, match=msg):
        returns_to_go(rewards, gamma)
